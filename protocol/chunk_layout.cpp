#include "protocol/chunk_layout.h"

#include "core/cloud/chunk_schedule.h"

namespace mcvr::protocol {

bool isChunkBoundary(const CloudHeader& header, uint64_t sample) {
    return sample <= header.sampleCount &&
           firstSampleOfChunk(header, chunkOfSample(header, sample)) == sample;
}

}  // namespace mcvr::protocol
