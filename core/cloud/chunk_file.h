#pragma once
// A cloud file opened for streaming: its header and where each chunk's
// bytes lie, so that a stream can read any run of whole chunks and send
// them as they are (never decoded, never re-encoded; CloudReader is the
// reader that decodes). The index comes from one walk over the chunk
// prefixes (12 bytes each); it checks no CRC, so a file is checked whole
// before it is opened so (the server's cache does that).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/cloud/cloud_header.h"

namespace mcvr {

class ChunkFile {
  public:
    /// Opens `path` and indexes its chunks. Throws CloudError naming the
    /// file when it is not a whole, well-formed cloud.
    explicit ChunkFile(const std::filesystem::path& path);

    const CloudHeader& header() const { return header_; }
    uint64_t chunkCount() const { return offsets_.size() - 1; }
    /// Framed bytes (magic to CRC) of chunks [first, first + count).
    uint64_t bytes(uint64_t first, uint64_t count) const;
    /// Those bytes, read from the file. Throws Error naming the file when
    /// the read fails (the file was changed under the server).
    std::vector<uint8_t> read(uint64_t first, uint64_t count);
    /// A residual cloud's coarse section, magic to CRC, as the file holds it
    /// (coarse_section.h); empty for a plain cloud. Throws as read() does.
    std::vector<uint8_t> readCoarseSection();

  private:
    bool readAt(uint64_t offset, std::vector<uint8_t>& out);

    std::filesystem::path path_;
    std::ifstream in_;
    CloudHeader header_;
    std::vector<uint64_t> offsets_;  ///< of each chunk, then of the end of the last
    uint64_t coarseOffset_ = 0;      ///< of the coarse section, which ends at offsets_[0]
};

}  // namespace mcvr
