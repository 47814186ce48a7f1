// The web viewer's files at / and /viewer/{file}: the repository's viewer is
// served with its media types, and no request reaches a file outside the
// web folder (dot segments, encoded slashes, symlinks, dot files).

#include <fstream>
#include <sstream>

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

class WebAssets : public ServerFixture {};

std::string fileText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST_F(WebAssets, TheRepositoryViewerIsServed) {
    webDir = std::filesystem::path(MCVR_SOURCE_DIR) / "server" / "web";
    startServer();
    const HttpReply page = get("/");
    EXPECT_EQ(page.status, 200);
    EXPECT_EQ(page.header("content-type"), "text/html; charset=utf-8");
    EXPECT_EQ(page.body, fileText(webDir / "index.html"));
    EXPECT_NE(page.body.find("/viewer/viewer.js"), std::string::npos);
    const HttpReply js = get("/viewer/viewer.js");
    EXPECT_EQ(js.status, 200);
    EXPECT_EQ(js.header("content-type"), "text/javascript; charset=utf-8");
    EXPECT_EQ(js.body, fileText(webDir / "viewer.js"));
    EXPECT_EQ(get("/viewer/viewer.css").header("content-type"), "text/css; charset=utf-8");
    EXPECT_EQ(get("/viewer/missing.js").status, 404);
}

TEST_F(WebAssets, NothingOutsideTheWebFolderIsReachable) {
    TempDir web, outside;
    writeFile(web.path() / "index.html", "<p>viewer</p>");
    writeFile(web.path() / ".hidden", "hidden");
    writeFile(outside.path() / "secret.txt", "secret");
    std::filesystem::create_directory(web.path() / "sub");
    writeFile(web.path() / "sub" / "inner.js", "inner");
    std::filesystem::create_symlink(outside.path() / "secret.txt", web.path() / "link.txt");
    webDir = web.path();
    startServer();
    ASSERT_EQ(get("/").body, "<p>viewer</p>");
    const std::string up = outside.path().filename().string() + "/secret.txt";
    for (const std::string& target :
         std::vector<std::string>{"/viewer/../" + up, "/viewer/%2e%2e/" + up, "/viewer/..%2F" + up,
                                  "/viewer/%2E%2E%2F" + up, "/viewer/sub%2Finner.js",
                                  "/viewer/..%5Csecret.txt", "/viewer/index.html%00.js"}) {
        const HttpReply r = get(target);
        EXPECT_EQ(r.status, 400) << target << ": " << r.body;
        EXPECT_NE(r.body, "secret");  // the file's bytes
    }
    for (const std::string target : {"/viewer/link.txt", "/viewer/.hidden", "/viewer/sub",
                                     "/viewer/sub/inner.js", "/viewer/"}) {
        const HttpReply r = get(target);
        EXPECT_EQ(r.status, 404) << target << ": " << r.body;
        EXPECT_NE(r.body, "secret") << target;
    }
}

TEST_F(WebAssets, NoFolderServesNoViewer) {
    startServer();
    EXPECT_EQ(get("/").status, 404);
    EXPECT_EQ(get("/viewer/viewer.js").status, 404);
}

}  // namespace
}  // namespace mcvr::test
