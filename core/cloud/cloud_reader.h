#pragma once
// Reading .mcpc point clouds (layout in cloud_format.h): the header, then
// chunk by chunk, or a whole prefix at once. A truncated file is readable up
// to its last whole chunk, since every prefix of a cloud is a valid cloud;
// corruption (bad CRC, bad magic, impossible lengths) is an error.

#include <cstdint>
#include <filesystem>
#include <istream>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/point_cloud.h"
#include "core/sampling/coarse_grid.h"

namespace mcvr {

/// Sequential reader of a cloud's chunks.
class CloudReader {
  public:
    /// Reads the header from `in`, which must outlive the reader; `name`
    /// stands for the input in messages. Throws CloudError when the input
    /// is not a cloud, has a newer format version, or its header is
    /// truncated, corrupted or invalid.
    explicit CloudReader(std::istream& in, std::string name = "point cloud stream");
    /// Opens the file at `path` and reads its header; messages name the file.
    explicit CloudReader(const std::filesystem::path& path);

    const CloudHeader& header() const { return header_; }
    const std::string& name() const { return name_; }
    /// A residual cloud's coarse grid (read and checked with the header);
    /// empty for a plain cloud.
    const std::optional<CoarseGrid>& coarse() const { return coarse_; }
    /// Where the coarse section starts in the input (coarse_section.h), for
    /// a reader that sends its bytes as they are; 0 for a plain cloud.
    uint64_t coarseOffset() const { return coarseOffset_; }

    /// The next chunk in generation order; nullopt after the last one, or
    /// at the end of a truncated input (see truncated()). Throws CloudError
    /// naming the input and chunk index on corruption, and on data after the
    /// last chunk. A set-coded chunk comes in curve order (shuffleChunk).
    std::optional<DecodedChunk> next();
    /// As next(), into `chunk` (whose storage is reused); false where next()
    /// gives nullopt.
    bool next(DecodedChunk& chunk);

    /// Framed bytes (magic to CRC) of the chunk next() returned last.
    uint64_t lastChunkBytes() const { return lastChunkBytes_; }

    /// Samples returned by next() so far.
    uint64_t samplesRead() const { return samplesRead_; }
    /// Chunks returned by next() so far.
    uint64_t chunksRead() const { return chunksRead_; }
    /// Whether the input ended before all header.sampleCount samples.
    bool truncated() const { return truncated_; }
    /// "NAME is truncated: R of N samples readable" once truncated(), else "".
    std::string warning() const;
    /// Bytes left in the input after the current position, when the stream
    /// can tell (files and string streams can, pipes cannot).
    std::optional<uint64_t> bytesRemaining();

  private:
    void readHeader();
    /// The fixed 16 bytes: magic, version (returned) and the JSON's length.
    uint32_t readFixedHeader(uint32_t& jsonBytes);
    CloudHeader parseHeaderJson(std::span<const uint8_t> json, uint32_t version) const;
    size_t readUpTo(uint8_t* dst, size_t n);
    [[noreturn]] void fail(const std::string& what) const;
    [[noreturn]] void failChunk(const std::string& what) const;

    std::unique_ptr<std::istream> owned_;
    std::istream* in_ = nullptr;
    std::string name_;
    CloudHeader header_;
    std::optional<CoarseGrid> coarse_;
    uint64_t coarseOffset_ = 0;
    std::optional<ChunkDecoder> decoder_;
    std::vector<uint8_t> buffer_;
    uint64_t lastChunkBytes_ = 0;
    uint64_t samplesRead_ = 0;
    uint64_t chunksRead_ = 0;
    bool truncated_ = false;
    bool finished_ = false;
};

/// Appends the first `take` samples of `chunk` (positions and attributes, in
/// the layout of `cloud`) to `cloud`. A set-coded chunk must be shuffled
/// (shuffleChunk) first, as readCloud does, for the result to be its cloud.
void appendChunk(PointCloud& cloud, const DecodedChunk& chunk, uint64_t take);

/// Every sample of a cloud, as a prefix argument.
inline constexpr uint64_t kAllSamples = std::numeric_limits<uint64_t>::max();

/// Loads the first min(prefix, header.sampleCount) samples, exactly (the
/// last chunk read is cut); the result's header.sampleCount is the number
/// loaded. Set-coded chunks are shuffled (shuffleChunk), so that every
/// prefix of the result is unbiased and a cut chunk gives the documented
/// random subset. If the input is truncated before that many, it loads what is
/// readable and sets `*warning` (when given) to the reader's warning;
/// otherwise `*warning` is cleared. Throws CloudError as CloudReader does.
PointCloud readCloud(CloudReader& reader, uint64_t prefix = kAllSamples,
                     std::string* warning = nullptr);
PointCloud readCloud(std::istream& in, uint64_t prefix = kAllSamples,
                     std::string* warning = nullptr);
PointCloud readCloud(const std::filesystem::path& path, uint64_t prefix = kAllSamples,
                     std::string* warning = nullptr);

}  // namespace mcvr
