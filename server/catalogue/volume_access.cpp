#include "server/catalogue/volume_access.h"

#include "server/net/json_error.h"

namespace mcvr::server {

CatalogueVolume VolumeAccess::open(const std::string& name, const Request& request) const {
    using beast_http::status;
    if (!VolumeCatalogue::isSafeName(name))
        throw HttpError(ApiError::BadName,
                        "'" + name + "' is not a volume name: names are 1 to 128 letters, " +
                            "digits, '.', '_' or '-', not starting with '.'");
    auto v = catalogue_.find(name);
    if (!v)
        throw HttpError(ApiError::NotFound,
                        "no volume named '" + name + "' (GET /api/v1/volumes lists them)");
    tokens_.check(v->name, request);
    return *v;
}

// A volume guarded by tokens is listed only for a request that carries one
// of them, as its own routes answer only such requests.
std::vector<CatalogueVolume> VolumeAccess::list(const Request& request) const {
    std::vector<CatalogueVolume> seen;
    for (CatalogueVolume& v : catalogue_.list())
        if (tokens_.allows(v.name, request)) seen.push_back(std::move(v));
    return seen;
}

}  // namespace mcvr::server
