#include "core/cloud/chunk_schedule.h"

#include <algorithm>
#include <cassert>

#include "core/cloud/cloud_format.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/util/split_text.h"

namespace mcvr {

uint64_t chunkCount(const CloudHeader& header) {
    assert(header.chunkSamples > 0);
    uint64_t first = 0, chunks = 0;
    for (const uint32_t n : header.chunkSchedule) {
        if (first >= header.sampleCount) return chunks;
        first += n;
        ++chunks;
    }
    if (first >= header.sampleCount) return chunks;
    return chunks + (header.sampleCount - first + header.chunkSamples - 1) / header.chunkSamples;
}

uint64_t firstSampleOfChunk(const CloudHeader& header, uint64_t chunkIndex) {
    const size_t listed = std::min<uint64_t>(chunkIndex, header.chunkSchedule.size());
    uint64_t first = 0;
    for (size_t c = 0; c < listed; ++c) first += header.chunkSchedule[c];
    // Past the cloud's end the product may not fit; the end is what is meant.
    const uint64_t rest = chunkIndex - listed;
    if (first >= header.sampleCount ||
        rest >= (header.sampleCount - first) / header.chunkSamples + 1)
        return header.sampleCount;
    return std::min(header.sampleCount, first + rest * header.chunkSamples);
}

uint32_t chunkSampleCount(const CloudHeader& header, uint64_t chunkIndex) {
    assert(chunkIndex < chunkCount(header));
    return static_cast<uint32_t>(firstSampleOfChunk(header, chunkIndex + 1) -
                                 firstSampleOfChunk(header, chunkIndex));
}

uint64_t chunkOfSample(const CloudHeader& header, uint64_t sample) {
    assert(sample <= header.sampleCount);
    if (sample == header.sampleCount) return chunkCount(header);
    uint64_t first = 0;
    for (size_t c = 0; c < header.chunkSchedule.size(); ++c) {
        first += header.chunkSchedule[c];
        if (sample < first) return c;
    }
    return header.chunkSchedule.size() + (sample - first) / header.chunkSamples;
}

namespace {

uint32_t parseChunkCount(std::string_view text, std::string_view option) {
    const uint64_t n = parseCount(text, option);
    if (n > kMaxChunkSamples)
        throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                            "' is more than the 16M samples a chunk may hold");
    return static_cast<uint32_t>(n);
}

}  // namespace

ChunkSizes ChunkSizes::parse(std::string_view text, std::string_view option) {
    ChunkSizes sizes;
    if (const size_t dots = text.find(".."); dots != std::string_view::npos) {
        const uint32_t first = parseChunkCount(text.substr(0, dots), option);
        sizes.chunkSamples = parseChunkCount(text.substr(dots + 2), option);
        if (first > sizes.chunkSamples)
            throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                                "' starts above its cap; expected FIRST..CAP with FIRST <= CAP");
        for (uint64_t n = first; n < sizes.chunkSamples; n *= 2)
            sizes.schedule.push_back(static_cast<uint32_t>(n));
        return sizes;
    }
    const auto parts = splitText(text, ",");
    if (parts.size() > kMaxScheduleEntries + 1)
        throw ArgumentError(std::string(option) + ": " + std::to_string(parts.size()) +
                            " chunk sizes; a schedule lists at most " +
                            std::to_string(kMaxScheduleEntries) + " before the last");
    for (const std::string_view part : parts)
        sizes.schedule.push_back(parseChunkCount(part, option));
    sizes.chunkSamples = sizes.schedule.back();
    sizes.schedule.pop_back();
    for (const uint32_t n : sizes.schedule)
        if (n > sizes.chunkSamples)
            throw ArgumentError(std::string(option) + ": '" + std::string(text) + "' lists " +
                                formatCount(n) + " before its last size " +
                                formatCount(sizes.chunkSamples) +
                                "; the last size is the largest chunk");
    return sizes;
}

std::string ChunkSizes::toString() const {
    bool doubling = !schedule.empty() && 2 * uint64_t(schedule.back()) >= chunkSamples;
    for (size_t i = 0; doubling && i + 1 < schedule.size(); ++i)
        doubling = schedule[i + 1] == 2 * uint64_t(schedule[i]);
    if (doubling) return formatCount(schedule.front()) + ".." + formatCount(chunkSamples);
    std::string text;
    for (const uint32_t n : schedule) text += formatCount(n) + ",";
    return text + formatCount(chunkSamples);
}

}  // namespace mcvr
