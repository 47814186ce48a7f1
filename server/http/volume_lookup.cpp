#include "server/http/volume_lookup.h"

#include "server/http/json_error.h"

namespace mcvr::http {

CatalogueVolume volumeNamed(ServerContext& c, const std::string& name) {
    using beast_http::status;
    if (!VolumeCatalogue::isSafeName(name))
        throw HttpError(status::bad_request, "bad_name",
                        "'" + name + "' is not a volume name: names are 1 to 128 letters, " +
                            "digits, '.', '_' or '-', not starting with '.'");
    auto v = c.catalogue.find(name);
    if (!v)
        throw HttpError(status::not_found, "not_found",
                        "no volume named '" + name + "' (GET /api/v1/volumes lists them)");
    return *v;
}

}  // namespace mcvr::http
