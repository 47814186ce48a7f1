// Saving to real files: the file appears only when complete, a failed save
// leaves no temporary behind and keeps an existing file, and every error
// names the file and the operating system's reason.

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

using test::expectMentions;

namespace fs = std::filesystem;

std::string contents(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFile(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

std::string saveMessage(const fs::path& p, const PointCloud& cloud) {
    return test::cloudErrorOf([&] { saveCloud(p, cloud); });
}

class SaveCloud : public ::testing::Test {
  protected:
    void SetUp() override {
        const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
        dir = fs::temp_directory_path() /
              ("mcvr-test-cloud-" + std::to_string(::getpid()) + "-" + test);
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override {
        fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
        fs::remove_all(dir);
    }

    /// Names in the test folder, sorted.
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
        std::sort(names.begin(), names.end());
        return names;
    }

    fs::path dir;
    fs::path target() const { return dir / "a.mcpc"; }
    PointCloud cloud = test::makeCloud(25, 10, PositionEncoding::UNorm16, {"normal_oct16"});
};

TEST_F(SaveCloud, WritesTheSameBytesAsTheStreamWriter) {
    saveCloud(target(), cloud);
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
    EXPECT_EQ(contents(target()), test::cloudBytes(cloud));
    EXPECT_TRUE(test::sameSamples(readCloud(target()), cloud));
    CloudReader reader(target());
    EXPECT_EQ(reader.name(), target().string());
}

TEST_F(SaveCloud, FileAppearsOnlyWhenComplete) {
    int calls = 0;
    saveCloud(target(), cloud, [&](uint64_t, uint64_t) {
        ++calls;
        EXPECT_FALSE(fs::exists(target()));
        const std::vector<std::string> names = entries();
        ASSERT_EQ(names.size(), 1u);
        EXPECT_EQ(names[0].rfind("a.mcpc.tmp-", 0), 0u) << names[0];
    });
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, ReplacesAnExistingFile) {
    writeFile(target(), "an older cloud");
    saveCloud(target(), cloud);
    EXPECT_EQ(contents(target()), test::cloudBytes(cloud));
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, InterruptedSaveKeepsTheExistingFile) {
    auto interrupt = [](uint64_t done, uint64_t) {
        if (done >= 10) throw std::runtime_error("interrupted");
    };
    EXPECT_THROW(saveCloud(target(), cloud, interrupt), std::runtime_error);
    EXPECT_TRUE(entries().empty());

    writeFile(target(), "precious");
    EXPECT_THROW(saveCloud(target(), cloud, interrupt), std::runtime_error);
    EXPECT_EQ(contents(target()), "precious");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, InvalidHeaderLeavesNothing) {
    writeFile(target(), "precious");
    cloud.header().totalMass = std::nan("");
    expectMentions(saveMessage(target(), cloud), {target().string(), "\"totalMass\""});
    EXPECT_EQ(contents(target()), "precious");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, MissingDirectory) {
    const fs::path p = dir / "no" / "such" / "a.mcpc";
    expectMentions(saveMessage(p, cloud), {p.string(), "No such file or directory"});
    EXPECT_TRUE(entries().empty());
}

TEST_F(SaveCloud, ParentIsAFile) {
    writeFile(dir / "plain", "x");
    const fs::path p = dir / "plain" / "a.mcpc";
    expectMentions(saveMessage(p, cloud), {p.string(), "Not a directory"});
    EXPECT_EQ(entries(), std::vector<std::string>{"plain"});
}

TEST_F(SaveCloud, TargetIsADirectory) {
    fs::create_directory(target());
    writeFile(target() / "inside", "kept");
    expectMentions(saveMessage(target(), cloud), {target().string(), "rename"});
    EXPECT_EQ(contents(target() / "inside"), "kept");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, UnwritableDirectory) {
    if (::geteuid() == 0) GTEST_SKIP() << "running as root, which may write anywhere";
    writeFile(target(), "precious");
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
    expectMentions(saveMessage(target(), cloud), {target().string(), "Permission denied"});
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
    EXPECT_EQ(contents(target()), "precious");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

// A file size limit makes write() fail part way, as a full disk does.
TEST_F(SaveCloud, FailedWriteNamesTheOsReasonAndKeepsTheExistingFile) {
    writeFile(target(), "precious");
    rlimit saved{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
    rlimit small = saved;
    small.rlim_cur = 100;  // the header alone is larger
    void (*previous)(int) = ::signal(SIGXFSZ, SIG_IGN);
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    const std::string message = saveMessage(target(), cloud);
    ::setrlimit(RLIMIT_FSIZE, &saved);
    ::signal(SIGXFSZ, previous);
    expectMentions(message, {target().string(), "writing failed", "File too large"});
    EXPECT_EQ(contents(target()), "precious");
    EXPECT_EQ(entries(), std::vector<std::string>{"a.mcpc"});
}

TEST_F(SaveCloud, ReadErrorsNameTheFile) {
    const fs::path missing = dir / "missing.mcpc";
    try {
        (void)readCloud(missing);
        FAIL() << "expected a CloudError";
    } catch (const CloudError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot open point cloud " + missing.string() + ": No such file or directory");
    }

    saveCloud(target(), cloud);
    std::string bytes = contents(target());
    const size_t chunk1 = test::fileHeaderBytes(bytes) + chunkBytes(cloud.header(), 10);
    bytes[chunk1 + 20] ^= 0x40;
    writeFile(target(), bytes);
    try {
        (void)readCloud(target());
        FAIL() << "expected a CloudError";
    } catch (const CloudError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(target().string() + ": chunk 1: CRC32C", 0), 0u)
            << e.what();
    }
}

TEST_F(SaveCloud, TruncatedFileReadsToItsLastWholeChunk) {
    saveCloud(target(), cloud);
    const size_t header = test::fileHeaderBytes(contents(target()));
    fs::resize_file(target(), header + chunkBytes(cloud.header(), 10) + 7);
    std::string warning;
    const PointCloud read = readCloud(target(), kAllSamples, &warning);
    EXPECT_EQ(read.size(), 10u);
    EXPECT_EQ(warning, target().string() + " is truncated: 10 of 25 samples readable");
}

}  // namespace
}  // namespace mcvr
