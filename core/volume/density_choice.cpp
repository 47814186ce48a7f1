#include "core/volume/density_choice.h"

#include "core/util/error.h"
#include "core/util/parse.h"

namespace mcvr {

DensityMapping chooseDensity(const DensityChoice& c, const DensityNames& names) {
    const bool hu = c.density && *c.density != "values";
    if (int(hu) + int(c.window.has_value()) + int(c.table.has_value()) > 1)
        throw ArgumentError("give one of " + names.density + " hu, " + names.window + " and " +
                            names.tf + ": each maps the values to densities on its own");
    DensityMapping m;
    if (c.window) m = parseWindow(*c.window, names.window);
    if (c.table) m = *c.table;
    if (c.density) {
        const DensityTransfer t = parseDensityName(*c.density, names.density);
        if (!c.window && !c.table) m.transfer = t;
    }
    if (m.transfer != DensityTransfer::Hounsfield && (c.muWater || c.huFloor))
        throw ArgumentError(names.muWater + " and " + names.huFloor + " are parameters of " +
                            names.density + " hu");
    if (c.muWater) m.muWater = parseNumber(*c.muWater, names.muWater);
    if (c.huFloor) m.huFloor = parseNumber(*c.huFloor, names.huFloor);
    if (c.rescale) m.rescale = parseRescale(*c.rescale, names.rescale);
    if (const std::string why = m.problem(); !why.empty()) throw ArgumentError(why);
    return m;
}

}  // namespace mcvr
