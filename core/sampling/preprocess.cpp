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
#include "core/volume/volume_hash.h"

namespace mcvr {

uint64_t roundedSampleCount(SamplingMethod method, uint64_t requested) {
    if (method == SamplingMethod::MonteCarlo) return requested;
    if (requested <= 1) return 1;
    const int m = static_cast<int>(std::lround(std::log2(double(requested) + 1.0)));
    return (uint64_t(1) << std::clamp(m, 1, 62)) - 1;
}

int64_t slicesPerSlab(const VolumeInfo& info, size_t slabBytes) {
    // A slab costs its floats plus, at most, a 12-byte CDF entry per voxel.
    const int64_t perSlice = info.sliceVoxels() * 16;
    return std::clamp<int64_t>(static_cast<int64_t>(slabBytes) / std::max<int64_t>(perSlice, 1), 1,
                               info.dims[2]);
}

SliceMasses scanSliceMasses(SlabSource& source, const PreprocessOptions& options) {
    const VolumeInfo& info = source.info();
    const int64_t depth = slicesPerSlab(info, options.slabBytes);
    UninitializedVector<float> slab(static_cast<size_t>(depth * info.sliceVoxels()));
    SliceMasses masses;
    masses.slice.reserve(static_cast<size_t>(info.dims[2]));
    VolumeHasher hasher = VolumeHasher::forVolume(info);
    source.rewind();
    std::vector<double> sums;
    while (static_cast<int64_t>(masses.slice.size()) < info.dims[2]) {
        const int64_t got = source.read(depth, slab);
        if (got == 0)
            throw VolumeError(info.path + ": the data ended after " +
                              std::to_string(masses.slice.size()) + " of " +
                              std::to_string(info.dims[2]) + " slices");
        // The hash is one sequential chain, about as long as all the slice
        // sums together: worker 0 hashes, the others share the sums, each
        // added in the same order as one loop would.
        sums.resize(size_t(got));
        const auto sumSlices = [&](int64_t zb, int64_t ze) {
            for (int64_t z = zb; z < ze; ++z) {
                const float* p = slab.data() + z * info.sliceVoxels();
                double sum = 0.0;
                for (int64_t v = 0; v < info.sliceVoxels(); ++v) sum += p[v];
                sums[size_t(z)] = sum;
            }
        };
        const auto hash = [&] {
            hasher.update(std::span<const float>(slab).first(size_t(got * info.sliceVoxels())));
        };
        const int workers = workerCount();
        if (workers < 2) {
            hash();
            sumSlices(0, got);
        } else {
            parallelFor(0, workers, 1, [&](int, int64_t b, int64_t e) {
                for (int64_t job = b; job < e; ++job) {
                    if (job == 0)
                        hash();
                    else
                        sumSlices(got * (job - 1) / (workers - 1), got * job / (workers - 1));
                }
            });
        }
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
    const VolumeInfo& info = source.info();
    CloudHeader header = cloudHeaderFor(info, options);

    const SliceMasses masses = scanSliceMasses(source, options);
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
