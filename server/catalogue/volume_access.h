#pragma once
// The volume a route's {name} names, for a request that may see it: the one
// check every route of a volume makes, in one order, so that a refused
// client learns nothing from later checks. Text that cannot be a volume name
// is 400 "bad_name" (nothing that could step outside the data folder
// reaches the catalogue), a name the catalogue does not offer 404
// "not_found", and a guarded volume without its token 401 or 403.

#include <string>

#include "server/catalogue/volume_catalogue.h"
#include "server/catalogue/volume_tokens.h"
#include "server/net/http_message.h"

namespace mcvr::server {

class VolumeAccess {
  public:
    VolumeAccess(VolumeCatalogue& catalogue, const VolumeTokens& tokens)
        : catalogue_(catalogue), tokens_(tokens) {}

    /// The volume called `name`, if `request` may see it; throws HttpError
    /// as the header says otherwise.
    CatalogueVolume open(const std::string& name, const Request& request) const;
    /// Every volume `request` may see, by name.
    std::vector<CatalogueVolume> list(const Request& request) const;

    VolumeCatalogue& catalogue() const { return catalogue_; }
    const VolumeTokens& tokens() const { return tokens_; }

  private:
    VolumeCatalogue& catalogue_;
    const VolumeTokens& tokens_;
};

}  // namespace mcvr::server
