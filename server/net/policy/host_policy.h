#pragma once
// Which names a request may call the server by, and which web pages may
// open its WebSockets: a page of another site must not read a loopback
// server's volumes, neither by naming it with a name of its own that
// resolves to the server (DNS rebinding: the Host header says that name) nor
// by opening a WebSocket to it (browsers send the page's Origin, and
// WebSockets have no same-origin rule of their own). A Host is an IP
// literal (no name can be rebound to one), `localhost` when the server
// listens on loopback or on every address, the host of --public-url, or a
// name --allow-host gives; anything else is refused with 421. An Origin is
// allowed when it is absent (a client that is not a browser), when its
// host and port are the request's Host (the page came from this server),
// or when --allow-origin names it; anything else is refused with 403.
// It also gives the start of the server's own absolute URLs (IIIF ids),
// from --public-url, a trusted proxy's word, or the checked Host.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/net/http_message.h"

namespace mcvr::server {

class HostPolicy {
  public:
    struct Options {
        std::string bind = "127.0.0.1";         ///< the address the server listens on
        std::string publicUrl;                  ///< "http[s]://name[:port]", empty for none
        std::vector<std::string> allowHosts;    ///< more names (no port) a request may use
        std::vector<std::string> allowOrigins;  ///< "scheme://host[:port]" of other sites' pages
        /// Believe a proxy's Forwarded or X-Forwarded-Proto/-Host (--trust-proxy).
        bool trustProxy = false;
    };

    /// Throws ArgumentError for a --public-url or --allow-origin that is not
    /// "scheme://host[:port]" without a path.
    explicit HostPolicy(Options options);
    HostPolicy();  ///< a server on 127.0.0.1 with no other names

    /// Throws HttpError: 400 for a Host that is not "host[:port]", 421 for
    /// a host that is not one of the server's names. An empty Host (an
    /// HTTP/1.0 request) passes.
    void checkHost(std::string_view host) const;
    /// Throws HttpError 403 forbidden_origin for an Origin of a page that
    /// may not open the server's WebSockets; an empty Origin passes.
    void checkOrigin(std::string_view origin, std::string_view host) const;
    /// The start of the server's own absolute URLs for `request`:
    /// --public-url when given; else, with trustProxy, the scheme and host
    /// the proxy says the client used (forwarded.h), each checked as a Host
    /// is and defaulting to the next rule's; else "http://" ("https://" on
    /// a `secure` connection) and the request's Host, "localhost" when it
    /// has none. The session has checked the Host; a forwarded host or
    /// scheme that fails its check throws HttpError 400 or 421. No byte of
    /// the result needs escaping.
    std::string baseUrl(const Request& request, bool secure) const;

  private:
    bool nameAllowed(std::string_view name) const;
    /// checkHost's rule for the authority that `header` gave.
    void checkName(std::string_view authority, const std::string& header) const;

    Options options_;
    bool localhostAllowed_ = false;
    std::string publicHost_, publicOrigin_;  ///< of --public-url, empty without
};

/// The origin of a web page, "scheme://host[:port]" lower-cased, when `text`
/// is an http or https URL of that form without a path; else nothing.
std::optional<std::string> webOrigin(std::string_view text);

}  // namespace mcvr::server
