#include "server/catalogue/volume_access.h"

#include "server/net/json_error.h"

namespace mcvr::server {

namespace {

// The one answer for a name this request may not see, whether the data
// folder holds no such volume or the tokens guard it: without a bearer
// token 401 where the server has tokens (the token may open it), else 404,
// so that a refusal tells nothing of a guarded volume, not even that it
// exists.
[[noreturn]] void notShown(const std::string& name, const Request& request,
                           const VolumeTokens& tokens) {
    if (!tokens.guardsAny())
        throw HttpError(ApiError::NotFound,
                        "no volume named '" + name + "' (GET /api/v1/volumes lists them)");
    if (!VolumeTokens::hasBearerToken(request)) {
        HttpError e(ApiError::Unauthorized,
                    "no volume named '" + name +
                        "' is open to a request without a bearer token (GET /api/v1/volumes "
                        "lists the open ones; a guarded volume needs Authorization: Bearer TOKEN)");
        e.challenge = "Bearer realm=\"mcvr\"";
        throw e;
    }
    throw HttpError(ApiError::NotFound,
                    "no volume named '" + name +
                        "' that this bearer token opens (GET /api/v1/volumes with the token "
                        "lists the volumes it sees)");
}

}  // namespace

CatalogueVolume VolumeAccess::open(const std::string& name, const Request& request) const {
    if (!VolumeCatalogue::isSafeName(name))
        throw HttpError(ApiError::BadName,
                        "'" + name + "' is not a volume name: names are 1 to 128 letters, " +
                            "digits, '.', '_' or '-', not starting with '.'");
    auto v = catalogue_.find(name);
    if (!v || !tokens_.allows(v->name, request)) notShown(name, request, tokens_);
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
