#pragma once
// Where a stream may start and end: on a chunk boundary of its cloud, since
// frames carry whole chunks and every whole-chunk prefix is a valid cloud.

#include <cstdint>

#include "core/cloud/cloud_header.h"

namespace mcvr::protocol {

/// Whether `sample` is the first sample of a chunk or the end of the cloud
/// (chunk_schedule.h gives the chunks' sizes).
bool isChunkBoundary(const CloudHeader& header, uint64_t sample);

}  // namespace mcvr::protocol
