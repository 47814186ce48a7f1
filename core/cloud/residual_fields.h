#pragma once
// What makes a cloud a residual cloud (format version 3): its samples are
// drawn from the signed residuals of the density against a coarse grid
// (core/sampling/coarse_grid.h), the positive part and the negative part
// each in chunks of their own, and its file holds the coarse grid before the
// chunks (cloud_format.h). The chunks' signs follow from these fields and the
// chunk layout alone (residualChunkSigns), so a sample's sign costs no bits.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mcvr {

struct CloudHeader;

struct ResidualFields {
    int factor = 2;            ///< K: knots every K voxels
    std::string fit = "tent";  ///< coarseFitName() of the knots' fit
    /// Masses in voxel units (sums of samples): F of the density, and the
    /// positive and negative parts of D = sum |v_i - g(x_i)|.
    double densityMass = 0.0;
    double positiveMass = 0.0;
    double negativeMass = 0.0;

    double residualMass() const { return positiveMass + negativeMass; }
    bool operator==(const ResidualFields&) const = default;
};

/// The "residual" object of a header's JSON.
nlohmann::json residualJson(const ResidualFields& r);
/// Reads and checks it; throws CloudError naming the field.
ResidualFields readResidualFields(const nlohmann::json& j);

/// +1 or -1 per chunk of a residual cloud's layout: the first chunk
/// positive and the second negative when both parts have mass, then each
/// chunk the sign that keeps the positive share of the samples so far
/// nearest the positive share of D; one sign throughout when the other part
/// has no mass. Empty for a cloud that is not residual.
std::vector<int> residualChunkSigns(const CloudHeader& header);

/// The samples a residual cloud's image needs before it is unbiased: up to
/// the first sample of the first chunk of the other sign (residual_film.h);
/// 0 when one sign holds all of the residual's mass or the cloud is plain.
uint64_t samplesForBothSigns(const CloudHeader& header);

/// Samples of each sign among the first `samples` of a residual cloud.
struct SignedCounts {
    uint64_t positive = 0;
    uint64_t negative = 0;
};
SignedCounts residualPrefixCounts(const CloudHeader& header, uint64_t samples);

}  // namespace mcvr
