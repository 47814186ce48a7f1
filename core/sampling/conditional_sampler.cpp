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
// sample j is generation index k = reverse_m(j), with no sort.

#include <algorithm>
#include <bit>
#include <cassert>
#include <deque>

#include "core/sampling/kernel_inversion.h"
#include "core/sampling/radical_inverse.h"
#include "core/sampling/sampler_passes.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace mcvr {
namespace {

// Padded prefix sums along x of every row of one slice, and along y of the
// row sums: everything the y and x conditionals read from that slice.
struct SliceTable {
    int64_t z = 0;
    std::vector<double> rows;  // ny rows of (nx + 2 pad) padded prefixes
    std::vector<double> sums;  // ny + 2 pad padded prefix of row sums

    void build(int64_t slice, const float* f, int64_t nx, int64_t ny) {
        z = slice;
        const int64_t stride = nx + 2 * kPrefixPad;
        rows.assign(size_t(ny * stride), 0.0);
        sums.assign(size_t(ny + 2 * kPrefixPad), 0.0);
        double sumRun = 0.0;
        for (int64_t j = 0; j < ny; ++j) {
            double* p = rows.data() + j * stride + kPrefixPad;
            double run = 0.0;
            for (int64_t i = 0; i < nx; ++i) p[i] = run += f[j * nx + i];
            for (int64_t i = nx; i < nx + kPrefixPad; ++i) p[i] = run;
            sums[size_t(kPrefixPad + j)] = sumRun += run;
        }
        for (int64_t j = ny; j < ny + kPrefixPad; ++j) sums[size_t(kPrefixPad + j)] = sumRun;
    }
    const double* row(int64_t j, int64_t nx) const {
        return rows.data() + j * (nx + 2 * kPrefixPad) + kPrefixPad;
    }
    const double* rowSums() const { return sums.data() + kPrefixPad; }
};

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
constexpr int64_t kTapLo = K == KernelType::BSpline ? -1 : 0;  // first slice a piece reads
template <KernelType K>
constexpr int64_t kTapHi = K == KernelType::Box ? 0 : (K == KernelType::Tent ? 1 : 2);

// The slice tables that the pieces being sampled need, read in order.
class SliceWindow {
public:
    SliceWindow(SlabSource& source) : source_(source), info_(source.info()) {
        buffer_.resize(size_t(info_.sliceVoxels()));
    }

    // Makes slices [lo, hi] (clamped to the volume) available.
    void require(int64_t lo, int64_t hi) {
        while (!tables_.empty() && tables_.front().z < lo) tables_.pop_front();
        hi = std::min(hi, info_.dims[2] - 1);
        while (next_ <= hi) {
            if (source_.read(1, buffer_) != 1)
                throw VolumeError(info_.path + ": the data ended at slice " +
                                  std::to_string(next_) + " on the second pass");
            if (next_ >= lo) {
                tables_.emplace_back();
                tables_.back().build(next_, buffer_.data(), info_.dims[0], info_.dims[1]);
            }
            ++next_;
        }
    }

    const SliceTable* find(int64_t z) const {
        if (tables_.empty() || z < tables_.front().z || z > tables_.back().z) return nullptr;
        return &tables_[size_t(z - tables_.front().z)];
    }

private:
    SlabSource& source_;
    const VolumeInfo& info_;
    std::vector<float> buffer_;
    std::deque<SliceTable> tables_;
    int64_t next_ = 0;
};

template <KernelType K>
class ConditionalSampler {
public:
    ConditionalSampler(const VolumeInfo& info, const SliceMasses& masses, PointCloud& cloud)
        : nx_(info.dims[0]), ny_(info.dims[1]), nz_(info.dims[2]), cloud_(cloud) {
        zPrefix_.assign(size_t(nz_ + 2 * kPrefixPad), 0.0);
        double run = 0.0;
        for (int64_t z = 0; z < nz_ + kPrefixPad; ++z) {
            if (z < nz_) run += masses.slice[size_t(z)];
            zPrefix_[size_t(kPrefixPad + z)] = run;
        }
        m_ = std::countr_one(cloud.size());
        assert(cloud.size() == (uint64_t(1) << m_) - 1);
        uScale_ = 1.0 / double(uint64_t(1) << m_);
    }

    int64_t firstPiece() const { return KernelPieces<K>::kFirst; }
    int64_t endPiece() const { return nz_ + KernelPieces<K>::kLastOffset; }

    PiecePosition zOf(int64_t j) const {
        return invertSeries<K>(PrefixSeries{zPrefix_.data() + kPrefixPad}, nz_, double(j) * uScale_);
    }

    // First sorted index j (1..M+1) whose z falls in piece `piece` or later.
    int64_t firstJ(int64_t piece) const {
        int64_t lo = 1, hi = int64_t(cloud_.size()) + 1;
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (zOf(mid).piece >= piece) hi = mid; else lo = mid + 1;
        }
        return lo;
    }

    // Places sample j, whose z lies in pieces [pa, pb) of the window.
    void place(int64_t j, int64_t pa, int64_t pb, const SliceWindow& window) const {
        PiecePosition pz = clampPiece(zOf(j), pa, pb);
        const uint64_t k = reverseBits(uint64_t(j), m_);
        MixSeries ys = ySeries(pz, window);
        if (!(cdfAtPiece<K>(ys, ny_ + KernelPieces<K>::kLastOffset) > 0.0)) {
            pz.tau = pz.tau < 0.5 ? 1e-9 : 1.0 - 1e-9;  // on a boundary with no mass
            ys = ySeries(pz, window);
        }
        PiecePosition py = invertSeries<K>(ys, ny_, unit(radicalInverse3(k)));
        MixSeries xs = xSeries(pz, py, window);
        if (!(cdfAtPiece<K>(xs, nx_ + KernelPieces<K>::kLastOffset) > 0.0)) {
            py.tau = py.tau < 0.5 ? 1e-9 : 1.0 - 1e-9;
            xs = xSeries(pz, py, window);
        }
        const PiecePosition px = invertSeries<K>(xs, nx_, unit(radicalInverse5(k)));
        cloud_.set(k - 1, glm::dvec3(coordinate(px), coordinate(py), coordinate(pz)));
    }

private:
    static double unit(double u) { return std::min(u, 1.0 - 0x1.0p-53); }
    static double coordinate(const PiecePosition& p) { return pieceStart<K>(p.piece) + p.tau; }

    // Rounding can put a boundary sample one piece outside its block.
    static PiecePosition clampPiece(PiecePosition p, int64_t pa, int64_t pb) {
        if (p.piece < pa) return {pa, 0.0};
        if (p.piece >= pb) return {pb - 1, 1.0};
        return p;
    }

    MixSeries ySeries(const PiecePosition& pz, const SliceWindow& window) const {
        const KernelTaps tz = kernelTaps<K>(pz);
        MixSeries s;
        for (int a = 0; a < tz.count; ++a)
            if (const SliceTable* t = window.find(tz.first + a); t && tz.w[a] > 0.0)
                s.add(t->rowSums(), tz.w[a]);
        return s;
    }

    MixSeries xSeries(const PiecePosition& pz, const PiecePosition& py,
                      const SliceWindow& window) const {
        const KernelTaps tz = kernelTaps<K>(pz), ty = kernelTaps<K>(py);
        MixSeries s;
        for (int a = 0; a < tz.count; ++a) {
            const SliceTable* t = window.find(tz.first + a);
            if (!t || !(tz.w[a] > 0.0)) continue;
            for (int b = 0; b < ty.count; ++b) {
                const int64_t j = ty.first + b;
                if (j >= 0 && j < ny_ && ty.w[b] > 0.0) s.add(t->row(j, nx_), tz.w[a] * ty.w[b]);
            }
        }
        return s;
    }

    int64_t nx_, ny_, nz_;
    PointCloud& cloud_;
    std::vector<double> zPrefix_;
    int m_ = 0;
    double uScale_ = 0.0;
};

template <KernelType K>
void sampleConditionalWith(SlabSource& source, const SliceMasses& masses,
                           const PreprocessOptions& options, PointCloud& cloud) {
    const VolumeInfo& info = source.info();
    const ConditionalSampler<K> sampler(info, masses, cloud);
    SliceWindow window(source);
    const int64_t tableBytes = info.dims[1] * (info.dims[0] + 2 * kPrefixPad) * 8;
    const int64_t span = kTapHi<K> - kTapLo<K>;
    const int64_t blockPieces =
        std::max<int64_t>(1, int64_t(options.slabBytes) / std::max<int64_t>(tableBytes, 1) - span);
    const int64_t first = sampler.firstPiece(), end = sampler.endPiece();
    int64_t jb = 1;
    for (int64_t pa = first; pa < end; pa += blockPieces) {
        const int64_t pb = std::min(pa + blockPieces, end);
        const int64_t je = pb == end ? int64_t(cloud.size()) + 1 : sampler.firstJ(pb);
        if (jb < je) {
            window.require(pa + kTapLo<K>, pb - 1 + kTapHi<K>);
            parallelFor(jb, je, 1 << 12, [&](int, int64_t b, int64_t e) {
                for (int64_t j = b; j < e; ++j) sampler.place(j, pa, pb, window);
            });
        }
        jb = je;
        if (options.progress) options.progress("sample", double(pb - first) / double(end - first));
    }
}

}  // namespace

void sampleConditional(SlabSource& source, const SliceMasses& masses,
                       const PreprocessOptions& options, PointCloud& cloud) {
    switch (options.kernel) {
        case KernelType::Box: return sampleConditionalWith<KernelType::Box>(source, masses, options, cloud);
        case KernelType::Tent:
            return sampleConditionalWith<KernelType::Tent>(source, masses, options, cloud);
        case KernelType::BSpline:
            return sampleConditionalWith<KernelType::BSpline>(source, masses, options, cloud);
    }
}

}  // namespace mcvr
