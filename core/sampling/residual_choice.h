#pragma once
// `--residual auto`: whether a residual cloud, and of which coarse factor K,
// reaches one gray level at the cloud's target image in fewer bytes than
// the plain cloud. Each candidate's cost is measured on the volume itself:
// its residual mass D (the samples for equal error scale as (D/F)^2, Eq. 17's
// residual analogue) and its coarse grid's section, encoded; the bytes a
// sample are the same estimate for every candidate, as all are set-coded on
// the same cells.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud/image_target.h"
#include "core/sampling/residual_preprocess.h"

namespace mcvr {

/// One way to draw the cloud, and what one gray level costs with it.
struct ResidualCandidate {
    int factor = 0;          ///< K, or 0 for the plain cloud
    double share = 1.0;      ///< D/F (1 for the plain cloud)
    uint64_t samples = 0;    ///< to one gray level at the target image
    size_t coarseBytes = 0;  ///< the coarse grid's section
    double bytes = 0.0;      ///< samples at the bytes a sample, plus the section
};

struct ResidualChoice {
    std::vector<ResidualCandidate> candidates;  ///< plain first, then K = 2, 4, 8
    size_t chosen = 0;                          ///< the candidate of fewest bytes
    std::optional<ResidualPlan> plan;           ///< the chosen one's, unless plain
    std::string volumeHash;                     ///< hashVolume()'s, which the plans compute

    const ResidualCandidate& best() const { return candidates[chosen]; }
};

/// Plans a residual cloud of each factor (two passes over the volume each)
/// and chooses among them and the plain cloud; `plainSamples` is the plain
/// cloud's count for one gray level at the target image (Eq. 17), and
/// `bytesPerSample` what a sample takes. Reports each planned factor to
/// options.progress as the phase "choose". Throws as planResidual does.
ResidualChoice chooseResidual(SlabSource& source, const PreprocessOptions& options,
                              uint64_t plainSamples, double bytesPerSample);

/// chooseResidual for one gray level at `target` (at its deepest zoom),
/// else at 512^2, at the bytes a sample of the layout `options` give (a
/// uniform density's for set coding, uniformSetBytesPerSample).
ResidualChoice chooseResidualFor(SlabSource& source, const PreprocessOptions& options,
                                 const std::optional<ImageTarget>& target);

/// "plain" or "K = 4", then D/F, samples and bytes: one line of a table.
std::string describeCandidate(const ResidualCandidate& c);

}  // namespace mcvr
