#pragma once
// Small deterministic clouds and byte-level helpers shared by the cloud tests.

#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/cloud_writer.h"
#include "core/cloud/point_cloud.h"
#include "core/cloud/set_chunk.h"
#include "core/util/error.h"

namespace mcvr::test {

/// A valid header for a 7x5x3 phantom; every field differs from its default.
inline CloudHeader makeHeader(uint64_t samples, uint32_t chunkSamples = 10,
                              PositionEncoding encoding = PositionEncoding::UNorm16,
                              std::vector<std::string> attributes = {}) {
    CloudHeader h;
    h.volume.dims = {7, 5, 3};
    h.volume.spacing = {1.0, 0.5, 2.25};
    h.volume.type = ScalarType::UInt16;
    h.volume.name = "phantom";
    h.volumeHash = "00112233445566778899aabbccddeeff";
    h.method = SamplingMethod::Hybrid;
    h.kernel = KernelType::Tent;
    h.seed = 0x123456789abcdef0ull;
    h.sampleCount = samples;
    h.totalMass = 1234.5;
    h.positions = encoding;
    h.frame = PositionFrame::forSupport(h.volume, h.kernel);
    h.attributes = std::move(attributes);
    h.chunkSamples = chunkSamples;
    return h;
}

/// makeHeader's phantom as a set-coded version-2 header with a schedule.
inline CloudHeader makeSetHeader(uint64_t samples, std::vector<uint32_t> schedule = {3, 6},
                                 uint32_t chunkSamples = 10, double precision = 0.25,
                                 PositionEncoding encoding = PositionEncoding::UNorm16,
                                 std::vector<std::string> attributes = {}) {
    CloudHeader h = makeHeader(samples, chunkSamples, encoding, std::move(attributes));
    h.chunkSchedule = std::move(schedule);
    useSetCoding(h, precision);
    return h;
}

/// A cloud with pseudo-random positions inside the frame and random
/// attribute bytes, the same for the same header and seed.
inline PointCloud makeCloudFor(CloudHeader header, uint64_t seed = 7) {
    const uint64_t samples = header.sampleCount;
    PointCloud cloud(std::move(header));
    std::mt19937_64 rng(seed);
    const PositionFrame& f = cloud.header().frame;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (uint64_t k = 0; k < samples; ++k) {
        const glm::dvec3 t(u(rng), u(rng), u(rng));
        cloud.set(k, f.lo + t * (f.hi - f.lo));
    }
    for (size_t a = 0; a < cloud.attributeCount(); ++a)
        for (uint8_t& b : cloud.attribute(a)) b = static_cast<uint8_t>(rng());
    return cloud;
}

/// A cloud with pseudo-random positions inside the frame and random
/// attribute bytes, the same for the same arguments.
inline PointCloud makeCloud(uint64_t samples, uint32_t chunkSamples = 10,
                            PositionEncoding encoding = PositionEncoding::UNorm16,
                            std::vector<std::string> attributes = {}, uint64_t seed = 7) {
    return makeCloudFor(makeHeader(samples, chunkSamples, encoding, std::move(attributes)), seed);
}

/// The bytes writeCloud produces for `cloud`.
inline std::string cloudBytes(const PointCloud& cloud) {
    std::ostringstream out;
    writeCloud(out, cloud);
    return out.str();
}

/// Bytes of the file header (magic to JSON CRC) at the start of `file`.
inline size_t fileHeaderBytes(const std::string& file) {
    uint32_t jsonBytes = 0;
    std::memcpy(&jsonBytes, file.data() + 12, 4);
    return kFileHeaderPrefixBytes + jsonBytes + kCrcBytes;
}

/// Whether two clouds hold the same samples, bit for bit.
inline bool sameSamples(const PointCloud& a, const PointCloud& b) {
    if (a.size() != b.size() || a.attributeCount() != b.attributeCount()) return false;
    auto equalBytes = [](auto x, auto y) {
        return x.size() == y.size() &&
               (x.empty() || std::memcmp(x.data(), y.data(), x.size_bytes()) == 0);
    };
    if (!equalBytes(a.unorm16(), b.unorm16()) || !equalBytes(a.float32(), b.float32()))
        return false;
    for (size_t i = 0; i < a.attributeCount(); ++i)
        if (!equalBytes(a.attribute(i), b.attribute(i))) return false;
    return true;
}

inline void putLE32(std::string& bytes, size_t offset, uint32_t v) {
    storeLE32(reinterpret_cast<uint8_t*>(bytes.data() + offset), v);
}

/// The message of the CloudError `f` throws, or "(no CloudError)".
inline std::string cloudErrorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const CloudError& e) {
        return e.what();
    }
    return "(no CloudError)";
}

/// Expects `message` to mention every one of `parts`.
inline void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
    for (const auto& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "\"" << message << "\" lacks " << part;
}

}  // namespace mcvr::test
