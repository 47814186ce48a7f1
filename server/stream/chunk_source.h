#pragma once
// The chunks of one cloud as a stream sends them: its header, and the
// framed bytes (magic to CRC) of any run of whole chunks. openChunkFile
// gives them from a cloud file (core's ChunkFile); tests may hold them in
// memory.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/cloud/cloud_header.h"

namespace mcvr::server {

class ChunkSource {
  public:
    virtual ~ChunkSource() = default;

    virtual const CloudHeader& header() const = 0;
    /// Framed bytes of chunks [first, first + count).
    virtual uint64_t bytes(uint64_t first, uint64_t count) const = 0;
    /// Those bytes. Throws Error when they cannot be read.
    virtual std::vector<uint8_t> read(uint64_t first, uint64_t count) = 0;
    /// A residual cloud's coarse section, magic to CRC; empty for a plain
    /// cloud. Throws Error when it cannot be read.
    virtual std::vector<uint8_t> readCoarseSection() { return {}; }
};

/// The chunks of the cloud file at `path`. Throws CloudError naming the file
/// when it is not a whole, well-formed cloud.
std::unique_ptr<ChunkSource> openChunkFile(const std::filesystem::path& path);

}  // namespace mcvr::server
