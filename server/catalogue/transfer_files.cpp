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
    try {
        DensityMapping m = readTransferFunction(path.string());
        m.label = name;
        return m;
    } catch (const Error& e) {
        // The reader names the file by its path: say the name instead.
        std::string text = e.what();
        const std::string spelled = path.string();
        for (size_t at; (at = text.find(spelled)) != std::string::npos;)
            text.replace(at, spelled.size(), fileName(name));
        throw Error(text);
    }
}

}  // namespace mcvr::server
