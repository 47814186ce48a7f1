#pragma once
// The volume a route's {name} names, for a request that may see it: the one
// check every route of a volume makes, in one order, so that a refused
// client learns nothing from later checks. Text that cannot be a volume name
// is 400 "bad_name" (nothing that could step outside the data folder
// reaches the catalogue), a name the catalogue does not offer 404
// "not_found", and a guarded volume without its token 401 or 403. It also
// issues and checks the signed URLs (UrlTickets) of guarded volumes.

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "server/catalogue/url_tickets.h"
#include "server/catalogue/volume_catalogue.h"
#include "server/catalogue/volume_tokens.h"
#include "server/net/http_message.h"

namespace mcvr::server {

class VolumeAccess {
  public:
    /// Signed URLs live `lifetime` from their issue (0: expired at once).
    VolumeAccess(VolumeCatalogue& catalogue, const VolumeTokens& tokens, const UrlTickets& tickets,
                 std::chrono::seconds lifetime)
        : catalogue_(catalogue), tokens_(tokens), tickets_(tickets), lifetime_(lifetime) {}

    /// The volume called `name`, if `request` may see it; throws HttpError
    /// as the header says otherwise.
    CatalogueVolume open(const std::string& name, const Request& request) const;
    /// open(), for the image routes, which a signed URL opens too: a request
    /// without a bearer token may carry `ticket` (the query's `ticket=`,
    /// empty for none) of an image URL of the volume (issue() of
    /// volumeSubject). A ticket that opens nothing is refused as no token is.
    CatalogueVolume openImages(const std::string& name, const Request& request,
                               const std::string& ticket) const;
    /// Whether `request` carries a credential (an Authorization header, or
    /// a `ticket=` in its target): what it is answered is then its own, for
    /// no shared cache to keep.
    static bool credentialed(const Request& request);
    /// The `ticket=` of a query, or "".
    static std::string ticketOf(const std::map<std::string, std::string>& query);

    /// Every volume `request` may see, by name.
    std::vector<CatalogueVolume> list(const Request& request) const;

    /// A signed URL's ticket for `subject`, made for the bearer token of
    /// `request` (which has opened the guarded volume it belongs to).
    struct Ticket {
        std::string text;    ///< the value of `ticket=`
        int64_t expiry = 0;  ///< Unix seconds
    };
    Ticket issue(std::string_view subject, const Request& request) const;

    /// Whether `request` may have `subject`, which only the tokens of
    /// `volumes` open: by one of their bearer tokens, or by `ticket` (the
    /// query's, empty for none) signed for `subject` and one of their
    /// tokens, unexpired. Returns the Cache-Control of its answer. A request
    /// without either is refused with `absent()` (which throws the answer of
    /// a thing that does not exist), as is a forged ticket; a signed one gets
    /// 403 ticket_revoked or ticket_expired, which tell its holder what to do.
    std::string admit(std::string_view subject, const std::vector<std::string>& volumes,
                      const Request& request, const std::string& ticket,
                      const std::function<void()>& absent) const;

    VolumeCatalogue& catalogue() const { return catalogue_; }
    const VolumeTokens& tokens() const { return tokens_; }

  private:
    VolumeCatalogue& catalogue_;
    const VolumeTokens& tokens_;
    const UrlTickets& tickets_;
    std::chrono::seconds lifetime_;
};

}  // namespace mcvr::server
