#include "server/catalogue/volume_tokens.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace {

// Compares every byte whatever the first difference, so that the time a
// refusal takes does not tell how much of a guess was right.
bool sameToken(std::string_view a, std::string_view b) {
    unsigned diff = a.size() == b.size() ? 0u : 1u;
    for (size_t i = 0; i < a.size(); ++i) diff |= unsigned(a[i] ^ (i < b.size() ? b[i] : 0));
    return diff == 0;
}

// A file rewritten in place is read again at most this often: a stat per
// second, whatever the request rate.
constexpr auto kLookInterval = std::chrono::seconds(1);

}  // namespace

VolumeTokens::VolumeTokens(std::filesystem::path file, ServerLog* log)
    : file_(std::move(file)), log_(log) {
    if (file_.empty()) return;
    stamp_ = stampOf(file_);
    tokens_ = std::make_shared<const Tokens>(read(file_));
    lookedAt_ = std::chrono::steady_clock::now();
}

VolumeTokens::Tokens VolumeTokens::read(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw Error(file.string() + ": cannot read the tokens file");
    const std::string expected =
        "; expected {\"volumes\": {\"NAME\": [\"TOKEN\", ...], ...}} (server/README.md)";
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw Error(file.string() + ": not JSON (" + e.what() + ")" + expected);
    }
    if (!j.is_object() || !j.contains("volumes") || !j["volumes"].is_object())
        throw Error(file.string() + ": no \"volumes\" object" + expected);
    Tokens tokens;
    for (const auto& [name, list] : j["volumes"].items()) {
        if (!list.is_array() || list.empty())
            throw Error(file.string() + ": the tokens of '" + name + "' are not a list" + expected);
        for (const auto& token : list) {
            if (!token.is_string() || token.get<std::string>().empty())
                throw Error(file.string() + ": a token of '" + name +
                            "' is not a non-empty string" + expected);
            tokens[name].push_back(token.get<std::string>());
        }
    }
    return tokens;
}

std::shared_ptr<const VolumeTokens::Tokens> VolumeTokens::current() const {
    std::lock_guard lock(mutex_);
    if (!file_.empty() && std::chrono::steady_clock::now() - lookedAt_ >= kLookInterval) reread();
    return tokens_;
}

// Called with the mutex held. The stamp of a bad file is kept too, so that
// it is logged once, not every second, and read again once it changes.
void VolumeTokens::reread() const {
    lookedAt_ = std::chrono::steady_clock::now();
    const auto stamp = stampOf(file_);
    if (stamp == stamp_) return;
    stamp_ = stamp;
    try {
        tokens_ = std::make_shared<const Tokens>(read(file_));
        if (log_) log_->event("tokens_reloaded", {{"volumes", tokens_->size()}});
    } catch (const std::exception& e) {
        if (log_)
            log_->event("tokens_kept", {{"file", file_.string()},
                                        {"why", e.what()},
                                        {"remedy",
                                         "the tokens read before stay in force; fix the "
                                         "file and they are read again"}});
    }
}

std::optional<std::string_view> VolumeTokens::bearerToken(const Request& request) {
    const auto field = request.find(beast_http::field::authorization);
    const std::string_view value = field == request.end() ? "" : field->value();
    const std::string_view scheme = "Bearer ";
    if (value.size() <= scheme.size() || value.substr(0, scheme.size()) != scheme)
        return std::nullopt;
    return value.substr(scheme.size());
}

bool VolumeTokens::allows(const std::string& volume, const Request& request) const {
    const auto tokens = current();
    auto it = tokens->find(volume);
    if (it == tokens->end()) return true;
    const auto token = bearerToken(request);
    if (!token) return false;
    bool match = false;
    for (const std::string& t : it->second) match |= sameToken(*token, t);
    return match;
}

}  // namespace mcvr::server
