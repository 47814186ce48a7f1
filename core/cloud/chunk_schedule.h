#pragma once
// Where a cloud's chunks start and end. A version-2 header lists the sizes
// of its first chunks (header.chunkSchedule: small ones, so that the first
// image of a stream arrives quickly on a slow link); every later chunk holds
// header.chunkSamples, the last one fewer. Version-1 headers have no schedule.
// Chunks cut the generation order and never reorder it, so every whole-chunk
// prefix is the prefix of the same length of the cloud.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/cloud/cloud_header.h"

namespace mcvr {

/// Most entries a chunk schedule may list (a doubling from 1 to 2^24 takes 24).
inline constexpr size_t kMaxScheduleEntries = 64;

/// Number of chunks of the whole cloud.
uint64_t chunkCount(const CloudHeader& header);
/// Samples in chunk `chunkIndex` (< chunkCount) of the whole cloud.
uint32_t chunkSampleCount(const CloudHeader& header, uint64_t chunkIndex);
/// Index of the first sample of chunk `chunkIndex`; header.sampleCount for
/// chunkIndex = chunkCount(header).
uint64_t firstSampleOfChunk(const CloudHeader& header, uint64_t chunkIndex);
/// Index of the chunk that holds sample `sample`; chunkCount(header) for
/// sample = header.sampleCount.
uint64_t chunkOfSample(const CloudHeader& header, uint64_t sample);

/// Chunk sizes as the command line gives them.
struct ChunkSizes {
    std::vector<uint32_t> schedule;  ///< header.chunkSchedule
    uint32_t chunkSamples = 65536;   ///< header.chunkSamples

    /// "64K" (equal chunks), "4K..64K" (4K, doubling up to 64K, then 64K
    /// each) or "4K,16K,64K" (those, then the last one each). Counts take
    /// the K, M suffixes of parseCount. Throws ArgumentError naming `option`.
    static ChunkSizes parse(std::string_view text, std::string_view option);
    /// The sizes written back in the first of those forms that fits.
    std::string toString() const;
    bool operator==(const ChunkSizes&) const = default;
};

}  // namespace mcvr
