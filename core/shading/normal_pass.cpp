#include "core/shading/normal_pass.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/shading/grid_gradient.h"
#include "core/shading/kernel_taps.h"
#include "core/shading/normal_encoding.h"
#include "core/shading/slice_window.h"
#include "core/shading/surface_enhancement.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/volume/volume_hash.h"

namespace mcvr {
namespace {

std::string dimsText(const VolumeInfo& v) {
    return std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
           std::to_string(v.dims[2]);
}

void checkGeometry(const CloudHeader& header, const VolumeInfo& volume) {
    const VolumeInfo& drawn = header.volume;
    bool same = drawn.dims == volume.dims;
    for (int a = 0; a < 3; ++a)
        same &= std::abs(drawn.spacing[a] - volume.spacing[a]) <= 1e-9 * drawn.spacing[a];
    if (!same)
        throw ArgumentError("the cloud was drawn from a " + dimsText(drawn) + " volume '" +
                            drawn.name + "' but normals were asked for from the " +
                            dimsText(volume) + " volume " + volume.path +
                            " (or its spacing differs): give the volume the cloud came from");
}

/// Voxel-index positions of stored samples: the frame's decode with its
/// step computed once.
struct StoredPositions {
    const uint16_t* unorm16 = nullptr;
    const float* float32 = nullptr;
    glm::dvec3 lo{0.0}, step{1.0};

    explicit StoredPositions(const PointCloud& cloud) {
        if (cloud.header().positions == PositionEncoding::Float32) {
            float32 = cloud.float32().data();
            return;
        }
        unorm16 = cloud.unorm16().data();
        lo = cloud.header().frame.lo;
        step = (cloud.header().frame.hi - lo) / 65535.0;
    }

    void prefetch(uint64_t k) const {
        if (float32)
            __builtin_prefetch(float32 + 3 * k);
        else
            __builtin_prefetch(unorm16 + 3 * k);
    }

    glm::dvec3 at(uint64_t k) const {
        if (float32) return {float32[3 * k], float32[3 * k + 1], float32[3 * k + 2]};
        const uint16_t* q = unorm16 + 3 * k;
        return lo + glm::dvec3(q[0], q[1], q[2]) * step;
    }
};

/// The (z slice, y row) of a sample's lowest tap, clamped into the volume:
/// every tap it needs lies within the kernel's reach of that row.
int64_t bucketOf(const glm::dvec3& u, const VolumeInfo& info) {
    const int64_t ny = info.dims[1], nz = info.dims[2];
    const int64_t z = std::clamp<int64_t>(static_cast<int64_t>(std::floor(u.z)), 0, nz - 1);
    const int64_t y = std::clamp<int64_t>(static_cast<int64_t>(std::floor(u.y)), 0, ny - 1);
    return z * ny + y;
}

/// Samples [first, first + count) sorted by bucket: order holds offsets
/// from `first`, start[b] .. start[b + 1] those of bucket b, in ascending
/// order within a bucket. Every entry of order is written, so it is left
/// uninitialized rather than zeroed first (a pass over 4 bytes a sample).
struct Buckets {
    std::unique_ptr<uint32_t[]> order;
    std::vector<uint64_t> start;
};

/// A counting sort split over the workers: each counts its consecutive
/// part, then places it after the parts before it in every bucket, so the
/// order is the serial one whatever the number of workers.
Buckets bucketSamples(const PointCloud& cloud, uint64_t first, uint64_t count) {
    const VolumeInfo& info = cloud.header().volume;
    const StoredPositions positions(cloud);
    const size_t buckets = static_cast<size_t>(info.dims[1] * info.dims[2]);
    const int64_t n = static_cast<int64_t>(count), grain = int64_t(1) << 16;
    std::vector<std::vector<uint64_t>> cursor(static_cast<size_t>(workerCount()));
    parallelFor(0, n, grain, [&](int w, int64_t b, int64_t e) {
        std::vector<uint64_t>& c = cursor[size_t(w)];
        c.assign(buckets, 0);
        for (int64_t i = b; i < e; ++i)
            ++c[size_t(bucketOf(positions.at(first + uint64_t(i)), info))];
    });
    Buckets result;
    result.start.assign(buckets + 1, 0);
    uint64_t sum = 0;
    for (size_t bucket = 0; bucket < buckets; ++bucket) {
        result.start[bucket] = sum;
        for (auto& c : cursor) {
            if (c.empty()) continue;
            const uint64_t part = c[bucket];
            c[bucket] = sum;
            sum += part;
        }
    }
    result.start[buckets] = sum;
    result.order = std::make_unique_for_overwrite<uint32_t[]>(static_cast<size_t>(count));
    parallelFor(0, n, grain, [&](int w, int64_t b, int64_t e) {
        std::vector<uint64_t>& c = cursor[size_t(w)];
        for (int64_t i = b; i < e; ++i) {
            const size_t bucket = size_t(bucketOf(positions.at(first + uint64_t(i)), info));
            result.order[size_t(c[bucket]++)] = static_cast<uint32_t>(i);
        }
    });
    return result;
}

/// Grid gradients of slices [first, first + slices) and the interpolation
/// of them at a point.
struct GradientSlab {
    const VolumeInfo& info;
    KernelType kernel;
    int64_t first = 0;
    int64_t slices = 0;
    std::unique_ptr<float[]> g;  // 3 floats per voxel, all written by compute()
    size_t capacity = 0;

    void compute(const SliceWindow& window, int64_t lo, int64_t hi) {
        first = lo;
        slices = hi - lo;
        const int64_t voxels = info.sliceVoxels();
        const size_t floats = static_cast<size_t>(slices * voxels * 3);
        if (floats > capacity) {
            g = std::make_unique_for_overwrite<float[]>(floats);
            capacity = floats;
        }
        parallelFor(lo, hi, 1, [&](int, int64_t b, int64_t e) {
            for (int64_t k = b; k < e; ++k)
                gradientSlice(window, info, k, g.get() + (k - lo) * voxels * 3);
        });
    }

    glm::dvec3 at(const glm::dvec3& u) const {
        const AxisTaps tx = axisTaps(kernel, u.x, info.dims[0]);
        const AxisTaps ty = axisTaps(kernel, u.y, info.dims[1]);
        const AxisTaps tz = axisTaps(kernel, u.z, info.dims[2]);
        glm::dvec3 sum(0.0);
        for (int c = 0; c < tz.count; ++c) {
            const int64_t k = tz.first + c - first;
            assert(k >= 0 && k < slices);
            for (int b = 0; b < ty.count; ++b) {
                const double wzy = tz.w[c] * ty.w[b];
                const float* row =
                    g.get() + 3 * ((k * info.dims[1] + ty.first + b) * info.dims[0] + tx.first);
                for (int a = 0; a < tx.count; ++a) {
                    const double w = wzy * tx.w[a];
                    sum += w * glm::dvec3(row[3 * a], row[3 * a + 1], row[3 * a + 2]);
                }
            }
        }
        return sum;
    }
};

/// Home slices per slab: the budget's slices (density and gradient, 16
/// bytes a voxel) less the halo, at least one. At most 32 MiB of the budget
/// is used: a slab that stays in the cache, and whose pages are touched
/// once, costs less than the halo it recomputes.
int64_t slabSlices(const VolumeInfo& info, size_t slabBytes, int64_t reach) {
    const int64_t perSlice = std::max<int64_t>(info.sliceVoxels() * 16, 1);
    const int64_t budget = static_cast<int64_t>(std::min(slabBytes, size_t(32) << 20)) / perSlice;
    return std::clamp<int64_t>(budget - 2 * reach - 2, 1, info.dims[2]);
}

/// Samples ahead whose memory the pass fetches: enough to cover a miss.
constexpr int64_t kAhead = 16;

void normalBatch(PointCloud& cloud, size_t attribute, uint64_t first, uint64_t count,
                 SliceWindow& window, const NormalPassOptions& options, double done, double share) {
    const VolumeInfo& info = cloud.header().volume;
    const int64_t ny = info.dims[1], nz = info.dims[2];
    // Taps lie within ceil(radius) slices of a sample's bucket, and each
    // tap's central difference one slice further.
    const int64_t reach = static_cast<int64_t>(std::ceil(kernelRadius(cloud.header().kernel)));
    const Buckets buckets = bucketSamples(cloud, first, count);
    const StoredPositions positions(cloud);
    const int64_t slab = slabSlices(info, options.slabBytes, reach);
    GradientSlab gradients{info, cloud.header().kernel, 0, 0, {}, 0};
    uint8_t* out = cloud.attribute(attribute).data();
    window.rewind();
    for (int64_t k0 = 0; k0 < nz; k0 += slab) {
        const int64_t k1 = std::min(nz, k0 + slab);
        window.cover(k0 - reach - 1, k1 + reach + 1);
        gradients.compute(window, std::max<int64_t>(0, k0 - reach), std::min(nz, k1 + reach));
        const auto begin = static_cast<int64_t>(buckets.start[size_t(k0 * ny)]);
        const auto end = static_cast<int64_t>(buckets.start[size_t(k1 * ny)]);
        parallelFor(begin, end, 4096, [&](int, int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) {
                // Bucket order visits samples at random in the cloud: fetch
                // the position and the normal's line of a sample ahead.
                if (i + kAhead < e) {
                    const uint64_t ahead = first + buckets.order[size_t(i + kAhead)];
                    positions.prefetch(ahead);
                    __builtin_prefetch(out + 2 * ahead, 1);
                }
                const uint64_t k = first + buckets.order[size_t(i)];
                const glm::dvec3 g = gradients.at(positions.at(k));
                storeOct16(out + 2 * k, encodeOct16(-g));
            }
        });
        if (options.progress) options.progress(done + share * double(k1) / double(nz));
    }
}

}  // namespace

void addNormals(PointCloud& cloud, SlabSource& density, const NormalPassOptions& options) {
    checkGeometry(cloud.header(), density.info());
    const auto existing = cloud.findAttribute(kNormalAttribute);
    const size_t attribute = existing ? *existing : cloud.addAttribute(kNormalAttribute);
    const std::string expected = densityVolumeHash(cloud.header());

    SliceWindow window(density);
    VolumeHasher hasher = VolumeHasher::forVolume(density.info());
    // The volume hash is of the values behind a mapped volume's densities.
    window.onRead = [&](std::span<const float> samples) {
        hasher.update(density.valuesBehind(samples));
    };
    const uint64_t n = cloud.size();
    const uint64_t batch = std::clamp<uint64_t>(options.batchSamples, 1, 0xFFFFFFFFu);
    for (uint64_t first = 0; first < n; first += batch) {
        const uint64_t count = std::min(batch, n - first);
        normalBatch(cloud, attribute, first, count, window, options, double(first) / double(n),
                    double(count) / double(n));
        if (first == 0 && !expected.empty() && hasher.hex() != expected)
            throw ArgumentError("the samples of " + density.info().path + " hash to " +
                                hasher.hex() +
                                " but the cloud was drawn from a volume hashing to " + expected +
                                ": give the volume the cloud came from");
        window.onRead = nullptr;
    }
    window.rewind();
}

}  // namespace mcvr
