#include "server/catalogue/url_tickets.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <array>
#include <charconv>
#include <chrono>
#include <fstream>
#include <iterator>

#include "core/util/error.h"

namespace mcvr::server {
namespace {

constexpr size_t kTokenIdBytes = 12;  // 96 bits: no two tokens of a file collide

std::string base64Url(const unsigned char* bytes, size_t n) {
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    std::string out;
    uint32_t bits = 0;
    int held = 0;
    for (size_t i = 0; i < n; ++i) {
        bits = (bits << 8) | bytes[i];
        held += 8;
        while (held >= 6) {
            held -= 6;
            out += kAlphabet[(bits >> held) & 63];
        }
    }
    if (held > 0) out += kAlphabet[(bits << (6 - held)) & 63];
    return out;
}

using Digest = std::array<unsigned char, 32>;

// Fields are joined with NUL, which none of them holds, so that no two
// different triples sign the same bytes.
Digest hmac(const std::string& key, std::string_view message) {
    Digest out{};
    unsigned int length = 0;
    HMAC(EVP_sha256(), key.data(), int(key.size()),
         reinterpret_cast<const unsigned char*>(message.data()), message.size(), out.data(),
         &length);
    return out;
}

std::string joined(std::initializer_list<std::string_view> parts) {
    std::string s;
    for (std::string_view p : parts) {
        s.append(p);
        s.push_back('\0');
    }
    return s;
}

bool sameText(std::string_view a, std::string_view b) {
    return a.size() == b.size() && CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace

UrlTickets::UrlTickets(std::string key) : key_(std::move(key)) {
    if (key_.size() < kMinKeyBytes)
        throw ArgumentError("a URL key of " + std::to_string(key_.size()) +
                            " bytes; it needs at least " + std::to_string(kMinKeyBytes) +
                            " random bytes");
}

UrlTickets UrlTickets::fromKeyFile(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::string key((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof())
        throw Error(file.string() + ": cannot read the URL key (--url-key)");
    if (key.size() < kMinKeyBytes)
        throw Error(file.string() + ": the URL key (--url-key) holds " +
                    std::to_string(key.size()) + " bytes; it needs at least " +
                    std::to_string(kMinKeyBytes) +
                    " random bytes (head -c 32 /dev/urandom > FILE makes one)");
    return UrlTickets(std::move(key));
}

UrlTickets UrlTickets::withRandomKey() {
    std::string key(kMinKeyBytes, '\0');
    if (RAND_bytes(reinterpret_cast<unsigned char*>(key.data()), int(key.size())) != 1)
        throw Error("cannot draw a random URL key (OpenSSL RAND_bytes); give one with --url-key");
    return UrlTickets(std::move(key));
}

std::string UrlTickets::tokenId(std::string_view token) const {
    return base64Url(hmac(key_, joined({"token", token})).data(), kTokenIdBytes);
}

std::string UrlTickets::mac(std::string_view subject, std::string_view expiry,
                            std::string_view tokenId) const {
    const Digest d = hmac(key_, joined({"ticket", subject, expiry, tokenId}));
    return base64Url(d.data(), d.size());
}

std::string UrlTickets::issue(std::string_view subject, int64_t expiry,
                              std::string_view tokenId) const {
    const std::string e = std::to_string(expiry);
    return e + "." + std::string(tokenId) + "." + mac(subject, e, tokenId);
}

UrlTickets::Verdict UrlTickets::check(std::string_view ticket, std::string_view subject,
                                      int64_t now) const {
    const size_t dot1 = ticket.find('.');
    const size_t dot2 = dot1 == std::string_view::npos ? dot1 : ticket.find('.', dot1 + 1);
    if (dot2 == std::string_view::npos) return {};
    const std::string_view expiry = ticket.substr(0, dot1);
    const std::string_view id = ticket.substr(dot1 + 1, dot2 - dot1 - 1);
    if (!sameText(ticket.substr(dot2 + 1), mac(subject, expiry, id))) return {};
    Verdict v;
    const auto [end, ec] = std::from_chars(expiry.data(), expiry.data() + expiry.size(), v.expiry);
    // Only this key signs, and it signs only numbers: a MAC that holds over
    // another text is a bug, and is refused all the same.
    if (ec != std::errc() || end != expiry.data() + expiry.size()) return {};
    v.tokenId = std::string(id);
    v.state = now < v.expiry ? Verdict::State::Valid : Verdict::State::Expired;
    return v;
}

std::string UrlTickets::cloudSubject(std::string_view hash) {
    return "cloud:" + std::string(hash);
}

std::string UrlTickets::volumeSubject(std::string_view name) {
    return "volume:" + std::string(name);
}

int64_t UrlTickets::now() {
    return std::chrono::duration_cast<std::chrono::seconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

}  // namespace mcvr::server
