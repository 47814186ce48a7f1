#include "server/catalogue/folder_paths.h"

#include <algorithm>
#include <cctype>

namespace mcvr::server {
namespace fs = std::filesystem;

std::vector<std::string> folderSpellings(const fs::path& folder) {
    std::vector<std::string> spellings;
    auto add = [&](const fs::path& p) {
        std::string s = p.lexically_normal().string();
        while (s.size() > 1 && s.back() == '/') s.pop_back();
        if (!s.empty() && s != "/" && s != "." &&
            std::find(spellings.begin(), spellings.end(), s) == spellings.end())
            spellings.push_back(s);
    };
    add(folder);
    std::error_code ec;
    add(fs::absolute(folder, ec));
    const fs::path canonical = fs::canonical(folder, ec);
    if (!ec) add(canonical);
    std::sort(spellings.begin(), spellings.end(),
              [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
    return spellings;
}

namespace {

// A folder's name starts a path only where no other path's name goes on.
bool startsAPath(const std::string& text, size_t at) {
    if (at == 0) return true;
    const char c = text[at - 1];
    return !(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
             c == '/');
}

}  // namespace

std::string relativeToFolders(std::string_view text, const std::vector<std::string>& spellings) {
    std::string out(text);
    for (const std::string& folder : spellings) {
        const std::string prefix = folder + "/";
        for (size_t at = out.find(prefix); at != std::string::npos; at = out.find(prefix, at)) {
            if (startsAPath(out, at))
                out.erase(at, prefix.size());
            else
                ++at;
        }
    }
    return out;
}

}  // namespace mcvr::server
