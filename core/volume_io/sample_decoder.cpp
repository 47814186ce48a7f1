#include "core/volume_io/sample_decoder.h"

#include <bit>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/util/error.h"

namespace mcvr {
namespace {

inline uint8_t swapBytes(uint8_t v) {
    return v;
}
inline uint16_t swapBytes(uint16_t v) {
    return __builtin_bswap16(v);
}
inline uint32_t swapBytes(uint32_t v) {
    return __builtin_bswap32(v);
}
inline uint64_t swapBytes(uint64_t v) {
    return __builtin_bswap64(v);
}

template <typename T>
inline float toFloat(T v) {
    return static_cast<float>(v);
}

// A double beyond float's range would be undefined behaviour to convert; it
// becomes an infinity, which checkSamples then refuses.
template <>
inline float toFloat(double v) {
    if (std::fabs(v) > double(FLT_MAX) && std::isfinite(v)) return v > 0 ? HUGE_VALF : -HUGE_VALF;
    return static_cast<float>(v);
}

// Stored is the type in the file, Bits the unsigned integer of its size.
template <typename Stored, typename Bits>
void decodeAs(const std::byte* in, size_t count, bool swap, float* out) {
    static_assert(sizeof(Stored) == sizeof(Bits));
    for (size_t i = 0; i < count; ++i) {
        Bits bits;
        std::memcpy(&bits, in + i * sizeof(Bits), sizeof(Bits));
        if (swap) bits = swapBytes(bits);
        out[i] = toFloat(std::bit_cast<Stored>(bits));
    }
}

bool isUnsigned(ScalarType type) {
    return type == ScalarType::UInt8 || type == ScalarType::UInt16 || type == ScalarType::UInt32;
}

std::string voxelName(const VolumeInfo& info, int64_t voxel) {
    const int64_t i = voxel % info.dims[0];
    const int64_t j = (voxel / info.dims[0]) % info.dims[1];
    const int64_t k = voxel / info.sliceVoxels();
    std::ostringstream s;
    s << '(' << i << ", " << j << ", " << k << ')';
    return s.str();
}

std::string valueText(float v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

[[noreturn]] void refuse(float v, const VolumeInfo& info, int64_t voxel) {
    const std::string where =
        info.path + ": sample " + voxelName(info, voxel) + " is " + valueText(v);
    if (!std::isfinite(v))
        throw VolumeError(
            where +
            ": densities must be finite and within float range (--clamp-negative maps only "
            "negative values to 0, not NaN or infinity)");
    throw VolumeError(where +
                      ": densities must be non-negative; map the values to densities "
                      "(--density hu, --window or --tf for a CT in Hounsfield units; density=hu, "
                      "window= or tf= in a server's queries) or use --clamp-negative to map "
                      "negative values to 0");
}

}  // namespace

bool needsByteSwap(bool bigEndian) {
    return bigEndian != (std::endian::native == std::endian::big);
}

void decodeSamples(std::span<const std::byte> bytes, ScalarType type, bool swap,
                   std::span<float> out) {
    const size_t count = bytes.size() / static_cast<size_t>(scalarBytes(type));
    assert(out.size() >= count);
    const std::byte* in = bytes.data();
    float* o = out.data();
    switch (type) {
        case ScalarType::UInt8:
            return decodeAs<uint8_t, uint8_t>(in, count, false, o);
        case ScalarType::Int8:
            return decodeAs<int8_t, uint8_t>(in, count, false, o);
        case ScalarType::UInt16:
            return decodeAs<uint16_t, uint16_t>(in, count, swap, o);
        case ScalarType::Int16:
            return decodeAs<int16_t, uint16_t>(in, count, swap, o);
        case ScalarType::UInt32:
            return decodeAs<uint32_t, uint32_t>(in, count, swap, o);
        case ScalarType::Int32:
            return decodeAs<int32_t, uint32_t>(in, count, swap, o);
        case ScalarType::Float32:
            return decodeAs<float, uint32_t>(in, count, swap, o);
        case ScalarType::Float64:
            return decodeAs<double, uint64_t>(in, count, swap, o);
    }
}

void rescaleSamples(std::span<float> samples, const Rescale& rescale) {
    for (float& v : samples) v = static_cast<float>(rescale.apply(double(v)));
}

void checkSamples(std::span<float> samples, const VolumeInfo& info, int64_t firstVoxel,
                  NegativeSamples negatives) {
    if (isUnsigned(info.type) && info.rescale.isIdentity()) return;
    checkDensities(samples, info, firstVoxel, negatives);
}

void checkDensities(std::span<float> samples, const VolumeInfo& info, int64_t firstVoxel,
                    NegativeSamples negatives) {
    for (size_t n = 0; n < samples.size(); ++n) {
        float& v = samples[n];
        if (v >= 0.0f && v <= FLT_MAX) continue;  // the common case: one test, NaN fails it
        if (negatives != NegativeSamples::Refuse && std::isfinite(v)) {
            if (negatives == NegativeSamples::Clamp) v = 0.0f;
            continue;
        }
        refuse(v, info, firstVoxel + static_cast<int64_t>(n));
    }
}

}  // namespace mcvr
