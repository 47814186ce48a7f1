// Quasi-Monte Carlo preprocessing (Sec. 6, Eq. 19). The k-th Halton point
// (H5(k), H3(k), H2(k)) maps through the conditional inverse CDFs of the
// reconstructed density: H2 picks z from the marginal of z, H3 picks y given
// z, and H5 picks x given y and z. Each of these is a 1-D kernel series
// (kernel_inversion.h) and is inverted exactly, not on the voxel grid:
//   z marginal:  c_k = slice sum S_k
//   y given z:   c_j = sum_k h(z - k) R_jk           (R_jk: row sums)
//   x given y,z: c_i = sum_jk h(y - j) h(z - k) f_ijk
// With M = 2^m - 1 the values H2(1..M) are j / 2^m, j = 1..M, so visiting j
// in order visits z in order: the volume is read once, slice by slice, and
// sample j is generation index k = reverse_m(j), with no sort. Samples are
// stored at j - 1 as they are made and moved to k - 1 by one bit-reversal
// pass at the end (bit_reversal.h).

#include <algorithm>
#include <bit>
#include <cassert>
#include <limits>
#include <optional>

#include "core/sampling/bit_reversal.h"
#include "core/sampling/conditional_x8.h"
#include "core/sampling/kernel_inversion.h"
#include "core/sampling/radical_inverse.h"
#include "core/sampling/sampler_passes.h"
#include "core/sampling/slice_table_window.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

// A weighted mixture of padded prefix arrays: the prefix of the mixture of
// their series. Up to 4 slices times 4 rows for the B-spline.
struct MixSeries {
    const double* p[16];
    double w[16];
    int n = 0;
    void add(const double* prefix, double weight) {
        p[n] = prefix;
        w[n++] = weight;
    }
    double P(int64_t i) const {
        double s = 0.0;
        for (int t = 0; t < n; ++t) s += w[t] * p[t][i];
        return s;
    }
};

template <KernelType K>
class ConditionalSampler {
  public:
    ConditionalSampler(const VolumeInfo& info, const SliceMasses& masses, const PointCloud& cloud)
        : nx_(info.dims[0]), ny_(info.dims[1]), nz_(info.dims[2]), samples_(cloud.size()) {
        zPrefix_.assign(size_t(nz_ + 2 * kPrefixPad), 0.0);
        double run = 0.0;
        for (int64_t z = 0; z < nz_ + kPrefixPad; ++z) {
            if (z < nz_) run += masses.slice[size_t(z)];
            zPrefix_[size_t(kPrefixPad + z)] = run;
        }
        zTotal_ = cdfAtPiece<K>(zSeries(), endPiece());
        m_ = std::countr_one(samples_);
        assert(samples_ == (uint64_t(1) << m_) - 1);
        uScale_ = 1.0 / double(uint64_t(1) << m_);
    }

    int64_t firstPiece() const { return KernelPieces<K>::kFirst; }
    int64_t endPiece() const { return nz_ + KernelPieces<K>::kLastOffset; }
    int64_t yPieces() const { return ny_ + KernelPieces<K>::kLastOffset - KernelPieces<K>::kFirst; }
    int64_t nx() const { return nx_; }
    int64_t ny() const { return ny_; }
    int64_t endJ() const { return int64_t(samples_) + 1; }
    uint64_t generationIndex(int64_t j) const { return reverseBits(uint64_t(j), m_); }
    /// The bits of the sorted indices: generationIndex(j) is their reversal.
    int indexBits() const { return m_; }
    ZMarginal zMarginal() const { return {zSeries().p, zTotal_, uScale_, m_}; }

    PiecePosition zOf(int64_t j) const {
        return invertSeries<K>(zSeries(), nz_, double(j) * uScale_);
    }

    // z of sample j when its piece p is known: zOf without the search.
    PiecePosition zInPiece(int64_t j, int64_t p) const {
        return solvePiece<K>(zSeries(), p, massTarget(double(j) * uScale_, zTotal_));
    }

    // First sorted index j (1..M+1) whose z falls in piece `piece` or later.
    int64_t firstJ(int64_t piece) const {
        int64_t lo = 1, hi = endJ();
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (zOf(mid).piece >= piece)
                hi = mid;
            else
                lo = mid + 1;
        }
        return lo;
    }

    // The definition of sample j, whose z lies in pieces [pa, pb) of the window.
    glm::dvec3 position(int64_t j, int64_t pa, int64_t pb,
                        const SliceTableWindow<K>& window) const {
        PiecePosition pz = clampPiece(zOf(j), pa, pb);
        const uint64_t k = generationIndex(j);
        PiecePosition py = invertY(pz, k, window);
        const PiecePosition px = invertX(pz, py, k, window);
        return position(px, py, pz);
    }

    // y given z for generation index k. A z on a boundary with no mass on
    // one side moves just inside the side with mass first.
    PiecePosition invertY(PiecePosition& pz, uint64_t k, const SliceTableWindow<K>& window) const {
        MixSeries ys = ySeries(pz, window);
        if (!(cdfAtPiece<K>(ys, ny_ + KernelPieces<K>::kLastOffset) > 0.0)) {
            pz.tau = pz.tau < 0.5 ? 1e-9 : 1.0 - 1e-9;
            ys = ySeries(pz, window);
        }
        return invertSeries<K>(ys, ny_, unit(radicalInverse3(k)));
    }

    // x given y and z, moving y off a boundary without mass the same way.
    PiecePosition invertX(const PiecePosition& pz, PiecePosition& py, uint64_t k,
                          const SliceTableWindow<K>& window) const {
        MixSeries xs = xSeries(pz, py, window);
        if (!(cdfAtPiece<K>(xs, nx_ + KernelPieces<K>::kLastOffset) > 0.0)) {
            py.tau = py.tau < 0.5 ? 1e-9 : 1.0 - 1e-9;
            xs = xSeries(pz, py, window);
        }
        return invertSeries<K>(xs, nx_, unit(radicalInverse5(k)));
    }

    static glm::dvec3 position(const PiecePosition& px, const PiecePosition& py,
                               const PiecePosition& pz) {
        return glm::dvec3(coordinate(px), coordinate(py), coordinate(pz));
    }

    static double unit(double u) { return std::min(u, 1.0 - 0x1.0p-53); }

  private:
    static double coordinate(const PiecePosition& p) { return pieceStart<K>(p.piece) + p.tau; }

    // Rounding can put a boundary sample one piece outside its block.
    static PiecePosition clampPiece(PiecePosition p, int64_t pa, int64_t pb) {
        if (p.piece < pa) return {pa, 0.0};
        if (p.piece >= pb) return {pb - 1, 1.0};
        return p;
    }

    PrefixSeries zSeries() const { return PrefixSeries{zPrefix_.data() + kPrefixPad}; }

    MixSeries ySeries(const PiecePosition& pz, const SliceTableWindow<K>& window) const {
        const KernelTaps tz = kernelTaps<K>(pz);
        MixSeries s;
        for (int a = 0; a < tz.count; ++a)
            if (const SliceTable<K>* t = window.find(tz.first + a); t && tz.w[a] > 0.0)
                s.add(t->rowSums(), tz.w[a]);
        return s;
    }

    MixSeries xSeries(const PiecePosition& pz, const PiecePosition& py,
                      const SliceTableWindow<K>& window) const {
        const KernelTaps tz = kernelTaps<K>(pz), ty = kernelTaps<K>(py);
        MixSeries s;
        for (int a = 0; a < tz.count; ++a) {
            const SliceTable<K>* t = window.find(tz.first + a);
            if (!t || !(tz.w[a] > 0.0)) continue;
            for (int b = 0; b < ty.count; ++b) {
                const int64_t j = ty.first + b;
                if (j >= 0 && j < ny_ && ty.w[b] > 0.0) s.add(t->row(j), tz.w[a] * ty.w[b]);
            }
        }
        return s;
    }

    int64_t nx_, ny_, nz_;
    uint64_t samples_;
    std::vector<double> zPrefix_;
    double zTotal_ = 0.0;
    int m_ = 0;
    double uScale_ = 0.0;
};

// Places the samples of one z-piece in two sweeps. The first inverts y for
// a batch of them and sorts them by their y piece (a stable counting sort);
// the second inverts x in that order, so that the few rows the x conditional
// mixes stay in the L1 cache instead of being fetched afresh for every
// sample, as they are when y jumps at random with H3. Within a sweep, the
// lanes' searches start in the range that the quantile guides of the rows
// they mix allow (merged once a z piece) and run in lockstep
// (findMixedPieces), or, in the AVX-512 sweeps of conditional_x8, as scans
// of eight pieces a step; each piece found is checked against its own CDF
// values, which the solve inside the piece reads anyway, and a lane whose
// piece fails the check, rare and due to rounding outside the guides'
// bounds, is placed by the sampler's definition. Every series is the kernel-weighted mixture that
// ConditionalSampler builds, with the rows it skips (zero weight, outside
// the volume) present as rows of zeros: each adds +0 to a non-negative sum
// and leaves it unchanged, so sums, pieces and positions are the same bits
// as sample by sample. Each sample is stored at j - 1, inside the batch's
// short stretch of the cloud.
template <KernelType K>
class PieceBatch {
  public:
    PieceBatch(const ConditionalSampler<K>& sampler, const SliceTableWindow<K>& window,
               PointCloud& cloud, bool vectorLoops)
        : sampler_(sampler),
          window_(window),
          cloud_(cloud),
          vector_(vectorLoops && hasConditionalX8() && sampler.indexBits() <= 32),
          lanes_(vector_ ? kSweepX8Lanes : kLanes),
          zeros_(size_t(std::max(sampler.nx(), sampler.ny()) + 2 * kPrefixPad), 0.0),
          start_(size_t(sampler.yPieces()) + 1),
          yRanges_(kSumGuideCells),
          xRows_(size_t(sampler.yPieces())),
          xRanges_(size_t(sampler.yPieces() * kRowGuideCells)),
          xReady_(size_t(sampler.yPieces())),
          store_(positionStore(cloud)),
          yPiece_(kBatch),
          zTau_(kBatch),
          yTau_(kBatch),
          order_(kBatch),
          sortedTau_(kBatch) {}

    // Places samples [jb, je), whose z lies in piece p.
    void place(int64_t p, int64_t jb, int64_t je) {
        prepare(p);
        for (int64_t b = jb; b < je; b += kBatch)
            placeBatch(p, b, std::min<int64_t>(je - b, kBatch));
    }

    /// Samples a batch places at a time: an offset in it fits 16 bits.
    static constexpr int64_t kBatch = 1 << 16;

  private:
    static constexpr int kTaps = kTapCount<K>;
    static constexpr int kLanes = 16;
    using Pieces = KernelPieces<K>;

    static PositionStore positionStore(PointCloud& cloud) {
        PositionStore s;
        if (cloud.header().positions == PositionEncoding::UNorm16)
            s.unorm16 = cloud.unorm16().data();
        else
            s.float32 = cloud.float32().data();
        for (int a = 0; a < 3; ++a) {
            s.lo[a] = cloud.header().frame.lo[a];
            s.inverseExtent[a] = cloud.inverseExtent()[a];
        }
        return s;
    }

    // The scalar inversions of one sweep: each lane's weights, target and range.
    template <int T>
    struct Lanes {
        explicit Lanes(const SweepRows<T>& r) : rows(r) {}
        const SweepRows<T>& rows;
        double w[kLanes][T];
        double t[kLanes];
        int64_t piece[kLanes], len[kLanes];
        int slot[kLanes];  // the lane's sample within the sweep
        int active = 0;

        WeightedPrefixes<T> series(int l) const { return WeightedPrefixes<T>{rows.rows, w[l]}; }

        // Starts lane l's search in the pieces the guides allow for the fraction u.
        void bracket(int l, double u) {
            const PieceRange r = rows.ranges[std::min(int(u * rows.cells), rows.cells - 1)];
            piece[l] = r.first;
            len[l] = r.count;
        }

        void search() { findMixedPieces<K, T>(rows.rows, &w[0][0], t, active, piece, len); }

        // Lane l's position in the piece found, or nothing when the check fails.
        std::optional<PiecePosition> finish(int l) const {
            double v[kSolveWidth<K>];
            solveWindow<K>(series(l), piece[l], v);
            if (!windowHolds<K>(v, t[l])) return std::nullopt;
            return solveInWindow<K>(v, piece[l], t[l]);
        }
    };

    const double* zeros() const { return zeros_.data() + kPrefixPad; }

    void placeBatch(int64_t p, int64_t jb, int64_t n) {
        for (int64_t i = 0; i < n; i += lanes_) sweepY(p, jb, i, std::min<int64_t>(n - i, lanes_));
        std::fill(start_.begin(), start_.end(), 0u);
        for (int64_t i = 0; i < n; ++i) ++start_[size_t(yPiece_[size_t(i)] - Pieces::kFirst) + 1];
        for (size_t y = 1; y < start_.size(); ++y) start_[y] += start_[y - 1];
        for (int64_t i = 0; i < n; ++i) {
            const uint32_t at = start_[size_t(yPiece_[size_t(i)] - Pieces::kFirst)]++;
            order_[at] = uint16_t(i);
            sortedTau_[at] = {zTau_[size_t(i)], yTau_[size_t(i)]};
        }
        prefetchStretch(jb, n);
        // Each start_[y] has moved on to the end of y piece y's samples.
        int64_t i = 0;
        for (size_t y = 0; y + 1 < start_.size(); ++y) {
            if (i < start_[y] && y + 2 < start_.size())
                prefetchRows(xRows(int64_t(y) + 1 + Pieces::kFirst));
            for (int64_t e; i < start_[y]; i = e) {
                e = std::min<int64_t>(start_[y], i + lanes_);
                sweepX(p, int64_t(y) + Pieces::kFirst, jb, i, e);
            }
        }
    }

    // Consecutive y pieces' sweeps read different rows, each at random in
    // the row; those of the next piece, fetched in order while this piece's
    // sweeps run, are in the cache when its sweeps start.
    template <int T>
    static void prefetchRows(const SweepRows<T>& r) {
        for (int a = 0; a < T; ++a) {
            const char* b = reinterpret_cast<const char*>(r.rows[a] - kPrefixPad);
            const int64_t bytes = (r.end - Pieces::kLastOffset + 2 * kPrefixPad) * 8;
            for (int64_t o = 0; o < bytes; o += 64) __builtin_prefetch(b + o, 0, 3);
        }
    }

    // The x sweeps store the batch's samples in the order of their y pieces,
    // at random in its stretch of the cloud: fetching the stretch first, in
    // order, saves a miss every few stores.
    void prefetchStretch(int64_t jb, int64_t n) const {
        const char* b = store_.unorm16
                            ? reinterpret_cast<const char*>(store_.unorm16 + 3 * (jb - 1))
                            : reinterpret_cast<const char*>(store_.float32 + 3 * (jb - 1));
        const int64_t bytes = n * 3 * (store_.unorm16 ? 2 : 4);
        for (int64_t o = 0; o < bytes; o += 64) __builtin_prefetch(b + o, 1, 2);
    }

    // Copies the prefixes that the rows' totals combine next to the row
    // pointers, which every sweep reads first.
    template <int T>
    static void keepEnds(SweepRows<T>& r) {
        for (int a = 0; a < T; ++a)
            for (int e = 0; e < CdfWindow<K>::kWidth; ++e)
                r.ends[a][e] = r.rows[a][r.end - CdfWindow<K>::kBack + e];
    }

    // Makes z piece p's rows current: the row sums of the slices it mixes
    // now, the rows of each y piece when a sweep first needs them.
    void prepare(int64_t p) {
        if (p == piece_) return;
        piece_ = p;
        const int64_t z0 = kernelTaps<K>(PiecePosition{p, 0.0}).first;
        const int32_t* guides[kTaps];
        int guided = 0;
        for (int a = 0; a < kTaps; ++a) {
            const SliceTable<K>* t = window_.find(z0 + a);
            yRows_.rows[a] = t ? t->rowSums() : zeros();
            if (t && t->sumGuide()) guides[guided++] = t->sumGuide();
        }
        yRows_.cells = kSumGuideCells;
        yRows_.end = sampler_.ny() + Pieces::kLastOffset;
        yRows_.ranges = yRanges_.data();
        mergeGuides<K>(guides, guided, yRows_.cells, yRows_.end, yRanges_.data());
        keepEnds(yRows_);
        std::fill(xReady_.begin(), xReady_.end(), false);
        if (const SliceTable<K>* t = window_.find(z0 + kTaps - 1)) prefetchTable(*t);
    }

    // A z piece mixes one slice that the piece before did not, and its
    // first batch reads that slice's rows at random, a miss at a time;
    // fetched in order first, they come at the memory's streaming rate.
    void prefetchTable(const SliceTable<K>& t) const {
        const char* b = reinterpret_cast<const char*>(t.row(0) - kPrefixPad);
        const int64_t bytes = sampler_.ny() * (sampler_.nx() + 2 * kPrefixPad) * 8;
        for (int64_t o = 0; o < bytes; o += 64) __builtin_prefetch(b + o, 0, 3);
    }

    // The rows that the current z piece and y piece q mix.
    const SweepRows<kTaps * kTaps>& xRows(int64_t q) {
        const size_t i = size_t(q - Pieces::kFirst);
        SweepRows<kTaps* kTaps>& r = xRows_[i];
        if (xReady_[i]) return r;
        const int64_t z0 = kernelTaps<K>(PiecePosition{piece_, 0.0}).first;
        const int64_t y0 = kernelTaps<K>(PiecePosition{q, 0.0}).first;
        const int32_t* guides[kTaps * kTaps];
        int guided = 0;
        for (int a = 0; a < kTaps; ++a) {
            const SliceTable<K>* t = window_.find(z0 + a);
            for (int b = 0; b < kTaps; ++b) {
                const int64_t y = y0 + b;
                const bool inside = t && y >= 0 && y < sampler_.ny();
                r.rows[a * kTaps + b] = inside ? t->row(y) : zeros();
                if (inside && t->rowGuide(y)) guides[guided++] = t->rowGuide(y);
            }
        }
        r.cells = kRowGuideCells;
        r.end = sampler_.nx() + Pieces::kLastOffset;
        r.ranges = &xRanges_[i * kRowGuideCells];
        mergeGuides<K>(guides, guided, r.cells, r.end, &xRanges_[i * kRowGuideCells]);
        keepEnds(r);
        xReady_[i] = true;
        return r;
    }

    // Sample j by the sampler's definition: its z in piece p, then y given z.
    void placeY(int64_t i, int64_t j, int64_t p) {
        PiecePosition pz = sampler_.zInPiece(j, p);
        const PiecePosition py = sampler_.invertY(pz, sampler_.generationIndex(j), window_);
        record(i, py, pz.tau);
    }

    // y given z for samples jb + i0 .. jb + i0 + n - 1, into the batch's arrays.
    void sweepY(int64_t p, int64_t jb, int64_t i0, int64_t n) {
        if (vector_) return sweepYVector(p, jb, i0, n);
        Lanes<kTaps> lanes(yRows_);
        for (int l = 0; l < int(n); ++l) {
            const int64_t i = i0 + l, j = jb + i;
            const PiecePosition pz = sampler_.zInPiece(j, p);
            const KernelTaps tz = kernelTaps<K>(pz);
            const int a = lanes.active;
            for (int b = 0; b < kTaps; ++b) lanes.w[a][b] = tz.w[b];
            const double total = cdfAtPiece<K>(lanes.series(a), lanes.rows.end);
            if (!(total > 0.0)) {  // rare: the sampler moves z off the boundary first
                placeY(i, j, p);
                continue;
            }
            const double u =
                ConditionalSampler<K>::unit(radicalInverse3(sampler_.generationIndex(j)));
            lanes.t[a] = massTarget(u, total);
            lanes.bracket(a, u);
            lanes.slot[a] = l;
            zTau_[size_t(i)] = pz.tau;
            ++lanes.active;
        }
        lanes.search();
        for (int a = 0; a < lanes.active; ++a) {
            const int64_t i = i0 + lanes.slot[a];
            if (const auto py = lanes.finish(a))
                record(i, *py, zTau_[size_t(i)]);
            else
                placeY(i, jb + i, p);
        }
    }

    void sweepYVector(int64_t p, int64_t jb, int64_t i0, int64_t n) {
        const size_t i = size_t(i0);
        uint32_t redo = sweepYX8<K>(sampler_.zMarginal(), p, yRows_, jb + i0, int(n), &zTau_[i],
                                    &yPiece_[i], &yTau_[i]);
        for (; redo; redo &= redo - 1) {
            const int64_t l = i0 + __builtin_ctz(redo);
            placeY(l, jb + l, p);
        }
    }

    void record(int64_t i, const PiecePosition& py, double zTau) {
        yPiece_[size_t(i)] = int32_t(py.piece);
        zTau_[size_t(i)] = zTau;
        yTau_[size_t(i)] = py.tau;
    }

    // Sample j by the sampler's definition, x given its y and z.
    void placeX(int64_t j, const PiecePosition& pz, PiecePosition py) {
        const PiecePosition px = sampler_.invertX(pz, py, sampler_.generationIndex(j), window_);
        cloud_.set(uint64_t(j - 1), ConditionalSampler<K>::position(px, py, pz));
    }

    // x given y and z for the samples order_[i0, i1), which share z piece p and y piece q.
    void sweepX(int64_t p, int64_t q, int64_t jb, int64_t i0, int64_t i1) {
        if (vector_) return sweepXVector(p, q, jb, i0, i1);
        Lanes<kTaps * kTaps> lanes(xRows(q));
        for (int64_t i = i0; i < i1; ++i) {
            const int64_t j = jb + order_[size_t(i)];
            const PiecePosition pz{p, sortedTau_[size_t(i)].z}, py{q, sortedTau_[size_t(i)].y};
            const KernelTaps tz = kernelTaps<K>(pz), ty = kernelTaps<K>(py);
            const int l = lanes.active;
            for (int a = 0; a < kTaps; ++a)
                for (int b = 0; b < kTaps; ++b) lanes.w[l][a * kTaps + b] = tz.w[a] * ty.w[b];
            const double total = cdfAtPiece<K>(lanes.series(l), lanes.rows.end);
            if (!(total > 0.0)) {  // rare: the sampler moves y off the boundary first
                placeX(j, pz, py);
                continue;
            }
            const double u =
                ConditionalSampler<K>::unit(radicalInverse5(sampler_.generationIndex(j)));
            lanes.t[l] = massTarget(u, total);
            lanes.bracket(l, u);
            lanes.slot[l] = int(i - i0);
            ++lanes.active;
        }
        lanes.search();
        for (int l = 0; l < lanes.active; ++l) {
            const size_t i = size_t(i0 + lanes.slot[l]);
            const int64_t j = jb + order_[i];
            const PiecePosition pz{p, sortedTau_[i].z}, py{q, sortedTau_[i].y};
            if (const auto px = lanes.finish(l))
                cloud_.set(uint64_t(j - 1), ConditionalSampler<K>::position(*px, py, pz));
            else
                placeX(j, pz, py);
        }
    }

    void sweepXVector(int64_t p, int64_t q, int64_t jb, int64_t i0, int64_t i1) {
        const size_t i = size_t(i0);
        const XSweepSamples samples{&order_[i], &sortedTau_[i], jb, p, q};
        uint32_t redo = sweepXX8<K>(xRows(q), sampler_.indexBits(), samples, int(i1 - i0), store_);
        for (; redo; redo &= redo - 1) {
            const size_t l = i + size_t(__builtin_ctz(redo));
            placeX(jb + order_[l], {p, sortedTau_[l].z}, {q, sortedTau_[l].y});
        }
    }

    const ConditionalSampler<K>& sampler_;
    const SliceTableWindow<K>& window_;
    PointCloud& cloud_;
    bool vector_;  // the sweeps run in conditional_x8
    int64_t lanes_;
    std::vector<double> zeros_;    // a padded prefix of zeros, for rows that do not exist
    std::vector<uint32_t> start_;  // first sorted slot of each y piece
    int64_t piece_ = std::numeric_limits<int64_t>::min();  // the z piece prepared
    SweepRows<kTaps> yRows_;
    std::vector<PieceRange> yRanges_;
    std::vector<SweepRows<kTaps * kTaps>> xRows_;  // by y piece, once xReady_
    std::vector<PieceRange> xRanges_;              // kRowGuideCells a y piece
    std::vector<bool> xReady_;
    PositionStore store_;
    // The batch's samples by their offset from its first sorted index: y
    // piece and offsets across the z and y pieces; and the offsets sorted by
    // y piece, with their offsets across the pieces side by side, so that
    // the sort writes two streams per y piece rather than three.
    std::vector<int32_t> yPiece_;
    std::vector<double> zTau_, yTau_;
    std::vector<uint16_t> order_;
    std::vector<PieceOffsets> sortedTau_;  // zTau_, yTau_ in the order of order_
};

// Blocks of z pieces whose slice tables fit the memory budget, in order.
template <KernelType K>
class BlockWalk {
  public:
    BlockWalk(const VolumeInfo& info, const PreprocessOptions& options,
              const ConditionalSampler<K>& sampler)
        : sampler_(sampler), end_(sampler.endPiece()) {
        const int64_t tableBytes = info.dims[1] * (info.dims[0] + 2 * kPrefixPad) * 8;
        const int64_t span = kTapHi<K> - kTapLo<K>;
        pieces_ = std::max<int64_t>(
            1, int64_t(options.slabBytes) / std::max<int64_t>(tableBytes, 1) - span);
    }

    /// The most slice tables a block needs at once.
    int64_t tablesHeld() const { return pieces_ + kTapHi<K> - kTapLo<K>; }

    // Calls f(pa, pb, jb, je) for each block of pieces [pa, pb) holding the
    // sorted indices [jb, je), with its slice tables in the window.
    template <class F>
    void forEach(SliceTableWindow<K>& window, const PreprocessOptions& options, F&& f) const {
        const int64_t first = sampler_.firstPiece();
        int64_t jb = 1;
        for (int64_t pa = first; pa < end_; pa += pieces_) {
            const int64_t pb = std::min(pa + pieces_, end_);
            const int64_t je = pb == end_ ? sampler_.endJ() : sampler_.firstJ(pb);
            if (jb < je) {
                window.require(pa + kTapLo<K>, pb - 1 + kTapHi<K>);
                f(pa, pb, jb, je);
            }
            jb = je;
            if (options.progress)
                options.progress("sample", double(pb - first) / double(end_ - first));
        }
    }

  private:
    const ConditionalSampler<K>& sampler_;
    int64_t end_, pieces_ = 1;
};

// The sorted indices [jb, je) of one batch, all in z piece `piece`.
struct BatchSpan {
    int64_t piece, jb, je;
};

// Batches a worker takes at a time; one who is done early takes over half
// of another's part (parallelForBalanced). A worker keeps its PieceBatch
// from one batch to the next whatever this is, and a part of one batch
// leaves the least for the last worker to finish alone.
constexpr int64_t kPartBatches = 1;

template <KernelType K>
void sampleConditionalWith(SlabSource& source, const SliceMasses& masses,
                           const PreprocessOptions& options, PointCloud& cloud) {
    const ConditionalSampler<K> sampler(source.info(), masses, cloud);
    const BlockWalk<K> blocks(source.info(), options, sampler);
    SliceTableWindow<K> window(source, blocks.tablesHeld());
    blocks.forEach(window, options, [&](int64_t pa, int64_t pb, int64_t jb, int64_t je) {
        // Sorted indices of each piece of the block: pieceJ[p - pa] .. pieceJ[p - pa + 1].
        std::vector<int64_t> pieceJ{jb};
        for (int64_t p = pa + 1; p < pb; ++p) pieceJ.push_back(sampler.firstJ(p));
        pieceJ.push_back(je);
        // The batches of each piece, handed to the workers a few at a time;
        // a worker keeps its PieceBatch, and the z piece it prepared, from
        // one to the next.
        std::vector<BatchSpan> spans;
        for (int64_t p = pa; p < pb; ++p)
            for (int64_t b = pieceJ[size_t(p - pa)], e = pieceJ[size_t(p - pa) + 1]; b < e;
                 b += PieceBatch<K>::kBatch)
                spans.push_back({p, b, std::min(e, b + PieceBatch<K>::kBatch)});
        std::vector<std::optional<PieceBatch<K>>> batches{size_t(workerCount())};
        auto placeSpans = [&](int w, int64_t b, int64_t e) {
            std::optional<PieceBatch<K>>& batch = batches[size_t(w)];
            if (!batch) batch.emplace(sampler, window, cloud, options.vectorLoops);
            for (int64_t i = b; i < e; ++i)
                batch->place(spans[size_t(i)].piece, spans[size_t(i)].jb, spans[size_t(i)].je);
        };
        parallelForBalanced(0, int64_t(spans.size()), kPartBatches, placeSpans);
    });
    sortedToGenerationOrder(cloud);
}

template <KernelType K>
void sampleConditionalDirectWith(SlabSource& source, const SliceMasses& masses,
                                 const PreprocessOptions& options, PointCloud& cloud) {
    const ConditionalSampler<K> sampler(source.info(), masses, cloud);
    const BlockWalk<K> blocks(source.info(), options, sampler);
    SliceTableWindow<K> window(source, blocks.tablesHeld());
    blocks.forEach(window, options, [&](int64_t pa, int64_t pb, int64_t jb, int64_t je) {
        parallelFor(jb, je, 1 << 12, [&](int, int64_t b, int64_t e) {
            for (int64_t j = b; j < e; ++j)
                cloud.set(sampler.generationIndex(j) - 1, sampler.position(j, pa, pb, window));
        });
    });
}

}  // namespace

void sampleConditional(SlabSource& source, const SliceMasses& masses,
                       const PreprocessOptions& options, PointCloud& cloud) {
    switch (options.kernel) {
        case KernelType::Box:
            return sampleConditionalWith<KernelType::Box>(source, masses, options, cloud);
        case KernelType::Tent:
            return sampleConditionalWith<KernelType::Tent>(source, masses, options, cloud);
        case KernelType::BSpline:
            return sampleConditionalWith<KernelType::BSpline>(source, masses, options, cloud);
    }
}

void sampleConditionalDirect(SlabSource& source, const SliceMasses& masses,
                             const PreprocessOptions& options, PointCloud& cloud) {
    switch (options.kernel) {
        case KernelType::Box:
            return sampleConditionalDirectWith<KernelType::Box>(source, masses, options, cloud);
        case KernelType::Tent:
            return sampleConditionalDirectWith<KernelType::Tent>(source, masses, options, cloud);
        case KernelType::BSpline:
            return sampleConditionalDirectWith<KernelType::BSpline>(source, masses, options, cloud);
    }
}

}  // namespace mcvr
