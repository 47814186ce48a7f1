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

}  // namespace

VolumeTokens::VolumeTokens(const std::filesystem::path& file) {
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
    for (const auto& [name, list] : j["volumes"].items()) {
        if (!list.is_array() || list.empty())
            throw Error(file.string() + ": the tokens of '" + name + "' are not a list" + expected);
        for (const auto& token : list) {
            if (!token.is_string() || token.get<std::string>().empty())
                throw Error(file.string() + ": a token of '" + name +
                            "' is not a non-empty string" + expected);
            tokens_[name].push_back(token.get<std::string>());
        }
    }
}

namespace {

// The token a request carries as "Authorization: Bearer TOKEN", or none.
std::optional<std::string_view> bearerToken(const Request& request) {
    const auto field = request.find(beast_http::field::authorization);
    const std::string_view value = field == request.end() ? "" : field->value();
    const std::string_view scheme = "Bearer ";
    if (value.size() <= scheme.size() || value.substr(0, scheme.size()) != scheme)
        return std::nullopt;
    return value.substr(scheme.size());
}

}  // namespace

bool VolumeTokens::allows(const std::string& volume, const Request& request) const {
    auto it = tokens_.find(volume);
    if (it == tokens_.end()) return true;
    const auto token = bearerToken(request);
    if (!token) return false;
    bool match = false;
    for (const std::string& t : it->second) match |= sameToken(*token, t);
    return match;
}

bool VolumeTokens::hasBearerToken(const Request& request) {
    return bearerToken(request).has_value();
}

}  // namespace mcvr::server
