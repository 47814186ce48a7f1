#pragma once
// Preprocessing of a residual cloud: the coarse grid of the volume and the
// signed samples of its residuals, the positive part and the negative part
// each drawn by the cloud's sampler (Monte Carlo, quasi-Monte Carlo or
// hybrid) from that part's density, and laid into the chunks of their sign
// (residualChunkSigns), so that each sign's samples are a prefix of its own
// unbiased cloud in every prefix of the whole.

#include "core/cloud/point_cloud.h"
#include "core/sampling/coarse_grid.h"
#include "core/sampling/preprocess.h"

namespace mcvr {

/// The knots' fit each factor draws with: the one of smaller D on the
/// project's CT volumes (tent means at K = 2, block means at 4 and 8).
CoarseFit defaultCoarseFit(int factor);

struct ResidualCloud {
    PointCloud cloud;  ///< header().residual is set
    CoarseGrid coarse;
};

/// Reads the volume five times (the fit, the residual masses, and two
/// passes for each sign's sampler). A volume the grid predicts exactly (D =
/// 0) gives a cloud of no samples. Throws ArgumentError for a factor other
/// than 2, 4, 8, a kernel other than the tent (the box reconstruction of
/// g(x_i) is piecewise constant, not g, and the B-spline's is smoothed, so
/// neither adds up to the density with the coarse image), and attributes.
ResidualCloud preprocessResidual(SlabSource& source, const PreprocessOptions& options, int factor);

/// The first two of those passes alone: the cloud's coarse grid and its
/// header, whose content hash is then the cloud's before a sample is drawn
/// (what a cache keys on). Throws as preprocessResidual does.
struct ResidualPlan {
    CloudHeader header;
    CoarseGrid coarse;
};
ResidualPlan planResidual(SlabSource& source, const PreprocessOptions& options, int factor);

/// The other three: the samples of the cloud `plan` describes, drawn with
/// the `options` it was planned with.
ResidualCloud drawResidual(SlabSource& source, const PreprocessOptions& options, ResidualPlan plan);

}  // namespace mcvr
