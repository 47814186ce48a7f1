#include "server/catalogue/volume_access.h"

#include <algorithm>
#include <ctime>

#include "server/net/json_error.h"
#include "server/net/request_target.h"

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

CatalogueVolume VolumeAccess::openImages(const std::string& name, const Request& request,
                                         const std::string& ticket) const {
    if (ticket.empty() || VolumeTokens::hasBearerToken(request) ||
        !VolumeCatalogue::isSafeName(name))
        return open(name, request);
    auto v = catalogue_.find(name);
    if (!v) notShown(name, request, tokens_);
    if (tokens_.guards(v->name))
        admit(UrlTickets::volumeSubject(v->name), {v->name}, request, ticket,
              [&] { notShown(name, request, tokens_); });
    return *v;
}

bool VolumeAccess::credentialed(const Request& request) {
    if (request.find(beast_http::field::authorization) != request.end()) return true;
    try {
        return !ticketOf(parseTarget(request.target()).query).empty();
    } catch (const std::exception&) {
        return true;  // the router refuses such a target before any route runs
    }
}

std::string VolumeAccess::ticketOf(const std::map<std::string, std::string>& query) {
    const auto it = query.find("ticket");
    return it == query.end() ? std::string() : it->second;
}

// A volume guarded by tokens is listed only for a request that carries one
// of them, as its own routes answer only such requests.
std::vector<CatalogueVolume> VolumeAccess::list(const Request& request) const {
    std::vector<CatalogueVolume> seen;
    for (CatalogueVolume& v : catalogue_.list())
        if (tokens_.allows(v.name, request)) seen.push_back(std::move(v));
    return seen;
}

VolumeAccess::Ticket VolumeAccess::issue(std::string_view subject, const Request& request) const {
    const auto token = VolumeTokens::bearerToken(request);
    Ticket t;
    t.expiry = UrlTickets::now() + lifetime_.count();
    t.text = tickets_.issue(subject, t.expiry, tickets_.tokenId(token.value_or("")));
    return t;
}

namespace {

std::string utcText(int64_t unixSeconds) {
    const std::time_t t = std::time_t(unixSeconds);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return text;
}

}  // namespace

std::string VolumeAccess::admit(std::string_view subject, const std::vector<std::string>& volumes,
                                const Request& request, const std::string& ticket,
                                const std::function<void()>& absent) const {
    const auto opens = [&](const auto& test) {
        return std::any_of(volumes.begin(), volumes.end(), test);
    };
    if (VolumeTokens::hasBearerToken(request) &&
        opens([&](const std::string& v) { return tokens_.allows(v, request); }))
        return "private, max-age=3600";
    if (ticket.empty()) absent();
    const int64_t now = UrlTickets::now();
    const auto verdict = tickets_.check(ticket, subject, now);
    if (verdict.state == UrlTickets::Verdict::State::Forged || volumes.empty()) absent();
    const auto idOf = [this](const std::string& token) { return tickets_.tokenId(token); };
    if (!opens([&](const std::string& v) { return tokens_.opensId(v, verdict.tokenId, idOf); }))
        throw HttpError(ApiError::TicketRevoked,
                        "this signed URL was made for a bearer token that no longer opens it; "
                        "ask for a new URL with a token you hold");
    if (verdict.state == UrlTickets::Verdict::State::Expired)
        throw HttpError(ApiError::TicketExpired,
                        "this signed URL expired at " + utcText(verdict.expiry) +
                            "; ask for a new URL (the route that gave it, with the bearer token)");
    return "private, max-age=" + std::to_string(verdict.expiry - now);
}

}  // namespace mcvr::server
