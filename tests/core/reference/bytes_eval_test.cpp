// `mcvr-server eval-bytes` end to end on a small volume: the CSV's columns,
// its byte counts against the file layout, and errors that behave as the
// transports must (points: Monte Carlo; PNG: the same plus rounding; a
// coarser volume: more error for fewer bytes).

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/cloud/cloud_format.h"
#include "eval/eval_commands.h"
#include "tests/core/reference/eval_test_files.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;
using test::Csv;

struct Point {
    uint64_t samples, bytes;
    double rms;
};

class BytesEval : public testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = new fs::path(fs::temp_directory_path() /
                            ("mcvr_bytes_eval_test_" + std::to_string(::getpid())));
        fs::create_directories(*dir_);
        const fs::path volume = test::writeVolume(*dir_);
        std::vector<std::string> args = {"eval-bytes", volume.string(),
                                         "--out",      (*dir_ / "out").string(),
                                         "--size",     "24x24",
                                         "--samples",  "1M",
                                         "--orbit",    "3",
                                         "--no-plot"};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        status_ = runEvalBytes(int(argv.size()), argv.data());
        csv_ = new Csv(test::readCsv(*dir_ / "out" / "bytes.csv"));
    }
    static void TearDownTestSuite() {
        fs::remove_all(*dir_);
        delete dir_;
        delete csv_;
    }

    /// The rows of one transport and view count, in the CSV's order.
    static std::vector<Point> series(const std::string& transport, int views) {
        std::vector<Point> out;
        for (const auto& row : csv_->rows)
            if (row.at("transport") == transport && std::stoi(row.at("views")) == views)
                out.push_back({std::stoull(row.at("samples")), std::stoull(row.at("bytes")),
                               std::stod(row.at("rms_gray"))});
        return out;
    }

    static fs::path* dir_;
    static Csv* csv_;
    static int status_;
};

fs::path* BytesEval::dir_ = nullptr;
Csv* BytesEval::csv_ = nullptr;
int BytesEval::status_ = -1;

TEST_F(BytesEval, WritesEveryTransportForOneViewAndTheOrbit) {
    ASSERT_EQ(status_, 0);
    EXPECT_EQ(csv_->header, (std::vector<std::string>{"transport", "views", "samples", "parameter",
                                                      "bytes", "rms_gray"}));
    for (const char* t : {"points16", "points_float32", "points_set", "points_residual", "png",
                          "png_progressive", "volume"})
        for (const int views : {1, 3}) EXPECT_FALSE(series(t, views).empty()) << t << " " << views;
    EXPECT_EQ(series("volume", 1).size(), 3u);  // full, half and quarter resolution
    // Nothing is left behind but the results.
    EXPECT_EQ(std::distance(fs::directory_iterator(*dir_ / "out"), fs::directory_iterator{}), 1);
}

TEST_F(BytesEval, PointBytesAreTheFileUpToTheLastWholeChunk) {
    const auto plain = series("points16", 1);
    ASSERT_GE(plain.size(), 5u);
    for (size_t i = 1; i < plain.size(); ++i) {
        const uint64_t chunks = (plain[i].samples - plain[i - 1].samples) / 65536;
        EXPECT_EQ(plain[i].samples % 65536, 0u);
        EXPECT_EQ(plain[i].bytes - plain[i - 1].bytes,
                  chunks * (kChunkPrefixBytes + kCrcBytes + 6 * 65536));
    }
    // A cloud serves every view: the orbit costs no more bytes.
    const auto orbit = series("points16", 3);
    ASSERT_EQ(orbit.size(), plain.size());
    for (size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(orbit[i].bytes, plain[i].bytes);
    // float32 positions: twice the position bytes for the same samples.
    const auto floats = series("points_float32", 1);
    ASSERT_EQ(floats.size(), plain.size());
    EXPECT_NEAR(double(floats.back().bytes) / double(plain.back().bytes), 2.0, 0.01);
    // Set coding: well under half the bytes of 16-bit positions for the same samples.
    const auto set = series("points_set", 1);
    EXPECT_EQ(set.back().samples, plain.back().samples);
    EXPECT_LT(double(set.back().bytes), 0.5 * double(plain.back().bytes));
}

TEST_F(BytesEval, ErrorsFallAsMonteCarloAndPngAddsOnlyRounding) {
    const auto plain = series("points16", 1), png = series("png", 1);
    ASSERT_EQ(plain.size(), png.size());
    // 16 times the samples, a quarter of the error (within noise).
    const Point& first = plain.front();
    const Point& last = plain.back();
    ASSERT_EQ(last.samples, 16 * first.samples);
    EXPECT_NEAR(first.rms / last.rms, 4.0, 1.0);
    for (size_t i = 0; i < png.size(); ++i) {
        EXPECT_EQ(png[i].samples, plain[i].samples);
        // Rounding to a gray level adds at most 1/2 in each pixel.
        EXPECT_GE(png[i].rms, 0.9 * plain[i].rms);
        EXPECT_LE(png[i].rms, plain[i].rms + 0.5);
    }
    // Images are per view: three views cost about three times the bytes.
    const auto pngOrbit = series("png", 3), progressive = series("png_progressive", 1);
    const double ratio = double(pngOrbit.back().bytes) / double(png.back().bytes);
    EXPECT_GT(ratio, 2.0);
    EXPECT_LT(ratio, 4.0);
    // A progressive stream has sent every earlier image too.
    uint64_t sum = 0;
    for (size_t i = 0; i < png.size(); ++i) {
        sum += png[i].bytes;
        EXPECT_EQ(progressive[i].bytes, sum);
    }
}

// The residual cloud (K = 2): its coarse section comes before its first
// chunk, it serves every view, its error falls as Monte Carlo's from where
// both signs have samples, and at the same samples it is below the plain
// set-coded cloud's.
TEST_F(BytesEval, ResidualRowsStartAfterItsCoarseGridAndErrBelowPlain) {
    const auto residual = series("points_residual", 1), set = series("points_set", 1);
    ASSERT_GE(residual.size(), 4u);
    for (const auto& row : csv_->rows) {
        if (row.at("transport") == "points_residual") {
            EXPECT_EQ(row.at("parameter"), "K=2");
        }
    }
    const auto orbit = series("points_residual", 3);
    ASSERT_EQ(orbit.size(), residual.size());
    for (size_t i = 0; i < residual.size(); ++i) EXPECT_EQ(orbit[i].bytes, residual[i].bytes);
    // The coarse grid of the 20 x 16 x 12 phantom at K = 2 (11 x 9 x 7 knots)
    // is more than the header and the chunks' bytes a sample would give.
    const double perSample = double(residual.back().bytes - residual.front().bytes) /
                             double(residual.back().samples - residual.front().samples);
    EXPECT_GT(double(residual.front().bytes), perSample * double(residual.front().samples) + 200);
    for (size_t i = 1; i < residual.size(); ++i)
        EXPECT_GT(residual[i].bytes, residual[i - 1].bytes);
    const Point &first = residual.front(), &last = residual.back();
    EXPECT_NEAR(first.rms / last.rms, std::sqrt(double(last.samples) / double(first.samples)),
                0.35 * std::sqrt(double(last.samples) / double(first.samples)));
    ASSERT_EQ(last.samples, set.back().samples);
    EXPECT_LT(last.rms, 0.7 * set.back().rms);
}

TEST_F(BytesEval, CoarserVolumesCostFewerBytesAndMoreError) {
    const auto v = series("volume", 1);
    ASSERT_EQ(v.size(), 3u);
    // The phantom holds three values, which zlib packs tighter than the many
    // a 2x2x2 average makes: only from half to quarter are the bytes sure to
    // fall. The error grows with every halving.
    EXPECT_GT(v[1].bytes, v[2].bytes);
    EXPECT_LT(v[0].rms, v[1].rms);
    EXPECT_LT(v[1].rms, v[2].rms);
}

}  // namespace
}  // namespace mcvr
