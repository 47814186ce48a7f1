#include "protocol/density_query.h"

#include <array>
#include <string_view>

#include "core/volume/density_choice.h"
#include "protocol/parameter_error.h"

namespace mcvr::protocol {
namespace {

constexpr std::array<std::string_view, 6> kKeys = {"density", "mu_water", "hu_floor",
                                                   "window",  "tf",       "rescale"};

std::optional<std::string> given(const Query& query, const char* key) {
    auto it = query.find(key);
    return it == query.end() ? std::nullopt : std::optional<std::string>(it->second);
}

// The parameter a combined error is reported under: the first one given.
std::string firstGiven(const Query& query) {
    for (std::string_view key : kKeys)
        if (query.count(std::string(key))) return std::string(key);
    return "density";
}

}  // namespace

bool isDensityParameter(const std::string& key) {
    for (std::string_view k : kKeys)
        if (key == k) return true;
    return false;
}

const char* densityParameterNames() {
    return "density, mu_water, hu_floor, window, tf, rescale";
}

DensityMapping parseDensityQuery(const Query& query, const TransferLookup& lookup) {
    DensityChoice c;
    c.density = given(query, "density");
    c.muWater = given(query, "mu_water");
    c.huFloor = given(query, "hu_floor");
    c.window = given(query, "window");
    c.rescale = given(query, "rescale");
    if (auto tf = given(query, "tf")) {
        if (!lookup) badParameter("tf", "this server holds no transfer functions");
        c.table = parsedParameter("tf", [&] { return lookup(*tf); });
    }
    if (c.empty()) return {};
    const DensityNames names{"density", "mu_water", "hu_floor", "window", "tf", "rescale"};
    return parsedParameter(firstGiven(query), [&] { return chooseDensity(c, names); });
}

}  // namespace mcvr::protocol
