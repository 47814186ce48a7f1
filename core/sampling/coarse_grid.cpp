#include "core/sampling/coarse_grid.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/util/error.h"
#include "core/volume/slab_walk.h"
#include "core/volume/volume_hash.h"

namespace mcvr {

std::string coarseFitName(CoarseFit fit) {
    return fit == CoarseFit::TentMean ? "tent" : "block";
}

CoarseFit parseCoarseFit(const std::string& name) {
    if (name == "tent") return CoarseFit::TentMean;
    if (name == "block") return CoarseFit::BlockMean;
    throw ArgumentError("unknown coarse fit '" + name + "' (expected tent or block)");
}

bool isResidualFactor(int factor) {
    return factor == 2 || factor == 4 || factor == 8;
}

int64_t coarseKnots(int64_t n, int factor) {
    return (n - 1 + factor - 1) / factor + 1;
}

CoarseGrid CoarseGrid::zero(const std::array<int64_t, 3>& fine, int factor) {
    if (!isResidualFactor(factor))
        throw ArgumentError("a residual cloud's coarse factor K is 2, 4 or 8, not " +
                            std::to_string(factor));
    CoarseGrid grid;
    grid.factor = factor;
    grid.fine = fine;
    for (int a = 0; a < 3; ++a) grid.dims[size_t(a)] = coarseKnots(fine[size_t(a)], factor);
    grid.values.assign(size_t(grid.knotCount()), 0.0f);
    return grid;
}

namespace {

// The knots a fine voxel adds to, with their weights: at most two per axis.
struct Taps {
    int64_t knot[2] = {0, 0};
    double weight[2] = {0.0, 0.0};
    int count = 0;
};

Taps fitTaps(int64_t i, int factor, CoarseFit fit, int64_t knots) {
    Taps taps;
    const int64_t j = i / factor, r = i - j * factor;
    const auto add = [&](int64_t knot, double w) {
        if (knot < knots && w > 0.0) {
            taps.knot[taps.count] = knot;
            taps.weight[taps.count++] = w;
        }
    };
    if (fit == CoarseFit::TentMean) {
        add(j, 1.0 - double(r) / factor);
        add(j + 1, double(r) / factor);
    } else {
        add(2 * r < factor ? j : j + 1, 1.0);
    }
    return taps;
}

std::vector<Taps> axisTaps(int64_t n, int factor, CoarseFit fit, std::vector<double>& sums) {
    const int64_t knots = coarseKnots(n, factor);
    std::vector<Taps> taps(static_cast<size_t>(n));
    sums.assign(size_t(knots), 0.0);
    for (int64_t i = 0; i < n; ++i) {
        taps[size_t(i)] = fitTaps(i, factor, fit, knots);
        for (int t = 0; t < taps[size_t(i)].count; ++t)
            sums[size_t(taps[size_t(i)].knot[t])] += taps[size_t(i)].weight[t];
    }
    return taps;
}

// Weighted sums of the knots, one coarse slice at a time: a coarse slice
// is finished once the fine slices past its last tap have been added.
class CoarseAccumulator {
  public:
    CoarseAccumulator(CoarseGrid& grid, CoarseFit fit) : grid_(grid) {
        for (int a = 0; a < 3; ++a)
            taps_[a] = axisTaps(grid.fine[size_t(a)], grid.factor, fit, weights_[a]);
        plane_.resize(size_t(grid.dims[0] * grid.dims[1]));
        row_.resize(size_t(grid.dims[0]));
    }

    void addSlice(int64_t z, const float* slice) {
        planeSums(slice);
        const Taps& tz = taps_[2][size_t(z)];
        for (int t = 0; t < tz.count; ++t) {
            std::vector<double>& sums = open_[tz.knot[t]];
            sums.resize(plane_.size(), 0.0);
            for (size_t q = 0; q < plane_.size(); ++q) sums[q] += tz.weight[t] * plane_[q];
        }
        // Knot k takes no slice past K (k + 1), nor past the volume's last.
        while (!open_.empty() && (open_.begin()->first + 1) * grid_.factor <= z)
            finish(open_.begin()->first);
    }

    void finishAll() {
        while (!open_.empty()) finish(open_.begin()->first);
    }

  private:
    void planeSums(const float* slice) {
        const int64_t nx = grid_.fine[0], ny = grid_.fine[1], cx = grid_.dims[0];
        std::fill(plane_.begin(), plane_.end(), 0.0);
        for (int64_t y = 0; y < ny; ++y) {
            std::fill(row_.begin(), row_.end(), 0.0);
            const float* p = slice + y * nx;
            for (int64_t x = 0; x < nx; ++x) {
                const Taps& tx = taps_[0][size_t(x)];
                for (int t = 0; t < tx.count; ++t) row_[size_t(tx.knot[t])] += tx.weight[t] * p[x];
            }
            const Taps& ty = taps_[1][size_t(y)];
            for (int t = 0; t < ty.count; ++t)
                for (int64_t j = 0; j < cx; ++j)
                    plane_[size_t(ty.knot[t] * cx + j)] += ty.weight[t] * row_[size_t(j)];
        }
    }

    void finish(int64_t k) {
        const std::vector<double>& sums = open_.at(k);
        const int64_t cx = grid_.dims[0], cy = grid_.dims[1];
        for (int64_t j = 0; j < cy; ++j)
            for (int64_t i = 0; i < cx; ++i) {
                const double w =
                    weights_[0][size_t(i)] * weights_[1][size_t(j)] * weights_[2][size_t(k)];
                grid_.values[size_t((k * cy + j) * cx + i)] =
                    w > 0.0 ? static_cast<float>(sums[size_t(j * cx + i)] / w) : 0.0f;
            }
        open_.erase(k);
    }

    CoarseGrid& grid_;
    std::vector<Taps> taps_[3];
    std::vector<double> weights_[3];
    std::vector<double> plane_, row_;
    std::map<int64_t, std::vector<double>> open_;
};

// Where fine index i falls between the knots: the knot below and the
// fraction of the way to the next one.
struct Lerp {
    int64_t knot = 0;
    float t = 0.0f;
};

Lerp lerpAt(int64_t i, int factor, int64_t knots) {
    const int64_t j = std::min(i / factor, knots - 1);
    return {j, j + 1 < knots ? float(i - j * factor) / float(factor) : 0.0f};
}

}  // namespace

CoarseGrid fitCoarseGrid(SlabSource& source, int factor, CoarseFit fit, std::string* volumeHash) {
    const VolumeInfo& info = source.info();
    CoarseGrid grid = CoarseGrid::zero(info.dims, factor);
    CoarseAccumulator sums(grid, fit);
    VolumeHasher hasher = VolumeHasher::forVolume(info);
    const int64_t n = info.sliceVoxels();
    forEachSlab(source, [&](std::span<const float> slab, int64_t first) {
        hasher.update(slab);
        for (int64_t s = 0; s < int64_t(slab.size()) / n; ++s)
            sums.addSlice(first + s, slab.data() + s * n);
    });
    sums.finishAll();
    if (volumeHash) *volumeHash = hasher.hex();
    return grid;
}

void predictSlice(const CoarseGrid& grid, int64_t z, std::span<float> out) {
    const int64_t nx = grid.fine[0], ny = grid.fine[1], cx = grid.dims[0], cy = grid.dims[1];
    if (out.size() < size_t(nx * ny))
        throw ArgumentError("predictSlice needs room for a whole slice");
    const Lerp lz = lerpAt(z, grid.factor, grid.dims[2]);
    const int64_t kz1 = std::min(lz.knot + 1, grid.dims[2] - 1);
    std::vector<float> plane(static_cast<size_t>(cx * cy)), row(static_cast<size_t>(cx));
    for (int64_t q = 0; q < cx * cy; ++q)
        plane[size_t(q)] = (1.0f - lz.t) * grid.values[size_t(lz.knot * cx * cy + q)] +
                           lz.t * grid.values[size_t(kz1 * cx * cy + q)];
    std::vector<Lerp> lx(static_cast<size_t>(nx));
    for (int64_t x = 0; x < nx; ++x) lx[size_t(x)] = lerpAt(x, grid.factor, cx);
    for (int64_t y = 0; y < ny; ++y) {
        const Lerp ly = lerpAt(y, grid.factor, cy);
        const int64_t jy1 = std::min(ly.knot + 1, cy - 1);
        for (int64_t i = 0; i < cx; ++i)
            row[size_t(i)] = (1.0f - ly.t) * plane[size_t(ly.knot * cx + i)] +
                             ly.t * plane[size_t(jy1 * cx + i)];
        float* o = out.data() + y * nx;
        for (int64_t x = 0; x < nx; ++x) {
            const Lerp& l = lx[size_t(x)];
            const int64_t i1 = std::min(l.knot + 1, cx - 1);
            o[x] = (1.0f - l.t) * row[size_t(l.knot)] + l.t * row[size_t(i1)];
        }
    }
}

}  // namespace mcvr
