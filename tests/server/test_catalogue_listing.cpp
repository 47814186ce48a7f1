// The catalogue's listing is kept between requests: many list requests at
// once share a scan of the data folder instead of each making one, and a
// volume added or removed, at the top of the folder or deeper, shows
// within a couple of seconds.

#include <future>

#include "tests/server/server_fixture.h"

namespace mcvr::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

class CatalogueListing : public ServerFixture {
  protected:
    bool lists(const std::string& name) {
        const json list = getJson("/api/v1/volumes", 200);
        for (const auto& v : list["volumes"])
            if (v["name"] == name) return true;
        return false;
    }
    /// Polls the list until `name` is in it (or out of it); the seconds that took.
    double secondsUntil(const std::string& name, bool present) {
        const auto start = std::chrono::steady_clock::now();
        while (lists(name) != present &&
               std::chrono::steady_clock::now() - start < std::chrono::seconds(10))
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
};

TEST_F(CatalogueListing, ListRequestsAtOnceShareAScan) {
    startServer();
    const uint64_t before = server->catalogue().scans();
    std::vector<std::future<int>> requests;
    for (int i = 0; i < 50; ++i)
        requests.push_back(
            std::async(std::launch::async, [this] { return get("/api/v1/volumes").status; }));
    for (auto& r : requests) EXPECT_EQ(r.get(), 200);
    // Within a second of each other they need no scan at all; a slow
    // machine may let the listing reach its age once or twice.
    EXPECT_LE(server->catalogue().scans() - before, 2u);
}

TEST_F(CatalogueListing, AddedAndRemovedVolumesShowWithinSeconds) {
    fs::create_directories(dataDir / "sub");
    startServer();
    EXPECT_FALSE(lists("top"));
    writeNrrdVolume(dataDir, "top", 4);
    writeNrrdVolume(dataDir / "sub", "deep", 4);
    EXPECT_LT(secondsUntil("top", true), 3.0);
    EXPECT_LT(secondsUntil("deep", true), 3.0);
    EXPECT_EQ(get("/api/v1/volumes/deep").status, 200);
    fs::remove(dataDir / "sub" / "deep.nhdr");
    EXPECT_LT(secondsUntil("deep", false), 3.0);
    EXPECT_EQ(get("/api/v1/volumes/deep").status, 404);
}

}  // namespace
}  // namespace mcvr::test
