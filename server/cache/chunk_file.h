#pragma once
// A cloud file opened for streaming: its header and where each chunk's
// bytes lie, so that a stream session can read any run of whole chunks and
// send them as they are (never decoded, never re-encoded). The index comes
// from one walk over the chunk prefixes (12 bytes each); the cache has
// already checked every CRC before it offered the file.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "server/cache/chunk_source.h"

namespace mcvr::server {

class ChunkFile final : public ChunkSource {
  public:
    /// Opens `path` and indexes its chunks. Throws CloudError naming the
    /// file when it is not a whole, well-formed cloud.
    explicit ChunkFile(const std::filesystem::path& path);

    const CloudHeader& header() const override { return header_; }
    uint64_t chunkCount() const { return offsets_.size() - 1; }
    /// Framed bytes (magic to CRC) of chunks [first, first + count).
    uint64_t bytes(uint64_t first, uint64_t count) const override;
    /// Those bytes, read from the file. Throws Error naming the file when
    /// the read fails (the file was changed under the server).
    std::vector<uint8_t> read(uint64_t first, uint64_t count) override;

  private:
    std::filesystem::path path_;
    std::ifstream in_;
    CloudHeader header_;
    std::vector<uint64_t> offsets_;  ///< of each chunk, then of the end of the last
};

}  // namespace mcvr::server
