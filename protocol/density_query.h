#pragma once
// The density mapping of a request's query: density (hu or values),
// mu_water, hu_floor, window (LOW,HIGH or a preset), tf (a transfer
// function file the server holds, by name) and rescale (SLOPE,INTERCEPT),
// spelled and combined as `preprocess`'s options are (core/volume/
// density_choice.h). Shared by the cloud and the image queries.

#include <functional>
#include <map>
#include <string>

#include "core/volume/density_mapping.h"

namespace mcvr::protocol {

using Query = std::map<std::string, std::string>;

/// Reads the transfer function a `tf` parameter names; throws
/// ParameterError or ApiFailure for one the server does not hold.
using TransferLookup = std::function<DensityMapping(const std::string& name)>;

/// Whether `key` is one of the density parameters.
bool isDensityParameter(const std::string& key);
/// "density, mu_water, hu_floor, window, tf, rescale", for messages.
const char* densityParameterNames();

/// The mapping the query's density parameters give: the identity when it
/// has none. `tf` is resolved through `lookup`; without one, tf is refused
/// as a parameter this server does not take. Throws ParameterError naming
/// the parameter.
DensityMapping parseDensityQuery(const Query& query, const TransferLookup& lookup);

}  // namespace mcvr::protocol
