#pragma once
// How a volume's values become densities: a rescale (value = slope * stored
// + intercept), then one transfer: Hounsfield units to linear attenuation,
// a window, or a piecewise-linear table. It is applied to the samples as
// slabs are read, before the kernel reconstructs them, so that every sampler
// and reference integrates the same non-negative densities and stays exact
// for them. It is part of a cloud's identity (CloudHeader::contentHash).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace mcvr {

/// A straight line from stored values to values: slope * stored + intercept
/// (DICOM's Rescale Slope and Intercept, NIfTI's scl_slope and scl_inter).
struct Rescale {
    double slope = 1.0;
    double intercept = 0.0;

    bool isIdentity() const { return slope == 1.0 && intercept == 0.0; }
    double apply(double stored) const { return slope * stored + intercept; }
    bool operator==(const Rescale&) const = default;
};

/// One point of a transfer function: the density at a value.
struct TransferPoint {
    double value = 0.0;
    double density = 0.0;
    bool operator==(const TransferPoint&) const = default;
};

/// What follows the rescale.
enum class DensityTransfer {
    None,        ///< the values are the densities (negative ones are refused or clamped)
    Hounsfield,  ///< mu = mu_water (1 + HU / 1000) above the floor, 0 at and below it
    Window,      ///< 0 at and below low, a ramp to 1 at high, 1 above
    Table,       ///< piecewise linear through points, constant beyond the ends
};

/// The linear attenuation of water that --density hu assumes, in mm^-1:
/// 0.22 cm^2/g at about 50 keV (NIST), plastimatch drr's value, so that its
/// radiographs of a CT are this project's.
inline constexpr double kMuWater = 0.022;
/// Hounsfield units at and below which --density hu gives 0: plastimatch
/// drr's threshold, which keeps air and its noise out of the integral.
inline constexpr double kHuFloor = -800.0;
/// Most points a transfer table may have.
inline constexpr size_t kMaxTransferPoints = 1024;

struct DensityMapping {
    Rescale rescale;  ///< applied to the values first
    DensityTransfer transfer = DensityTransfer::None;
    double muWater = kMuWater;          ///< Hounsfield
    double huFloor = kHuFloor;          ///< Hounsfield
    double low = 0.0;                   ///< Window
    double high = 1.0;                  ///< Window
    std::vector<TransferPoint> points;  ///< Table: values strictly increasing
    /// The preset or file it came from ("bone", "lungs.json"), for people;
    /// not part of the identity.
    std::string label;

    /// Whether it leaves every value as it is (no rescale, no transfer).
    bool isIdentity() const { return rescale.isIdentity() && transfer == DensityTransfer::None; }
    /// The density of one value: the transfers give no negative density.
    double map(double value) const;
    /// Maps samples in place; parallel over the cores for long spans.
    void apply(std::span<float> samples) const;
    /// "rescale 1, -1024; window -160 .. 240 (soft-tissue)", for people.
    std::string describe() const;
    /// Why it cannot be used ("" when it can): a window with low >= high,
    /// a table out of order, a non-finite or non-positive parameter.
    std::string problem() const;
    bool operator==(const DensityMapping&) const = default;
};

/// The mapping as the JSON object of cloud headers and stream messages:
/// {"rescale": [S, I]} when not the identity, then one of {"hu": {"water":
/// MU, "floor": HU}}, {"window": [LOW, HIGH]} or {"table": [[V, D], ...]},
/// and "label" when `withLabel` and there is one.
void toJson(nlohmann::json& j, const DensityMapping& m, bool withLabel);
/// Reads what toJson writes, strictly: unknown fields, two transfers, bad
/// numbers are ArgumentError naming `where` and the field.
DensityMapping densityFromJson(const nlohmann::json& j, const std::string& where);
/// The compact JSON text of the mapping without its label: equal for equal
/// mappings, the form a cloud's identity and a cache key hold.
std::string identityText(const DensityMapping& m);

/// "SLOPE,INTERCEPT", both finite, the slope not 0. Throws ArgumentError
/// naming `option`.
Rescale parseRescale(std::string_view text, std::string_view option);

/// A CT window by name, with its width and level.
struct WindowPreset {
    const char* name;
    double width, level;
    double low() const { return level - width / 2; }
    double high() const { return level + width / 2; }
};
/// bone (W 1800, L 400), soft-tissue (W 400, L 40) and lung (W 1500,
/// L -600), in Hounsfield units.
std::span<const WindowPreset> windowPresets();

/// "LOW,HIGH" or a preset's name, as a window mapping (labelled with the
/// preset's name). Throws ArgumentError naming `option`.
DensityMapping parseWindow(std::string_view text, std::string_view option);

/// "hu" (or "values", the identity) as a transfer. Throws ArgumentError.
DensityTransfer parseDensityName(std::string_view text, std::string_view option);

/// A transfer function file's text: {"points": [[VALUE, DENSITY], ...]}
/// with 2 to kMaxTransferPoints points, values strictly increasing,
/// densities finite and non-negative; "description" may say what it is for.
/// Throws ArgumentError naming `where` (the file) and what is wrong.
DensityMapping parseTransferFunction(std::string_view text, const std::string& where);
/// Reads and parses a transfer function file (at most 1 MiB), labelled with
/// its file name. Throws ArgumentError naming the file as `shownAs` (its
/// path when empty: a server names its files without its folders).
DensityMapping readTransferFunction(const std::string& path, const std::string& shownAs = "");

}  // namespace mcvr
