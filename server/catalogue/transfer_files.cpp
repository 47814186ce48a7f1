#include "server/catalogue/transfer_files.h"

#include "core/util/error.h"
#include "server/catalogue/volume_catalogue.h"

namespace mcvr::server {

DensityMapping TransferFiles::read(const std::string& name) const {
    if (!VolumeCatalogue::isSafeName(name))
        throw Error("'" + name +
                    "' is not a transfer function name: 1 to 128 of A-Z, a-z, 0-9, "
                    "'.', '_' and '-', not starting with '.'");
    const std::filesystem::path path = root_ / fileName(name);
    if (!VolumeCatalogue::isInside(root_, path))
        throw Error("no transfer function '" + name + "' on this server (a file " + fileName(name) +
                    " in its data folder)");
    DensityMapping m = readTransferFunction(path.string(), fileName(name));
    m.label = name;
    return m;
}

}  // namespace mcvr::server
