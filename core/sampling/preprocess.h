#pragma once
// Preprocessing: a volume becomes an ordered point cloud whose samples are
// distributed with density proportional to the reconstructed density, in an
// order in which every prefix is itself an unbiased sample (the paper's
// Sec. 3, 6 and 7). The volume is read slab by slab, twice: once for the
// masses of its slices, once to place the samples.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/volume/slab_source.h"

namespace mcvr {

/// The revision of the samplers' definitions, recorded in every cloud
/// (CloudHeader::samplerRevision) and part of its id. Raise it with any
/// change that moves a sample drawn for the same options, even by a
/// rounding: a server's cache then draws its clouds afresh instead of
/// serving ones that a fresh preprocess no longer reproduces.
///   1: radical inverses of bases 3 and 5 from tables of 3^8 and 5^6 digits.
inline constexpr uint32_t kSamplerRevision = 1;

struct PreprocessOptions {
    SamplingMethod method = SamplingMethod::MonteCarlo;
    KernelType kernel = KernelType::Tent;
    uint64_t samples = kDefaultCloudSamples;  ///< requested; see roundedSampleCount
    uint64_t seed = kDefaultSeed;
    PositionEncoding positions = PositionEncoding::UNorm16;
    uint32_t chunkSamples = 65536;
    /// Sizes of the first chunks (format version 2); then chunks of chunkSamples.
    std::vector<uint32_t> chunkSchedule;
    /// Set coding (format version 2) stores each chunk as a set of cells of
    /// `precision` voxels; the cloud's positions are moved to the points
    /// those chunks decode to (snapToCells), so the file holds them exactly.
    ChunkCoding coding = ChunkCoding::Plain;
    double precision = kDefaultPrecision;
    /// Upper bound on the bytes of volume data held at once (one slab as
    /// float plus the sampler's tables); at least one slice is always held.
    size_t slabBytes = size_t(64) << 20;
    /// Use the processor's vector forms of the sampling loops where it has
    /// them; they give the same bits, and tests turn them off to compare.
    bool vectorLoops = true;
    /// Called with a phase name ("scan", "sample") and the fraction done.
    std::function<void(const std::string& phase, double fraction)> progress;
};

/// Mass of each z-slice (sum of its samples) and of the whole volume: the
/// first pass of every sampler, and the z-marginal of the QMC sampler.
struct SliceMasses {
    std::vector<double> slice;
    double total = 0.0;
    std::string volumeHash;  ///< hashVolume() of the same samples, on the same pass
};

/// Reads the whole volume once (from slice 0), sums each slice and hashes
/// the samples. Throws
/// VolumeError when every sample is zero: there is nothing to sample.
SliceMasses scanSliceMasses(SlabSource& source, const PreprocessOptions& options);

/// The header preprocess() gives the cloud of `info` and `options`, all but
/// what it reads from the samples (totalMass, volumeHash): a cache can know a
/// cloud's content hash before it is built. Throws ArgumentError for a zero
/// sample or chunk count and a chunk layout that cannot be used.
CloudHeader cloudHeaderFor(const VolumeInfo& info, const PreprocessOptions& options);

/// Draws the cloud. Deterministic for a given volume and options.
PointCloud preprocess(SlabSource& source, const PreprocessOptions& options);

/// The same with the masses of a scan already made of the same samples
/// (scanSliceMasses, as a server does to hash a volume): the cloud is the
/// one above, bit for bit, for one pass over the volume fewer.
PointCloud preprocess(SlabSource& source, const PreprocessOptions& options,
                      const SliceMasses& masses);

}  // namespace mcvr
