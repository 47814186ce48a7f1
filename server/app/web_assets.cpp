#include "server/app/web_assets.h"

#include <fstream>
#include <sstream>

#include "server/catalogue/volume_catalogue.h"
#include "server/net/json_error.h"

namespace mcvr::server {
namespace fs = std::filesystem;

std::string WebAssets::mediaType(const std::string& name) {
    const std::string ext = fs::path(name).extension().string();
    if (ext == ".html") return "text/html; charset=utf-8";
    if (ext == ".js") return "text/javascript; charset=utf-8";
    if (ext == ".css") return "text/css; charset=utf-8";
    if (ext == ".svg") return "image/svg+xml";
    if (ext == ".png") return "image/png";
    return "application/octet-stream";
}

Response WebAssets::serve(const std::string& name, const Request& request) const {
    const auto notFound = [&] {
        return HttpError(ApiError::NotFound, "no viewer file " + name + " in the web folder");
    };
    // The catalogue's rule for names: no slash, no leading dot.
    if (!VolumeCatalogue::isSafeName(name)) throw notFound();
    const fs::path path = dir_ / name;
    std::error_code ec;
    // symlink_status: a link is not followed, so it cannot lead outside.
    if (!fs::is_regular_file(fs::symlink_status(path, ec))) throw notFound();
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    if (!in) throw notFound();
    StringResponse res{beast_http::status::ok, request.version()};
    res.set(beast_http::field::server, "mcvr-server");
    res.set(beast_http::field::content_type, mediaType(name));
    // The files change with the server: revalidate rather than keep them.
    res.set(beast_http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.body() = bytes.str();
    res.prepare_payload();
    return res;
}

std::optional<fs::path> WebAssets::find(const fs::path& executable) {
    const fs::path bin = executable.parent_path();
    for (const fs::path& dir : {bin / "web", bin / ".." / "share" / "mcvr" / "web"}) {
        std::error_code ec;
        if (fs::is_regular_file(dir / "index.html", ec)) return fs::weakly_canonical(dir, ec);
    }
    return std::nullopt;
}

void addWebRoutes(Router& router, const WebAssets& assets) {
    router.get("/",
               [&assets](const RouteRequest& r) { return assets.serve("index.html", r.request); });
    router.get("/viewer/{file}",
               [&assets](const RouteRequest& r) { return assets.serve(r.params[0], r.request); });
}

}  // namespace mcvr::server
