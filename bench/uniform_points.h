#pragma once
// The synthetic scene of the render benchmarks: a 256^3 volume's header with
// the tent kernel's frame, and independent uniform unorm16 positions in it
// (as shuffled as a cloud's), so that renderer speed is measured apart from
// any volume's structure.

#include <cstdint>
#include <random>
#include <vector>

#include <glm/vec3.hpp>

#include "core/cloud/cloud_header.h"

namespace mcvr::bench {

inline CloudHeader uniformPointsHeader() {
    CloudHeader header;
    header.volume.dims = {256, 256, 256};
    header.volume.name = "bench";
    header.frame.lo = glm::dvec3(-1.0);
    header.frame.hi = glm::dvec3(256.0);
    return header;
}

/// 3 * `count` uniform coordinates, four from each draw of `rng`.
inline std::vector<uint16_t> uniformPositions(int64_t count, std::mt19937_64& rng) {
    std::vector<uint16_t> points(3 * size_t(count));
    for (size_t i = 0; i < points.size(); i += 4) {
        const uint64_t r = rng();
        for (size_t j = 0; j < 4 && i + j < points.size(); ++j)
            points[i + j] = uint16_t(r >> (16 * j));
    }
    return points;
}

}  // namespace mcvr::bench
