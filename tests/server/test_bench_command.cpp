// `mcvr-server bench` as a user runs it, on the embedded engine CT at a
// small sample count: its figures without anchors, beside anchors that a
// stand-in run.sh prints (in a temporary folder), in each mode, and a
// failing anchor script reported as such.

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr {
namespace {

const std::string kEngine = std::string(MCVR_SOURCE_DIR) + "/data/engine.nhdr";

/// The bench's JSON at 64K samples, one repeat, with `extra` options.
nlohmann::json bench(const std::string& extra) {
    const test::ProgramRun run = test::runProgram(
        MCVR_SERVER_EXE, "bench " + kEngine + " --samples 64K --repeat 1 --json " + extra);
    EXPECT_EQ(run.exitCode, 0) << run.output;
    return nlohmann::json::parse(run.output.substr(run.output.find('{')));
}

/// A run.sh that prints an anchors table, 40 Hz for X-ray and 10 Hz shaded
/// at every thread count, and the folder it is in.
struct StandInAnchors {
    test::TempDir dir;
    StandInAnchors() {
        std::ofstream out(dir / "run.sh");
        out << "echo 'variant order M WxH thr B/pt Hz_med Hz_best GB/s Mpt/s'\n"
               "for t in 1 2 3 4 5 6 7 8; do for s in 256 512; do\n"
               "  echo \"b xray u16 xyz   shuf 16777216 $s $t 6 40.0 41.0 4.0 671\"\n"
               "  echo \"d shaded u16+oct shuf 16777216 $s $t 8 10.0 11.0 1.3 168\"\n"
               "done; done\n";
    }
};

TEST(BenchCommand, ReportsItsFiguresWithoutAnchors) {
    const nlohmann::json r = bench("--anchors /nonexistent");
    EXPECT_EQ(r["mode"], "xray");
    EXPECT_EQ(r["samples"], 65536);
    EXPECT_GT(r["render_hz"].get<double>(), 0.0);
    EXPECT_GT(r["other_projection_hz"].get<double>(), 0.0);
    EXPECT_GT(r["set_decode_render_s"].get<double>(), 0.0);
    EXPECT_GT(r["baseline_hz"].get<double>(), 0.0);
    EXPECT_FALSE(r.contains("anchor_hz"));
}

TEST(BenchCommand, GivesFiguresAsFractionsOfTheAnchors) {
    const StandInAnchors anchors;
    const nlohmann::json r =
        bench("--size 256x256 --rounds 2 --anchors " + anchors.dir.path().string());
    EXPECT_EQ(r["anchor_variant"], "b xray u16 xyz");
    EXPECT_EQ(r["anchor_size"], 256);
    EXPECT_DOUBLE_EQ(r["anchor_hz"].get<double>(), 40.0);
    EXPECT_EQ(r["rounds"], 2);
    EXPECT_NEAR(r["render_to_anchor"].get<double>(), r["render_hz"].get<double>() / 40.0,
                0.5 * r["render_hz"].get<double>() / 40.0);
    EXPECT_GT(r["set_to_anchor"].get<double>(), 0.0);
    EXPECT_GT(r["baseline_to_anchor"].get<double>(), 0.0);
}

TEST(BenchCommand, ShadedAndDepthCuedModesHaveTheirAnchors) {
    const StandInAnchors anchors;
    const nlohmann::json shaded = bench("--mode shaded --anchors " + anchors.dir.path().string());
    EXPECT_EQ(shaded["mode"], "shaded");
    EXPECT_EQ(shaded["anchor_variant"], "d shaded u16+oct");
    EXPECT_EQ(shaded["anchor_size"], 512);
    EXPECT_DOUBLE_EQ(shaded["anchor_hz"].get<double>(), 10.0);
    EXPECT_FALSE(shaded.contains("set_decode_render_s"));
    const nlohmann::json depth =
        bench("--mode depth --size 2048x2048 --anchors " + anchors.dir.path().string());
    EXPECT_EQ(depth["anchor_variant"], "b xray u16 xyz");
    EXPECT_EQ(depth["anchor_size"], 512);  // the anchors time no larger image
    EXPECT_GT(depth["render_hz"].get<double>(), 0.0);
}

TEST(BenchCommand, AFailingAnchorScriptIsReported) {
    const test::TempDir dir;
    std::ofstream(dir / "run.sh") << "echo 'points.cpp: error: no AVX-512'\nexit 1\n";
    const test::ProgramRun run = test::runProgram(
        MCVR_SERVER_EXE,
        "bench " + kEngine + " --samples 64K --repeat 1 --anchors " + dir.path().string());
    EXPECT_NE(run.exitCode, 0);
    EXPECT_NE(run.output.find("exit status 1"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("no AVX-512"), std::string::npos) << run.output;
    const test::ProgramRun skipped = test::runProgram(
        MCVR_SERVER_EXE, "bench " + kEngine + " --samples 64K --repeat 1 --no-anchors --anchors " +
                             dir.path().string());
    EXPECT_EQ(skipped.exitCode, 0) << skipped.output;
    EXPECT_NE(skipped.output.find("not run (--no-anchors)"), std::string::npos) << skipped.output;
}

}  // namespace
}  // namespace mcvr
