// Volume files made to crash or exhaust a reader (tests/fixtures/hostile):
// each is refused with a VolumeError naming the file, what is wrong and what
// to check, before anything is allocated from the sizes it claims.

#include <sys/resource.h>

#include <gtest/gtest.h>

#include "core/volume/volume_hash.h"
#include "core/volume/volume_stats.h"
#include "core/volume_io/open_volume.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/hostile_files.h"

namespace mcvr {
namespace {

// What `info` does with a volume: open it, scan every sample, hash them.
void inspect(const std::filesystem::path& path) {
    auto volume = openVolume(path);
    (void)scanVolume(*volume);
    (void)hashVolume(*volume);
}

void expectRefused(const std::string& name, std::initializer_list<std::string> parts) {
    const std::string path = (test::hostileFixtures() / name).string();
    try {
        inspect(path);
        ADD_FAILURE() << name << " was read without an error";
    } catch (const VolumeError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(path), std::string::npos) << message;
        for (const std::string& p : parts)
            EXPECT_NE(message.find(p), std::string::npos)
                << name << ": the message '" << message << "' does not contain '" << p << "'";
    }
}

TEST(HostileVolumes, PatternRangeDownToInt64MinIsCountedWithoutOverflow) {
    expectRefused("pattern_int64_min.nhdr", {"data file pattern range 0 -9223372036854775808 -1",
                                             "gives 9223372036854775809 file names",
                                             "more than the 1048576", "check the first index"});
    expectRefused("pattern_int64_min.mhd",
                  {"ElementDataFile pattern range", "more than the 1048576"});
}

TEST(HostileVolumes, PatternUpToInt64MaxStopsThere) {
    // Two names, the sizes' two slices: with the first file there, the
    // second is missing, and its name is INT64_MAX's, not one past it.
    test::TempDir dir;
    const std::filesystem::path header = dir / "pattern_overflow.nhdr";
    std::filesystem::copy_file(test::hostileFixtures() / "pattern_overflow.nhdr", header);
    test::writeFile(dir / "f9223372036854775806.raw", "abcd");
    test::expectVolumeError([&] { inspect(header); },
                            {header.string(), "f9223372036854775807.raw", "does not exist"});
}

TEST(HostileVolumes, PatternIndexInt64MinIsNamedWithoutNegatingIt) {
    test::TempDir dir;
    test::writeFile(dir / "min.nhdr",
                    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                    "data file: f%d.raw -9223372036854775808 -9223372036854775807 1 2\n");
    const std::string p = (dir / "min.nhdr").string();
    test::expectVolumeError([&] { inspect(p); },
                            {p, "f-9223372036854775808.raw", "does not exist"});
}

TEST(HostileVolumes, PatternsOfLongNamesAreCappedByTheirBytes) {
    test::TempDir dir;
    const std::string pattern(60000, 'x');
    test::writeFile(dir / "long.nhdr",
                    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 5000\n"
                    "encoding: raw\ndata file: " +
                        pattern + "%d 1 5000 1 2\n");
    const std::string p = (dir / "long.nhdr").string();
    test::expectVolumeError([&] { inspect(p); },
                            {p, "gives 5000 file names", "more than the 1118"});
}

TEST(HostileVolumes, TruncatedGzipCannotClaimAHugeSlice) {
    const rusage before = [] {
        rusage r{};
        getrusage(RUSAGE_SELF, &r);
        return r;
    }();
    expectRefused(
        "huge_slice.nhdr",
        {"data file", "truncated.raw.gz", "65536x65536x2 uint8 = 8589934592 bytes",
         "compressed data hold 64 bytes", "decompress to at most 66048", "the file is truncated"});
    expectRefused("huge_volume.nhdr", {"1048576x1048576x1 uint8", "compressed data hold 64 bytes"});
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 << 10) << "kilobytes of peak memory";
}

TEST(HostileVolumes, ByteSkipPastTheEndIsRefusedBeforeItIsAdded) {
    expectRefused("byte_skip_max.nrrd",
                  {"skips 9223372036854775807 bytes", "past the end of the file", "holds 8 bytes"});
    expectRefused("gzip_byte_skip_max.nhdr",
                  {"after skipping 9223372036854775807 bytes", "decompress to at most 66048"});
}

}  // namespace
}  // namespace mcvr
