#pragma once
// Optional bearer tokens per volume (serve --tokens FILE.json): a volume
// named in the file is shown only to requests that carry one of its tokens
// as "Authorization: Bearer TOKEN" (in the list, its metadata, cloud and
// stream routes and every image route); to any other request it is as
// absent as a name the data folder does not hold (VolumeAccess). Volumes
// not named stay open. A
// cloud's bytes, /api/v1/clouds/{hash}, are reached by their unguessable
// hash, which only the guarded cloud route tells. The file:
//
//   {"volumes": {"engine": ["s3cret", "another"], "head": ["t0ken"]}}
//
// Read once at start-up; a malformed file stops the server with a message
// naming it.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "server/net/http_message.h"

namespace mcvr::server {

class VolumeTokens {
  public:
    VolumeTokens() = default;  ///< no tokens: every volume is open
    /// Reads `file`; throws Error naming it for a file that cannot be read,
    /// is not the JSON above, or has an empty token.
    explicit VolumeTokens(const std::filesystem::path& file);

    bool guards(const std::string& volume) const { return tokens_.count(volume) != 0; }
    /// Whether the file guards any volume.
    bool guardsAny() const { return !tokens_.empty(); }

    /// Whether `request` may see `volume`.
    bool allows(const std::string& volume, const Request& request) const;
    /// Whether `request` carries a bearer token at all.
    static bool hasBearerToken(const Request& request);

  private:
    std::map<std::string, std::vector<std::string>> tokens_;
};

}  // namespace mcvr::server
