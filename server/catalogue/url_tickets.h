#pragma once
// Signed, expiring URLs for guarded volumes: a ticket names what it opens (a
// cloud's bytes, or a volume's image routes), until when, and for which
// bearer token, under an HMAC-SHA-256 with the server's key, so that a URL
// can be handed to a browser's <img> or a cache-less download without the
// token itself, dies at its expiry and with its token. The ticket travels
// as the query parameter `ticket=EXPIRY.TOKENID.MAC`: EXPIRY in Unix
// seconds, TOKENID a keyed hash of the token (never the token: a URL ends up
// in logs and histories), MAC over the three; all URL-safe.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace mcvr::server {

class UrlTickets {
  public:
    /// The shortest key accepted: as many bytes as the MAC.
    static constexpr size_t kMinKeyBytes = 32;

    /// Signs with `key`; throws ArgumentError when it is shorter than kMinKeyBytes.
    explicit UrlTickets(std::string key);
    /// The key is the whole content of `file` (serve --url-key), so that
    /// replicas behind one proxy accept each other's tickets; throws Error
    /// naming the file when it cannot be read or is too short.
    static UrlTickets fromKeyFile(const std::filesystem::path& file);
    /// A key of random bytes: its tickets die with the process.
    static UrlTickets withRandomKey();

    /// The token's id in tickets: 16 URL-safe characters, a keyed hash.
    std::string tokenId(std::string_view token) const;

    /// A ticket for `subject` (cloudSubject, volumeSubject) valid while the
    /// clock is before `expiry` (Unix seconds), for the token `tokenId`.
    std::string issue(std::string_view subject, int64_t expiry, std::string_view tokenId) const;

    /// What check() makes of a ticket. Forged covers every ticket this key
    /// did not sign for this subject (malformed, tampered, another cloud's).
    struct Verdict {
        enum class State { Forged, Expired, Valid };
        State state = State::Forged;
        int64_t expiry = 0;   ///< when signed
        std::string tokenId;  ///< when signed
    };
    /// The MAC is compared in constant time and before anything else is
    /// believed, so an expired or revoked answer goes only to a signed ticket.
    Verdict check(std::string_view ticket, std::string_view subject, int64_t now) const;

    static std::string cloudSubject(std::string_view hash);   ///< what a cloud URL opens
    static std::string volumeSubject(std::string_view name);  ///< what an image URL opens
    static int64_t now();                                     ///< Unix seconds

  private:
    std::string mac(std::string_view subject, std::string_view expiry,
                    std::string_view tokenId) const;

    std::string key_;
};

}  // namespace mcvr::server
