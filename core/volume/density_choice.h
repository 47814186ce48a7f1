#pragma once
// A density mapping as people spell it: the text of `preprocess`'s options
// and of the server's query parameters (density, mu_water, hu_floor, window,
// tf, rescale), turned into one DensityMapping by one set of rules, so that
// the command line, the HTTP queries and the client agree on what each
// spelling means and on what may not be combined.

#include <optional>
#include <string>

#include "core/volume/density_mapping.h"

namespace mcvr {

/// How the caller spells each choice in messages ("--mu-water" on the
/// command line, "mu_water" in a query).
struct DensityNames {
    std::string density = "--density";
    std::string muWater = "--mu-water";
    std::string huFloor = "--hu-floor";
    std::string window = "--window";
    std::string tf = "--tf";
    std::string rescale = "--rescale";
};

/// The choices, each absent when not given. `table` is the transfer
/// function already read (from a file the caller resolves).
struct DensityChoice {
    std::optional<std::string> density;  ///< "hu" or "values"
    std::optional<std::string> muWater;
    std::optional<std::string> huFloor;
    std::optional<std::string> window;  ///< "LOW,HIGH" or a preset's name
    std::optional<DensityMapping> table;
    std::optional<std::string> rescale;  ///< "SLOPE,INTERCEPT"

    bool empty() const { return !density && !muWater && !huFloor && !window && !table && !rescale; }
};

/// The mapping the choices give (the identity when none is given). Throws
/// ArgumentError naming the choice for a bad value, two transfers at once,
/// or Hounsfield parameters without `density hu`.
DensityMapping chooseDensity(const DensityChoice& choice, const DensityNames& names = {});

}  // namespace mcvr
