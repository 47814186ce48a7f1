#include "core/sampling/preprocess.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/cloud/set_chunk.h"
#include "core/sampling/sampler_passes.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/uninitialized.h"
#include "core/volume/slab_read_ahead.h"
#include "core/volume/volume_hash.h"

namespace mcvr {

int64_t slicesPerSlab(const VolumeInfo& info, size_t slabBytes) {
    // A slab costs its floats plus, at most, a 12-byte CDF entry per voxel.
    const int64_t perSlice = info.sliceVoxels() * 16;
    return std::clamp<int64_t>(static_cast<int64_t>(slabBytes) / std::max<int64_t>(perSlice, 1), 1,
                               info.dims[2]);
}

namespace {

// The sum of a slice's n samples in eight running sums, side by side,
// rather than one chain of additions each waiting on the one before.
// Integer samples (CT's are) sum exactly in any order, so for them this is
// the sum one loop would give.
double sliceSum(const float* p, int64_t n) {
    constexpr int kSums = 8;
    double part[kSums] = {};
    int64_t v = 0;
    for (; v + kSums <= n; v += kSums)
        for (int l = 0; l < kSums; ++l) part[l] += p[v + l];
    for (int l = 0; v < n; ++v, ++l) part[l] += p[v];
    for (int width = kSums / 2; width > 0; width /= 2)
        for (int l = 0; l < width; ++l) part[l] += part[l + width];
    return part[0];
}

}  // namespace

SliceMasses scanSliceMasses(SlabSource& source, const PreprocessOptions& options) {
    const VolumeInfo& info = source.info();
    const int64_t depth = slicesPerSlab(info, options.slabBytes);
    SliceMasses masses;
    masses.slice.reserve(static_cast<size_t>(info.dims[2]));
    VolumeHasher hasher = VolumeHasher::forVolume(info);
    source.rewind();
    SlabReadAhead slabs(source, depth);
    std::vector<double> sums;
    while (static_cast<int64_t>(masses.slice.size()) < info.dims[2]) {
        const std::span<const float> slab = slabs.next();
        const int64_t got = int64_t(slab.size()) / info.sliceVoxels();
        if (got == 0)
            throw VolumeError(info.path + ": the data ended after " +
                              std::to_string(masses.slice.size()) + " of " +
                              std::to_string(info.dims[2]) + " slices");
        // The hash is one sequential chain: worker 0 takes it on before its
        // first slices, and the balanced loop moves the slices it then has
        // no time for to the other workers.
        sums.resize(size_t(got));
        bool hashed = false;
        const auto hash = [&] {
            hasher.update(slabs.valuesBehind());
            hashed = true;
        };
        parallelForBalanced(0, got, 1, [&](int worker, int64_t zb, int64_t ze) {
            if (worker == 0 && !hashed) hash();
            for (int64_t z = zb; z < ze; ++z)
                sums[size_t(z)] =
                    sliceSum(slab.data() + z * info.sliceVoxels(), info.sliceVoxels());
        });
        // Worker 0 always keeps the front of its part; should it not, the
        // hash must still see every slab, in order.
        if (!hashed) hash();
        for (const double sum : sums) {
            masses.slice.push_back(sum);
            masses.total += sum;
        }
        if (options.progress)
            options.progress("scan", double(masses.slice.size()) / double(info.dims[2]));
    }
    masses.volumeHash = hasher.hex();
    if (!(masses.total > 0.0))
        throw VolumeError(info.path + ": every sample is zero: there is nothing to sample " +
                          "(check the file, or its type and byte order)");
    return masses;
}

CloudHeader cloudHeaderFor(const VolumeInfo& info, const PreprocessOptions& options) {
    if (options.samples == 0) throw ArgumentError("a cloud needs at least one sample");
    if (options.chunkSamples == 0) throw ArgumentError("chunks need at least one sample");
    CloudHeader header;
    header.volume = info;
    header.method = options.method;
    header.kernel = options.kernel;
    header.seed = options.seed;
    header.samplerRevision = kSamplerRevision;
    header.sampleCount = roundedSampleCount(options.method, options.samples);
    header.positions = options.positions;
    header.frame = PositionFrame::forSupport(info, options.kernel);
    header.chunkSamples = options.chunkSamples;
    header.chunkSchedule = options.chunkSchedule;
    header.formatVersion = requiredFormatVersion(header);
    if (options.coding == ChunkCoding::Set) useSetCoding(header, options.precision);
    if (const std::string why = chunkLayoutProblem(header); !why.empty()) throw ArgumentError(why);
    return header;
}

PointCloud preprocess(SlabSource& source, const PreprocessOptions& options) {
    const SliceMasses masses = scanSliceMasses(source, options);
    return preprocess(source, options, masses);
}

PointCloud preprocess(SlabSource& source, const PreprocessOptions& options,
                      const SliceMasses& masses) {
    const VolumeInfo& info = source.info();
    if (masses.slice.size() != size_t(info.dims[2]))
        throw ArgumentError("the slice masses given for " + info.path + " are of " +
                            std::to_string(masses.slice.size()) + " slices, not its " +
                            std::to_string(info.dims[2]));
    CloudHeader header = cloudHeaderFor(info, options);
    header.totalMass = masses.total * info.spacing.x * info.spacing.y * info.spacing.z;
    header.volumeHash = masses.volumeHash;

    PointCloud cloud(std::move(header), PointCloud::Unwritten{});  // every sample is placed
    source.rewind();
    if (options.method == SamplingMethod::QuasiMonteCarlo)
        sampleConditional(source, masses, options, cloud);
    else
        sampleCumulative(source, masses, options, cloud);
    if (cloud.header().chunkCoding == ChunkCoding::Set) snapToCells(cloud);
    return cloud;
}

}  // namespace mcvr
