// The anchors' table as run.sh prints it, a script that prints one, and
// scripts that fail or print nothing, in a temporary folder.

#include "core/render/scatter_anchors.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/error.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

const char* kTable =
    "variant                  order M        WxH  thr     B/pt    Hz_med   Hz_best     GB/s    "
    "Mpt/s\n"
    "b xray u16 xyz           shuf  16777216 512  1          6      79.1      82.0      8.0     "
    "1327\n"
    "b xray u16 xyz           shuf  16777216 512  2          6     143.5     150.2     14.4     "
    "2407\n"
    "d shaded u16+oct         shuf  16777216 512  2          8      46.0      47.1      6.2      "
    "772\n";

TEST(ScatterAnchors, ReadsTheRowsOfTheTable) {
    const auto rows = parseAnchorTable(std::string("# probe[start]: 1-thr FMA\n") + kTable);
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_EQ(rows[1].variant, "b xray u16 xyz");
    EXPECT_EQ(rows[1].order, "shuf");
    EXPECT_EQ(rows[1].samples, 16777216u);
    EXPECT_EQ(rows[1].side, 512);
    EXPECT_EQ(rows[1].threads, 2);
    EXPECT_DOUBLE_EQ(rows[1].medianHz, 143.5);
    EXPECT_DOUBLE_EQ(rows[1].bestHz, 150.2);
    const auto shaded = findAnchor(rows, "d shaded u16+oct", 512, 2);
    ASSERT_TRUE(shaded);
    EXPECT_DOUBLE_EQ(shaded->medianHz, 46.0);
    EXPECT_FALSE(findAnchor(rows, "b xray u16 xyz", 256, 2));
    EXPECT_FALSE(findAnchor(rows, "d shaded u16+oct", 512, 1));
}

class ScatterAnchorScript : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ =
            fs::temp_directory_path() / ("mcvr_anchors_" + std::to_string(std::random_device{}()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    fs::path script(const std::string& body) const {
        const fs::path path = dir_ / "run.sh";
        std::ofstream(path) << "#!/usr/bin/env bash\n" << body;
        return path;
    }

    fs::path dir_;
};

TEST_F(ScatterAnchorScript, RunsTheScriptWithTheRepeatsAndReadsItsTable) {
    // The script prints its table only when given the default volume and 3 repeats.
    const fs::path path =
        script(std::string("[[ -z $1 && $2 == 3 ]] || exit 7\ncat <<'T'\n") + kTable + "T\n");
    const auto rows = runAnchors(path, 3);
    ASSERT_EQ(rows.size(), 3u);
    EXPECT_DOUBLE_EQ(rows[2].medianHz, 46.0);
}

TEST_F(ScatterAnchorScript, AFailingScriptIsAnErrorNamingItsStatusAndLastLine) {
    const fs::path path = script("echo compiling\necho 'g++: not found'\nexit 3\n");
    try {
        runAnchors(path, 5);
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(path.string()), std::string::npos) << what;
        EXPECT_NE(what.find("exit status 3"), std::string::npos) << what;
        EXPECT_NE(what.find("g++: not found"), std::string::npos) << what;
    }
    EXPECT_THROW(runAnchors(script("echo nothing to see\n"), 5), Error);
    EXPECT_THROW(runAnchors(dir_ / "absent.sh", 5), Error);
}

}  // namespace
}  // namespace mcvr
