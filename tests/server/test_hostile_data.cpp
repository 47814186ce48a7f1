// A server whose data and cache folders hold files made to crash or exhaust
// it (tests/fixtures/hostile, and clouds of nested arrays): it lists, builds
// and serves the valid volumes as if the others were not there, answers a
// request for a hostile one with an error that names the file relative to
// the data folder, and stays up.

#include <string>

#include "tests/server/server_fixture.h"
#include "tests/support/hostile_files.h"

namespace mcvr::test {
namespace {

using nlohmann::json;

class HostileData : public ServerFixture {
  protected:
    void SetUp() override {
        ServerFixture::SetUp();
        copyHostileFixtures(dataDir);
        const std::string deep = cloudFileWithHeader(nestedArrays(100000));
        writeFile(dataDir / "deep.mcpc", deep);
        std::filesystem::create_directories(cacheDir / "clouds");
        writeFile(cacheDir / "deep.mcpc", deep);
        writeFile(cacheDir / "clouds" / "00112233445566778899aabbccddeeff.mcpc", deep);
    }

    // The answer to a cloud request for `name`, once it is no longer 202.
    HttpReply cloudOf(const std::string& name) {
        HttpReply r;
        for (int i = 0; i < 500; ++i) {
            r = get("/api/v1/volumes/" + name + "/cloud?samples=1000");
            if (r.status != 202) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return r;
    }
};

TEST_F(HostileData, ValidVolumesAreListedBuiltAndServed) {
    startServer();
    const json list = getJson("/api/v1/volumes", 200);
    std::vector<std::string> names;
    for (const json& v : list["volumes"]) names.push_back(v["name"]);
    EXPECT_NE(std::find(names.begin(), names.end(), "blob"), names.end()) << list.dump();
    EXPECT_NE(std::find(names.begin(), names.end(), "cube"), names.end()) << list.dump();
    for (const std::string name : {"blob", "cube"}) {
        const json ready = waitForCloud("/api/v1/volumes/" + name + "/cloud?samples=20000");
        ASSERT_EQ(ready["state"], "ready") << ready.dump();
        EXPECT_EQ(get(ready["url"].get<std::string>()).status, 200);
    }
    EXPECT_EQ(get("/healthz").status, 200);
}

TEST_F(HostileData, HostileVolumesGetErrorsThatKeepTheServersPathsToItself) {
    startServer();
    const std::string root = std::filesystem::canonical(dataDir).string();
    for (const std::string& file : hostileVolumeNames()) {
        const std::string name = file.substr(0, file.find('.'));
        const HttpReply r = cloudOf(name);
        EXPECT_TRUE(r.status == 404 || r.status == 500) << name << ": " << r.status << r.body;
        const json j = json::parse(r.body);
        const std::string message = j["error"]["message"];
        EXPECT_EQ(message.find(root), std::string::npos) << message;
        EXPECT_EQ(message.find(dataDir.string()), std::string::npos) << message;
        EXPECT_EQ(message.find(cacheDir.string()), std::string::npos) << message;
        if (r.status == 500) {
            EXPECT_EQ(j["error"]["code"], "build_failed") << r.body;
            EXPECT_NE(message.find(file), std::string::npos) << message;
        }
    }
    EXPECT_EQ(waitForCloud("/api/v1/volumes/blob/cloud?samples=20000")["state"], "ready");
    EXPECT_EQ(get("/healthz").status, 200);
}

TEST_F(HostileData, TheHugeSliceIsRefusedFromItsCompressedSize) {
    startServer();
    const HttpReply r = cloudOf("huge_slice");
    ASSERT_EQ(r.status, 500) << r.body;
    const std::string message = json::parse(r.body)["error"]["message"];
    EXPECT_NE(message.find("huge_slice.nhdr (data file truncated.raw.gz)"), std::string::npos)
        << message;
    EXPECT_NE(message.find("decompress to at most 66048"), std::string::npos) << message;
}

}  // namespace
}  // namespace mcvr::test
