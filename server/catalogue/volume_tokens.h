#pragma once
// Optional bearer tokens per volume (serve --tokens FILE.json): a volume
// named in the file is shown only to requests that carry one of its tokens
// as "Authorization: Bearer TOKEN" (in the list, its metadata, cloud and
// stream routes and every image route), or a signed URL made for one of
// them (UrlTickets); to any other request it is as absent as a name the
// data folder does not hold (VolumeAccess). Volumes not named stay open.
// The file:
//
//   {"volumes": {"engine": ["s3cret", "another"], "head": ["t0ken"]}}
//
// Read at start-up, where a malformed file stops the server with a message
// naming it; then read again when its size or modification time changes
// (looked at at most once a second), so that a token removed from it is
// refused, its signed URLs too, without a restart. A new file that cannot
// be read or is malformed leaves the tokens as they were, with a log line
// naming it: a running server never stops for it.

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/catalogue/file_stamp.h"
#include "server/net/http_message.h"
#include "server/net/server_log.h"

namespace mcvr::server {

class VolumeTokens {
  public:
    VolumeTokens() = default;  ///< no tokens: every volume is open
    /// Reads `file` (none when empty); throws Error naming it for a file
    /// that cannot be read, is not the JSON above, or has an empty token.
    /// Later reads that fail are logged to `log` when given.
    explicit VolumeTokens(std::filesystem::path file, ServerLog* log = nullptr);

    bool guards(const std::string& volume) const { return current()->count(volume) != 0; }
    /// Whether the file guards any volume.
    bool guardsAny() const { return !current()->empty(); }

    /// Whether `request` carries one of the tokens of `volume` (or it is open).
    bool allows(const std::string& volume, const Request& request) const;
    /// Whether `volume` is open or one of its tokens has the id `id` under `idOf`.
    template <class IdOf>
    bool opensId(const std::string& volume, std::string_view id, const IdOf& idOf) const {
        const auto tokens = current();
        const auto it = tokens->find(volume);
        if (it == tokens->end()) return true;
        bool match = false;
        for (const std::string& t : it->second) match |= idOf(t) == id;
        return match;
    }
    /// The token a request carries as "Authorization: Bearer TOKEN", or none.
    static std::optional<std::string_view> bearerToken(const Request& request);
    static bool hasBearerToken(const Request& request) { return bearerToken(request).has_value(); }

  private:
    using Tokens = std::map<std::string, std::vector<std::string>>;
    static Tokens read(const std::filesystem::path& file);
    /// The tokens of the file as it is now, read again if it changed.
    std::shared_ptr<const Tokens> current() const;
    void reread() const;

    std::filesystem::path file_;
    ServerLog* log_ = nullptr;
    mutable std::mutex mutex_;
    mutable std::shared_ptr<const Tokens> tokens_ = std::make_shared<const Tokens>();
    mutable std::optional<FileStamp> stamp_;
    mutable std::chrono::steady_clock::time_point lookedAt_{};
};

}  // namespace mcvr::server
