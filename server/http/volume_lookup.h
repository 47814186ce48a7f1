#pragma once
// The volume a route's {name} names, or the JSON error every route gives
// for a name that is not one: 400 "bad_name" for text that cannot be a
// volume name (so nothing that could step outside the data folder reaches
// the catalogue), 404 "not_found" for a name the catalogue does not offer.

#include <string>

#include "server/http/server_context.h"

namespace mcvr::http {

CatalogueVolume volumeNamed(ServerContext& context, const std::string& name);

}  // namespace mcvr::http
