// Every route of the HTTP API against a real server on loopback: the
// catalogue and the metadata, each error status with its JSON body, and the
// attempts to reach files outside the data folder.

#include <unistd.h>

#include "core/image/image_quantization.h"
#include "tests/server/error_reply.h"
#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

std::string percentEncodeAll(const std::filesystem::path& path) {
    std::string out;
    char hex[4];
    for (unsigned char c : path.string()) {
        std::snprintf(hex, sizeof hex, "%%%02X", c);
        out += hex;
    }
    return out;
}

using Routes = ServerFixture;

TEST_F(Routes, Healthz) {
    startServer();
    EXPECT_EQ(getJson("/healthz", 200)["status"], "ok");
}

TEST_F(Routes, ListsEveryReadableVolumeByName) {
    writeFile(dataDir / "headerless.raw", std::string(64, '\1'));  // no layout: not offered
    writeFile(dataDir / "broken.nhdr", "NRRD0004\ntype: what\n");  // unreadable header
    std::filesystem::create_directories(dataDir / "sub");
    writeNrrdVolume(dataDir / "sub", "nested", 4);
    startServer();
    const json j = getJson("/api/v1/volumes", 200);
    std::vector<std::string> names;
    for (const auto& v : j["volumes"]) names.push_back(v["name"]);
    EXPECT_EQ(names, (std::vector<std::string>{"blob", "cube", "nested"}));
    EXPECT_EQ(j["volumes"][0]["url"], "/api/v1/volumes/blob");
    EXPECT_EQ(server->catalogue().skipped().count(server->catalogue().root() / "broken.nhdr"), 1u);
}

TEST_F(Routes, VolumeMetadata) {
    startServer();
    const json j = getJson("/api/v1/volumes/blob", 200);
    EXPECT_EQ(j["name"], "blob");
    EXPECT_EQ(j["dims"], json::array({12, 12, 12}));
    EXPECT_EQ(j["spacing"], json::array({1.0, 1.0, 2.0}));
    EXPECT_EQ(j["type"], "uint8");
    EXPECT_EQ(j["voxels"], 12 * 12 * 12);
    const auto bytes = std::filesystem::file_size(dataDir / "blob.nhdr") +
                       std::filesystem::file_size(dataDir / "blob.raw");
    EXPECT_EQ(j["fileBytes"].get<uint64_t>(), bytes);
    EXPECT_EQ(j["samplesForOneGrayLevel"]["sizes"]["512x512"].get<uint64_t>(),
              samplesForOneGrayLevel({512, 512}));
    EXPECT_TRUE(j["hash"].is_null());  // not hashed until a cloud is asked for
    EXPECT_EQ(j["cloudUrl"], "/api/v1/volumes/blob/cloud");
}

TEST_F(Routes, ErrorsCarryStatusAndCode) {
    startServer();
    expectError(get("/api/v1/volumes/nothing"), 404, "not_found");
    expectError(get("/api/v2/volumes"), 404, "not_found");
    expectError(get("/api/v1/volumes/blob/cloud?samples=lots"), 400, "bad_parameter");
    expectError(get("/api/v1/volumes/blob/cloud?samples=1G"), 400, "bad_parameter");
    expectError(get("/api/v1/volumes/blob/cloud?method=magic"), 400, "bad_parameter");
    expectError(get("/api/v1/volumes/blob/cloud?colour=red"), 400, "bad_parameter");
    expectError(get("/api/v1/clouds/NOTAHASH"), 400, "bad_hash");
    expectError(get("/api/v1/clouds/0123456789abcdef0123456789abcdef"), 404, "not_found");
    const HttpReply post = httpRequest(port, "/api/v1/volumes", {}, bhttp::verb::post);
    expectError(post, 405, "method_not_allowed");
    EXPECT_EQ(post.header("allow"), "GET, HEAD");
    const HttpReply stream = get("/api/v1/volumes/blob/stream");
    expectError(stream, 426, "upgrade_required");
    EXPECT_EQ(lower(stream.header("upgrade")), "websocket");
    expectError(get("/api/v1/volumes/nothing/stream"), 404, "not_found");
    // Each answered request is counted by its route pattern and status.
    EXPECT_EQ(
        metric("mcvr_http_requests_total{route=\"/api/v1/volumes/{name}/cloud\",status=\"400\"}"),
        4);
    EXPECT_EQ(metric("mcvr_http_requests_total{route=\"unmatched\",status=\"404\"}"), 1);
}

TEST_F(Routes, HeadHasTheHeaderOfGetWithoutBody) {
    startServer();
    const HttpReply g = get("/api/v1/volumes/blob");
    const HttpReply h = httpRequest(port, "/api/v1/volumes/blob", {}, bhttp::verb::head);
    EXPECT_EQ(h.status, 200);
    EXPECT_EQ(h.header("content-length"), std::to_string(g.body.size()));
    EXPECT_TRUE(h.body.empty());
}

TEST_F(Routes, PathTraversalIsRefused) {
    // A volume outside the data folder, reachable only by escaping it.
    TempDir outside;
    writeNrrdVolume(outside.path(), "secret", 4);
    startServer();
    for (const char* target :
         {"/api/v1/volumes/..", "/api/v1/volumes/../../etc/passwd", "/api/v1/volumes/%2e%2e",
          "/api/v1/volumes/%2E%2E%2Fsecret", "/api/v1/volumes/..%2F..%2Fsecret",
          "/api/v1/volumes/%2Fetc%2Fpasswd", "/api/v1/volumes/a%5C..%5Csecret",
          "/api/v1/volumes/.hidden"}) {
        const HttpReply r = get(target);
        EXPECT_EQ(r.status, 400) << target << ": " << r.body;
    }
    // An absolute path with the server's own spelling of the outside folder.
    const std::string encoded = "/api/v1/volumes/" + percentEncodeAll(outside.path() / "secret");
    EXPECT_EQ(get(encoded).status, 400);
}

TEST_F(Routes, SymlinksLeadingOutsideAreNotOffered) {
    TempDir outside;
    writeNrrdVolume(outside.path(), "secret", 4);
    // A header link to a header outside, and a header inside whose data file
    // is a link to data outside, and one naming a data file by '..'.
    std::filesystem::create_symlink(outside / "secret.nhdr", dataDir / "linked.nhdr");
    std::filesystem::create_symlink(outside / "secret.raw", dataDir / "data-link.raw");
    writeNrrdVolume(dataDir, "viadata", 4, "data-link.raw");
    const std::string up = "../" + outside.path().filename().string() + "/secret.raw";
    writeNrrdVolume(dataDir, "viadots", 4, up);
    // A link that stays inside is fine.
    std::filesystem::create_symlink(dataDir / "cube.nhdr", dataDir / "alias.nhdr");
    startServer();
    std::vector<std::string> names;
    const json list = getJson("/api/v1/volumes", 200);
    for (const auto& v : list["volumes"]) names.push_back(v["name"]);
    EXPECT_EQ(names, (std::vector<std::string>{"alias", "blob", "cube"}));
    for (const char* name : {"linked", "viadata", "viadots"}) {
        EXPECT_EQ(get(std::string("/api/v1/volumes/") + name).status, 404) << name;
        EXPECT_EQ(get(std::string("/api/v1/volumes/") + name + "/cloud").status, 404) << name;
    }
    const auto skipped = server->catalogue().skipped();
    EXPECT_EQ(skipped.size(), 3u);
    for (const auto& [path, why] : skipped)
        EXPECT_NE(why.find("outside"), std::string::npos) << why;
}

}  // namespace
}  // namespace mcvr::test
