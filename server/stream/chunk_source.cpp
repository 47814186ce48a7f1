#include "server/stream/chunk_source.h"

#include "core/cloud/chunk_file.h"

namespace mcvr::server {
namespace {

class FileChunks final : public ChunkSource {
  public:
    explicit FileChunks(const std::filesystem::path& path) : file_(path) {}

    const CloudHeader& header() const override { return file_.header(); }
    uint64_t bytes(uint64_t first, uint64_t count) const override {
        return file_.bytes(first, count);
    }
    std::vector<uint8_t> read(uint64_t first, uint64_t count) override {
        return file_.read(first, count);
    }
    std::vector<uint8_t> readCoarseSection() override { return file_.readCoarseSection(); }

  private:
    ChunkFile file_;
};

}  // namespace

std::unique_ptr<ChunkSource> openChunkFile(const std::filesystem::path& path) {
    return std::make_unique<FileChunks>(path);
}

}  // namespace mcvr::server
