#pragma once
// The web viewer's files (server/web: index.html, viewer.js, viewer.css),
// served from one folder at / and /viewer/{file}. Only plain files directly
// in that folder with safe names are reachable: no subfolders, no dot
// files, no symlinks, so no request can reach a path outside it (the router
// already refuses dot segments and encoded slashes).

#include <filesystem>
#include <optional>
#include <string>

#include "server/net/router.h"

namespace mcvr::server {

class WebAssets {
  public:
    explicit WebAssets(std::filesystem::path dir) : dir_(std::move(dir)) {}

    const std::filesystem::path& dir() const { return dir_; }

    /// The response for the file `name`: 200 with its bytes and media type,
    /// or throws HttpError 404 when it is not a servable file of the folder.
    Response serve(const std::string& name, const Request& request) const;

    /// The media type for a file name by its extension (text/html, ...).
    static std::string mediaType(const std::string& name);

    /// The folder a server started from `executable` uses when none is
    /// given: `web/` next to it (the build tree), else `../share/mcvr/web`
    /// (an install); none when neither holds an index.html.
    static std::optional<std::filesystem::path> find(const std::filesystem::path& executable);

  private:
    std::filesystem::path dir_;
};

/// GET / (index.html) and GET /viewer/{file}.
void addWebRoutes(Router& router, const WebAssets& assets);

}  // namespace mcvr::server
