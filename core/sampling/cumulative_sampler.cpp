// The cumulative method (Sec. 3, Eq. 14) for Monte Carlo and hybrid clouds.
//
// Monte Carlo: r_k is uniform, from the sample's own counter-based stream,
// so sample k can be placed whenever its slab is in memory; the cloud is in
// generation order by construction and every prefix is an i.i.d. sample.
// The r_k are sorted into buckets by one O(M) counting sort of their
// indices k (4 bytes per sample while preprocessing), so that the voxel CDF
// is walked front to back, slab by slab, as the paper's sorted r_k walk it.
// Inside a bucket the voxel is found by indexed search (Chen & Asau 1974):
// a guide table gives the first candidate, and about one step more the
// voxel, from a stretch of the table that is already in cache. On
// processors with AVX-512 the bucket and placement loops take eight samples
// to a vector (monte_carlo_x8.h) and give the same bits.
//
// Hybrid (Sec. 7): r_k = H2(k). With M = 2^m - 1 the values H2(1..M) are
// j / 2^m for j = 1..M, so walking j upwards walks the CDF in sorted order
// with no sort at all, and sample j is generation index k = reverse(j).
// Samples are stored at j - 1 as the walk makes them, and moved to k - 1 by
// one bit-reversal pass at the end (bit_reversal.h).

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <type_traits>

#include "core/sampling/bit_reversal.h"
#include "core/sampling/cdf_entries_x8.h"
#include "core/sampling/chunk_shuffle.h"
#include "core/sampling/counter_rng.h"
#include "core/sampling/kernel_offset.h"
#include "core/sampling/monte_carlo_x8.h"
#include "core/sampling/radical_inverse.h"
#include "core/sampling/sampler_passes.h"
#include "core/util/error.h"
#include "core/util/parallel.h"
#include "core/util/uninitialized.h"
#include "core/volume/slab_read_ahead.h"

namespace mcvr {
namespace {

// Samples placed by one scalar call (placeRun).
constexpr size_t kRun = 16;

// The voxel CDF of one slab, over its non-zero voxels only, so that no
// search walks across empty space (an angiogram is 99 % empty).
class SlabCdf {
  public:
    // Builds the table from a slab's samples, slice by slice: `mass` holds
    // each slice's sum (from the first pass) and `base` the mass of all
    // slabs before it, so that entries hold absolute cumulative masses.
    // Slices are built apart, each from its starting mass, so that the
    // table is the same on any number of threads. `vector`: with the vector
    // loops where they give the scalar bits (cdf_entries_x8.h). `searches`:
    // about how many find() calls the table is for, which sizes the guide.
    void build(const float* samples, int64_t sliceVoxels, std::span<const double> mass, double base,
               bool vector, uint64_t searches) {
        const int64_t slices = int64_t(mass.size()), count = slices * sliceVoxels;
        std::vector<size_t> first(size_t(slices) + 1, 0);
        std::vector<double> start(size_t(slices) + 1, base);
        const bool whole = countEntries(samples, sliceVoxels, vector, first);
        for (size_t z = 1; z <= size_t(slices); ++z) {
            first[z] += first[z - 1];
            start[z] = start[z - 1] + mass[z - 1];
        }
        const bool exact = cdfSumsExact(whole, base, start.back());
        // Room for a whole slab once (the slab budget allows for it), so
        // that slabs of different fill do not reallocate the tables.
        if (cum_.capacity() < size_t(count)) {
            cum_.reserve(size_t(count));
            voxel_.reserve(size_t(count));
            guide_.reserve(size_t(count) + 1);
        }
        cum_.resize(first.back());
        voxel_.resize(first.back());
        parallelForBalanced(0, slices, 1, [&](int, int64_t b, int64_t e) {
            for (int64_t z = b; z < e; ++z)
                fillSlice(samples, sliceVoxels, z, start[size_t(z)], first[size_t(z)], exact);
        });
        lo_ = base;
        hi_ = cum_.empty() ? base : cum_.back();
        buildGuide(searches);
    }

    bool empty() const { return cum_.empty(); }

    // Index of the voxel whose CDF interval holds t: the first entry with
    // cum > t, or the last entry when rounding puts t past the end; past
    // the guide cell's own start instead where rounding put that above t
    // (see guess).
    size_t find(double t) const {
        double target;
        const size_t i = guess(t, target);
        return walk(i, target);
    }

    // find() in stages, for n targets at once (see placeRun): the guide's
    // candidates, then two steps each, taken without a branch (their
    // outcome would be a coin toss), then the rest. The loads of each stage
    // are independent.
    void find(const double* t, size_t* entry, int n) const {
        double target[kRun];
        for (int l = 0; l < n; ++l) entry[l] = guess(t[l], target[l]);
        for (int l = 0; l < n; ++l) entry[l] = step(entry[l], target[l]);
        for (int l = 0; l < n; ++l) entry[l] = step(entry[l], target[l]);
        for (int l = 0; l < n; ++l) entry[l] = walk(entry[l], target[l]);
    }

    // First entry with cum > t, by bisection: the start of a sorted walk.
    size_t lowerBound(double t) const {
        const auto it = std::upper_bound(cum_.begin(), cum_.end(), t);
        return std::min<size_t>(static_cast<size_t>(it - cum_.begin()), cum_.size() - 1);
    }

    // Steps from entry i to the entry holding t >= cum[i-1] (sorted walks).
    size_t walk(size_t i, double t) const {
        const size_t last = cum_.size() - 1;
        while (i < last && cum_[i] <= t) ++i;
        return i;
    }

    uint32_t voxel(size_t i) const { return voxel_[i]; }

    CdfView view() const {
        return CdfView{cum_.data(), voxel_.data(), guide_.data(), cum_.size(),
                       cells_,      lo_,           guideScale_,   guideShift_};
    }

  private:
    // first[z + 1] = the entries of slice z; returns whether the vector
    // loops found every sample a whole number (false without them).
    static bool countEntries(const float* samples, int64_t sliceVoxels, bool vector,
                             std::vector<size_t>& first) {
        const int64_t slices = int64_t(first.size()) - 1;
        std::vector<char> whole(size_t(slices), 0);
        parallelForBalanced(0, slices, 1, [&](int, int64_t b, int64_t e) {
            for (int64_t z = b; z < e; ++z) {
                const float* p = samples + z * sliceVoxels;
                if (vector) {
                    const SliceFill fill = sliceFillX8(p, sliceVoxels);
                    first[size_t(z) + 1] = size_t(fill.positive);
                    whole[size_t(z)] = fill.whole;
                } else {
                    first[size_t(z) + 1] =
                        size_t(std::count_if(p, p + sliceVoxels, [](float f) { return f > 0.0f; }));
                }
            }
        });
        return vector && std::all_of(whole.begin(), whole.end(), [](char w) { return w != 0; });
    }

    // The entries of slice z from its starting mass and first entry.
    void fillSlice(const float* samples, int64_t sliceVoxels, int64_t z, double run, size_t entry,
                   bool exact) {
        const int64_t v0 = z * sliceVoxels;
        if (exact) {
            cdfEntriesX8(samples + v0, sliceVoxels, run, uint32_t(v0), cum_.data() + entry,
                         voxel_.data() + entry);
            return;
        }
        for (int64_t v = v0; v < v0 + sliceVoxels; ++v)
            if (samples[v] > 0.0f) {
                run += samples[v];
                cum_[entry] = run;
                voxel_[entry++] = static_cast<uint32_t>(v);
            }
    }

    // The search starts from the guide entry of t's cell g, which is that
    // of the cell 2^guideShift g' at or before it, and walks to the first
    // entry above the larger of t and the cell's start lo + g / guideScale
    // (a rounding can put the start above t): the entry a full guide's
    // candidate for cell g, walked on to t, gives.
    size_t guess(double t, double& target) const {
        const double g = (t - lo_) * guideScale_;
        const size_t cell = static_cast<size_t>(std::clamp(g, 0.0, double(cells_ - 1)));
        target = std::max(t, lo_ + double(cell) / guideScale_);
        return guide_[cell >> guideShift_];
    }
    size_t step(size_t i, double t) const {
        return i + (size_t(i < cum_.size() - 1) & size_t(cum_[i] <= t));
    }

    // The search's cells are as many as the entries; the guide holds every
    // 2^s-th: guide_[c] is the first entry with cum > lo + 2^s c / guideScale
    // (or the last). Each part of the table starts with a bisection, so the
    // parts are independent and the table is the same on any number of
    // threads.
    void buildGuide(uint64_t searches) {
        cells_ = std::max<size_t>(cum_.size(), 1);
        guideShift_ = guideShiftFor(cells_, searches);
        guide_.resize(((cells_ - 1) >> guideShift_) + 1);
        guideScale_ = hi_ > lo_ ? double(cells_) / (hi_ - lo_) : 0.0;
        const auto start = [&](int64_t c) { return lo_ + double(c << guideShift_) / guideScale_; };
        parallelFor(0, int64_t(guide_.size()), 1 << 14, [&](int, int64_t b, int64_t e) {
            size_t i = b == 0 ? 0 : lowerBound(start(b));
            for (int64_t c = b; c < e; ++c) {
                const double t = start(c);
                while (i + 1 < cum_.size() && cum_[i] <= t) ++i;
                guide_[size_t(c)] = static_cast<uint32_t>(i);
            }
        });
    }

    // A guide of n / 2^s entries costs their divisions and stores once; each
    // search walks about 2^(s - 1) entries more from it. The sum is least
    // near 2^s = sqrt(2 n / searches): a full guide for a cloud of more
    // samples than the slab has voxels, one entry in 16 for a slab of a
    // volume 250 times the size of the cloud, none to speak of for no
    // searches (the hybrid walk).
    static int guideShiftFor(size_t cells, uint64_t searches) {
        constexpr int kMost = 16;
        if (searches == 0) return kMost;
        const uint64_t twice = 2 * (uint64_t(cells) / searches);
        return std::clamp((int(std::bit_width(twice)) - 1) / 2, 0, kMost);
    }

    int guideShift_ = 0;
    UninitializedVector<double> cum_;
    UninitializedVector<uint32_t> voxel_;
    UninitializedVector<uint32_t> guide_;
    size_t cells_ = 1;
    double lo_ = 0.0, hi_ = 0.0, guideScale_ = 0.0;
};

// Slabs of whole slices and their absolute cumulative masses from pass one.
struct SlabPlan {
    int64_t depth = 1;              // slices per slab
    std::vector<double> before;     // mass of all slabs before slab s; before.back() = total
    std::span<const double> slice;  // mass of each slice
    int64_t count() const { return static_cast<int64_t>(before.size()) - 1; }
};

SlabPlan planSlabs(const VolumeInfo& info, const SliceMasses& masses, size_t slabBytes) {
    SlabPlan plan;
    // One byte per sample names its slab, so there are at most 255 slabs.
    plan.depth = std::max(slicesPerSlab(info, slabBytes), (info.dims[2] + 254) / 255);
    plan.slice = masses.slice;
    plan.before.push_back(0.0);
    for (int64_t z = 0; z < info.dims[2]; z += plan.depth) {
        double mass = 0.0;
        for (int64_t s = z; s < std::min(z + plan.depth, info.dims[2]); ++s)
            mass += masses.slice[static_cast<size_t>(s)];
        plan.before.push_back(plan.before.back() + mass);
    }
    return plan;
}

// Takes the next slab of the plan (slabs of plan.depth slices) and builds
// its CDF for `searches` searches, with the vector loops where `vector`.
int64_t readSlab(const VolumeInfo& info, SlabReadAhead& slabs, const SlabPlan& plan, int64_t s,
                 SlabCdf& cdf, bool vector, uint64_t searches) {
    const int64_t want = std::min(plan.depth, info.dims[2] - s * plan.depth);
    const std::span<const float> slab = slabs.next();
    const int64_t got = int64_t(slab.size()) / info.sliceVoxels();
    if (got != want)
        throw VolumeError(info.path + ": the data ended inside slab " + std::to_string(s) +
                          " on the second pass (the file changed while it was read?)");
    cdf.build(slab.data(), info.sliceVoxels(),
              plan.slice.subspan(size_t(s * plan.depth), size_t(got)),
              plan.before[static_cast<size_t>(s)], vector, searches);
    return got;
}

// Division of 32-bit numbers by a fixed divisor as one multiplication:
// with m = ceil(2^64 / d), floor(v m / 2^64) = floor(v / d) for every v and
// d below 2^32, since the rounding error v (m - 2^64 / d) / 2^64 < 1 / d.
class FixedDivisor {
  public:
    explicit FixedDivisor(uint32_t d) : d_(d), m_(~uint64_t(0) / d + 1) {}
    uint32_t quotient(uint32_t v) const { return d_ == 1 ? v : uint32_t((Wide(v) * m_) >> 64); }
    uint32_t divisor() const { return d_; }

  private:
    __extension__ typedef unsigned __int128 Wide;
    uint32_t d_;
    uint64_t m_;
};

template <KernelType K>
class Placer {
  public:
    Placer(const VolumeInfo& info, const CounterRng& rng, PointCloud& cloud)
        : nx_(uint32_t(info.dims[0])), ny_(uint32_t(info.dims[1])), rng_(rng), cloud_(cloud) {}

    // Stores at `slot` a point at a kernel offset, drawn from the streams
    // of generation index k, from voxel v of the slab starting at slice z0.
    void place(uint64_t slot, uint64_t k, uint32_t v, int64_t z0) const {
        const uint32_t row = nx_.quotient(v), slice = ny_.quotient(row);
        const glm::dvec3 centre(double(v - row * nx_.divisor()),
                                double(row - slice * ny_.divisor()), double(z0 + slice));
        cloud_.set(slot, centre + drawKernelOffset<K>(rng_, k));
    }

  private:
    FixedDivisor nx_, ny_;
    const CounterRng& rng_;
    PointCloud& cloud_;
};

// Monte Carlo samples grouped by where their r_k falls: a stable counting
// sort of the generation indices k into buckets of equal share of one
// slab's mass. Buckets are visited in order, so the voxel CDF is read
// front to back and the part of it a bucket touches stays in cache; the
// r_k themselves are recomputed from k rather than stored. Between the
// counting and the scattering pass each sample's bucket waits in `scratch`
// (2 bytes a sample: the cloud's storage, free until samples are placed),
// so that r_k is drawn once for the sort.
template <class Index>
class BucketOrder {
  public:
    BucketOrder(const SlabPlan& plan, const CounterRng& rng, uint64_t M,
                std::span<std::byte> scratch, bool vector)
        : plan_(plan), rng_(rng), total_(plan.before.back()) {
        assert(scratch.size() >= 2 * M);
        planBuckets(M);
        sort(M, scratch.data(), vector && plan.count() <= kBucketX8Slabs);
    }

    // Generation indices of the samples in buckets [first, last).
    std::span<const Index> samples(size_t first, size_t last) const {
        return std::span<const Index>(order_).subspan(start_[first], start_[last] - start_[first]);
    }
    size_t firstBucket(int64_t slab) const { return slabBucket_[size_t(slab)]; }
    double target(uint64_t k) const { return rng_.uniform(k, 0) * total_; }
    const CounterRng& rng() const { return rng_; }
    double total() const { return total_; }

  private:
    void planBuckets(uint64_t M) {
        // About 2^10 buckets in all (fewer for small clouds): few enough
        // that the scatter's write streams stay in cache, many enough that a
        // bucket's stretch of the CDF does.
        const double perMass = double(std::clamp<uint64_t>(M / 64, 1, 1024)) / total_;
        slabBucket_.push_back(0);
        for (int64_t s = 0; s < plan_.count(); ++s) {
            const double mass = plan_.before[size_t(s) + 1] - plan_.before[size_t(s)];
            const size_t n = mass > 0.0 ? std::max<size_t>(1, size_t(mass * perMass)) : 0;
            scale_.push_back(mass > 0.0 ? double(n) / mass : 0.0);
            slabBucket_.push_back(slabBucket_.back() + n);
        }
        assert(slabBucket_.back() <= 65536);  // a bucket is 2 bytes in scratch
    }

    size_t bucketOf(uint64_t k) const {
        const double t = target(k);
        size_t s = 0;
        if (plan_.count() > 1) {
            const auto it = std::upper_bound(plan_.before.begin() + 1, plan_.before.end() - 1, t);
            s = size_t(it - (plan_.before.begin() + 1));
        }
        const size_t n = slabBucket_[s + 1] - slabBucket_[s];
        const size_t b = size_t((t - plan_.before[s]) * scale_[s]);
        return slabBucket_[s] + std::min(b, n - 1);
    }

    // The counting pass of sort() over samples [b, e) with the vector loop,
    // a block at a time so that the block's buckets are still in cache
    // when they are counted.
    void countX8(uint64_t b, uint64_t e, std::vector<uint64_t>& count, std::byte* scratch) const {
        const BucketPlan buckets{plan_.before.data(), scale_.data(), slabBucket_.data(),
                                 int(plan_.count())};
        constexpr uint64_t kBlock = 4096;
        uint16_t block[kBlock];
        for (uint64_t k = b; k < e; k += kBlock) {
            const int n = int(std::min(kBlock, e - k));
            bucketsX8(rng_, total_, buckets, k, n, block);
            for (int i = 0; i < n; ++i) ++count[block[i]];
            std::memcpy(scratch + 2 * k, block, 2 * size_t(n));
        }
    }

    void sort(uint64_t M, std::byte* scratch, bool vector) {
        const size_t buckets = slabBucket_.back();
        const int workers = workerCount();
        std::vector<std::vector<uint64_t>> cursor(size_t(workers),
                                                  std::vector<uint64_t>(buckets, 0));
        const auto range = [&](int w) {
            return std::pair<uint64_t, uint64_t>(M * uint64_t(w) / uint64_t(workers),
                                                 M * uint64_t(w + 1) / uint64_t(workers));
        };
        parallelFor(0, workers, 1, [&](int, int64_t wb, int64_t we) {
            for (int64_t w = wb; w < we; ++w) {
                auto [b, e] = range(int(w));
                auto& count = cursor[size_t(w)];
                if (vector) {
                    countX8(b, e, count, scratch);
                    continue;
                }
                for (uint64_t k = b; k < e; ++k) {
                    const uint16_t bucket = uint16_t(bucketOf(k));
                    ++count[bucket];
                    std::memcpy(scratch + 2 * k, &bucket, 2);
                }
            }
        });
        // Worker w's entries of a bucket follow those of workers before it:
        // the order is the same on any number of threads that split alike.
        start_.assign(buckets + 1, 0);
        uint64_t run = 0;
        for (size_t b = 0; b < buckets; ++b) {
            start_[b] = run;
            for (int w = 0; w < workers; ++w) {
                const uint64_t n = cursor[size_t(w)][b];
                cursor[size_t(w)][b] = run;
                run += n;
            }
        }
        start_[buckets] = run;
        order_.resize(M);
        parallelFor(0, workers, 1, [&](int, int64_t wb, int64_t we) {
            for (int64_t w = wb; w < we; ++w) {
                auto [b, e] = range(int(w));
                auto& c = cursor[size_t(w)];
                for (uint64_t k = b; k < e; ++k) {
                    uint16_t bucket;
                    std::memcpy(&bucket, scratch + 2 * k, 2);
                    order_[c[bucket]++] = Index(k);
                }
            }
        });
    }

    const SlabPlan& plan_;
    const CounterRng& rng_;
    double total_;
    std::vector<uint64_t> slabBucket_;  // first bucket of each slab; back() = bucket count
    std::vector<double> scale_;         // buckets per unit mass in each slab
    std::vector<uint64_t> start_;       // first entry of each bucket in order_
    UninitializedVector<Index> order_;
};

// Where each sample of a slab goes: chunk by chunk in generation order, and
// inside a chunk in the order the slab's samples are visited. Each part (a
// fixed run of the slab's samples, placed by whichever worker takes it) gets,
// for every chunk, its own run of slots after those of the parts and slabs
// before it, so the result depends neither on timing nor on the number of
// parts. Writing through one cursor per chunk
// keeps the stores in a few hundred streams instead of scattered over the
// whole cloud, which costs a TLB and cache miss per sample.
class ChunkCursors {
  public:
    ChunkCursors(uint64_t samples, uint32_t chunk)
        : chunk_(chunk), divisor_(chunk), fill_(size_t((samples + chunk - 1) / chunk)) {
        for (size_t c = 0; c < fill_.size(); ++c) fill_[c] = uint64_t(c) * chunk;
    }

    template <class Index>
    std::vector<std::vector<uint64_t>> assign(std::span<const Index> samples, int parts) {
        std::vector<std::vector<uint64_t>> start(size_t(parts),
                                                 std::vector<uint64_t>(fill_.size(), 0));
        parallelForBalanced(0, parts, 1, [&](int, int64_t pb, int64_t pe) {
            for (int64_t p = pb; p < pe; ++p) {
                const auto [b, e] = part(samples.size(), parts, int(p));
                forEachChunkRun(samples.subspan(b, e - b), [&](size_t c, size_t from, size_t to) {
                    start[size_t(p)][c] += to - from;
                });
            }
        });
        for (size_t c = 0; c < fill_.size(); ++c)
            for (int p = 0; p < parts; ++p) {
                const uint64_t n = start[size_t(p)][c];
                start[size_t(p)][c] = fill_[c];
                fill_[c] += n;
            }
        return start;
    }

    uint64_t chunkStart(size_t c) const { return uint64_t(c) * chunk_; }

    // Calls f(c, from, to) for each run samples[from, to) of one chunk c. A
    // bucket's samples come in order of k, so neighbours often share a
    // chunk, and a run is taken at once rather than by updates of its
    // chunk's counter that each wait for the last.
    template <class Index, class F>
    void forEachChunkRun(std::span<const Index> samples, F&& f) const {
        for (size_t n = 0; n < samples.size();) {
            const size_t c = chunkOf(samples[n]);
            const uint64_t first = chunkStart(c), end = chunkStart(c + 1);
            const size_t from = n;
            while (++n < samples.size() && samples[n] >= first && samples[n] < end) {
            }
            f(c, from, n);
        }
    }

    size_t chunkOf(uint64_t k) const {
        return k <= std::numeric_limits<uint32_t>::max() ? divisor_.quotient(uint32_t(k))
                                                         : size_t(k / chunk_);
    }

    static std::pair<size_t, size_t> part(size_t n, int parts, int p) {
        return {n * size_t(p) / size_t(parts), n * size_t(p + 1) / size_t(parts)};
    }

  private:
    uint64_t chunk_;
    FixedDivisor divisor_;
    std::vector<uint64_t> fill_;
};

// The bytes of a cloud's positions, which samplers may use as scratch until
// they place the samples.
std::span<std::byte> scratchBytes(PointCloud& cloud) {
    if (cloud.header().positions == PositionEncoding::UNorm16)
        return std::as_writable_bytes(cloud.unorm16());
    return std::as_writable_bytes(cloud.float32());
}

// Places a run of a bucket's samples, in order, each stage for the whole run
// before the next: one sample's chain of a hash, two table loads and a
// compare leaves the processor idle, and the run's chains overlap.

template <KernelType K, class Index>
void placeRun(std::span<const Index> samples, const BucketOrder<Index>& order, const SlabCdf& cdf,
              const ChunkCursors& cursors, std::vector<uint64_t>& slot, const Placer<K>& placer,
              int64_t z0) {
    const int n = int(samples.size());
    double t[kRun];
    size_t entry[kRun];
    for (int l = 0; l < n; ++l) t[l] = order.target(samples[size_t(l)]);
    cdf.find(t, entry, n);
    for (int l = 0; l < n; ++l) {
        const uint64_t k = samples[size_t(l)];
        placer.place(slot[cursors.chunkOf(k)]++, k, cdf.voxel(entry[l]), z0);
    }
}

// placeRun with the vector loop: the same positions, kVectorRun samples a
// call; a run of one chunk's slots is written at once.
template <KernelType K>
void placeRunX8(std::span<const uint32_t> samples, const BucketOrder<uint32_t>& order,
                const CdfView& cdf, const SlabFrame& frame, const ChunkCursors& cursors,
                std::vector<uint64_t>& slot, uint16_t* positions) {
    uint16_t q[3 * kVectorRun];
    placeX8<K>(order.rng(), order.total(), cdf, frame, samples.data(), int(samples.size()), q);
    cursors.forEachChunkRun(samples, [&](size_t c, size_t from, size_t to) {
        std::memcpy(positions + 3 * slot[c], q + 3 * from, 6 * (to - from));
        slot[c] += to - from;
    });
}

// Places one worker's part of a slab's samples through its slot cursors,
// with the vector loop when `positions` is given (16-bit positions, 32-bit
// indices), else with the scalar one.
template <KernelType K, class Index>
void placePart(std::span<const Index> samples, const BucketOrder<Index>& order, const SlabCdf& cdf,
               const ChunkCursors& cursors, std::vector<uint64_t>& slot, const Placer<K>& placer,
               const SlabFrame& frame, uint16_t* positions) {
    if constexpr (std::is_same_v<Index, uint32_t>) {
        if (positions) {
            for (size_t n = 0; n < samples.size(); n += kVectorRun)
                placeRunX8<K>(samples.subspan(n, std::min<size_t>(kVectorRun, samples.size() - n)),
                              order, cdf.view(), frame, cursors, slot, positions);
            return;
        }
    }
    for (size_t n = 0; n < samples.size(); n += kRun)
        placeRun(samples.subspan(n, std::min(kRun, samples.size() - n)), order, cdf, cursors, slot,
                 placer, frame.z0);
}

// Parts of a slab's samples per worker in Monte Carlo placement.
constexpr int kPartsPerWorker = 4;

template <KernelType K, class Index>
void sampleMonteCarloWith(SlabSource& source, const SlabPlan& plan,
                          const PreprocessOptions& options, PointCloud& cloud) {
    const VolumeInfo& info = source.info();
    const CounterRng rng(options.seed);
    const bool vector = options.vectorLoops && hasMonteCarloX8();
    const BucketOrder<Index> order(plan, rng, cloud.size(), scratchBytes(cloud), vector);
    ChunkCursors cursors(cloud.size(), cloud.header().chunkSamples);
    SlabReadAhead slabs(source, plan.depth);
    SlabCdf cdf;
    const Placer<K> placer(info, rng, cloud);
    // More parts than workers, so that the balanced loop can move some
    // away from a slow one; the cloud does not depend on how many.
    const int parts = kPartsPerWorker * workerCount();
    uint16_t* const vectorOut = vector && cloud.header().positions == PositionEncoding::UNorm16
                                    ? cloud.unorm16().data()
                                    : nullptr;
    for (int64_t s = 0; s < plan.count(); ++s) {
        const auto samples = order.samples(order.firstBucket(s), order.firstBucket(s + 1));
        readSlab(info, slabs, plan, s, cdf, vector, samples.size());
        if (!cdf.empty() && !samples.empty()) {
            auto start = cursors.assign(samples, parts);
            const int64_t z0 = s * plan.depth;
            const SlabFrame frame{uint32_t(info.dims[0]), uint32_t(info.dims[1]), z0,
                                  cloud.header().frame.lo, cloud.inverseExtent()};
            parallelForBalanced(0, parts, 1, [&](int, int64_t pb, int64_t pe) {
                for (int64_t p = pb; p < pe; ++p) {
                    const auto [b, e] = ChunkCursors::part(samples.size(), parts, int(p));
                    placePart(samples.subspan(b, e - b), order, cdf, cursors, start[size_t(p)],
                              placer, frame, vectorOut);
                }
            });
        }
        if (options.progress) options.progress("sample", double(s + 1) / double(plan.count()));
    }
    shuffleWithinChunks(cloud, options.seed, vector);
}

template <KernelType K>
void sampleMonteCarlo(SlabSource& source, const SliceMasses& masses,
                      const PreprocessOptions& options, PointCloud& cloud) {
    const SlabPlan plan = planSlabs(source.info(), masses, options.slabBytes);
    if (cloud.size() <= std::numeric_limits<uint32_t>::max())
        sampleMonteCarloWith<K, uint32_t>(source, plan, options, cloud);
    else
        sampleMonteCarloWith<K, uint64_t>(source, plan, options, cloud);
}

// Stores sample j at j - 1 and moves all of them to their generation
// index k - 1 in one pass at the end (bit_reversal.h); `direct` stores each
// at k - 1 at once, a store scattered over the whole cloud, as the
// reference that tests compare with.
template <KernelType K>
void sampleHybrid(SlabSource& source, const SliceMasses& masses, const PreprocessOptions& options,
                  PointCloud& cloud, bool direct) {
    const VolumeInfo& info = source.info();
    const SlabPlan plan = planSlabs(info, masses, options.slabBytes);
    const uint64_t M = cloud.size();
    const int m = std::countr_one(M);  // M = 2^m - 1
    assert(M == (uint64_t(1) << m) - 1);
    const double total = plan.before.back();
    const double step = total / double(uint64_t(1) << m);
    const CounterRng rng(options.seed);
    // Sample j of the sorted sequence targets t_j = j * step; its slab is the
    // one whose mass interval holds t_j.
    auto firstJ = [&](double mass) {
        int64_t j = std::max<int64_t>(1, int64_t(std::ceil(mass / step)) - 1);
        while (j <= int64_t(M) && double(j) * step < mass) ++j;
        return j;
    };
    const bool vector = options.vectorLoops && hasMonteCarloX8();
    SlabReadAhead slabs(source, plan.depth);
    SlabCdf cdf;
    const Placer<K> placer(info, rng, cloud);
    for (int64_t s = 0; s < plan.count(); ++s) {
        readSlab(info, slabs, plan, s, cdf, vector, 0);  // the walk needs no guide
        const int64_t jb = firstJ(plan.before[size_t(s)]);
        const int64_t je =
            s + 1 == plan.count() ? int64_t(M) + 1 : firstJ(plan.before[size_t(s + 1)]);
        if (!cdf.empty() && jb < je) {
            const int64_t z0 = s * plan.depth;
            parallelForBalanced(jb, je, 1 << 16, [&](int, int64_t b, int64_t e) {
                size_t i = cdf.lowerBound(double(b) * step);
                for (int64_t j = b; j < e; ++j) {
                    i = cdf.walk(i, double(j) * step);
                    const uint64_t k = reverseBits(uint64_t(j), m);
                    placer.place(direct ? k - 1 : uint64_t(j - 1), k - 1, cdf.voxel(i), z0);
                }
            });
        }
        if (options.progress) options.progress("sample", double(s + 1) / double(plan.count()));
    }
    if (!direct) sortedToGenerationOrder(cloud);
}

template <KernelType K>
void sampleCumulativeWith(SlabSource& source, const SliceMasses& masses,
                          const PreprocessOptions& options, PointCloud& cloud) {
    if (options.method == SamplingMethod::Hybrid)
        sampleHybrid<K>(source, masses, options, cloud, false);
    else
        sampleMonteCarlo<K>(source, masses, options, cloud);
}

}  // namespace

void sampleCumulative(SlabSource& source, const SliceMasses& masses,
                      const PreprocessOptions& options, PointCloud& cloud) {
    switch (options.kernel) {
        case KernelType::Box:
            return sampleCumulativeWith<KernelType::Box>(source, masses, options, cloud);
        case KernelType::Tent:
            return sampleCumulativeWith<KernelType::Tent>(source, masses, options, cloud);
        case KernelType::BSpline:
            return sampleCumulativeWith<KernelType::BSpline>(source, masses, options, cloud);
    }
}

void sampleHybridDirect(SlabSource& source, const SliceMasses& masses,
                        const PreprocessOptions& options, PointCloud& cloud) {
    switch (options.kernel) {
        case KernelType::Box:
            return sampleHybrid<KernelType::Box>(source, masses, options, cloud, true);
        case KernelType::Tent:
            return sampleHybrid<KernelType::Tent>(source, masses, options, cloud, true);
        case KernelType::BSpline:
            return sampleHybrid<KernelType::BSpline>(source, masses, options, cloud, true);
    }
}

}  // namespace mcvr
