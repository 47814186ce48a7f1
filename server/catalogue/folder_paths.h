#pragma once
// Messages that reach a client name the server's files relative to the
// folders that hold them ("ct/head.nhdr", "clouds/HASH.mcpc"): which files a
// server offers is the client's business, where it keeps them is not.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mcvr::server {

/// The paths under which `folder` may appear in messages: as given and,
/// when it exists, canonical (symlinks resolved), each without a trailing
/// slash, longest first.
std::vector<std::string> folderSpellings(const std::filesystem::path& folder);

/// `text` with every "FOLDER/" of `spellings` (folderSpellings' lists,
/// concatenated) taken out, so that the paths under it read relative to it.
std::string relativeToFolders(std::string_view text, const std::vector<std::string>& spellings);

}  // namespace mcvr::server
