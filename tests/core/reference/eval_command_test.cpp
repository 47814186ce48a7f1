// `mcvr-server eval` end to end on a small volume written to a temporary
// folder: the CSV has the stated columns first and a row per method,
// parameter, sample count and view, with errors that behave as they must.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "core/util/error.h"
#include "eval/eval_commands.h"
#include "eval/plastimatch_peer.h"
#include "tests/core/reference/eval_test_files.h"
#include "tests/support/plotting_python.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;
using test::Csv;
using test::readCsv;
using test::writeVolume;

class EvalCommand : public testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("mcvr_eval_test_" + std::to_string(::getpid()) + "_" + std::to_string(std::rand()));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    int run(std::vector<std::string> args) {
        args.insert(args.begin(), "eval");
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        return runEval(int(argv.size()), argv.data());
    }

    fs::path dir_;
};

TEST_F(EvalCommand, WritesTheStatedColumnsAndRows) {
    const fs::path volume = writeVolume(dir_);
    const fs::path out = dir_ / "out";
    ASSERT_EQ(run({volume.string(), "--out", out.string(), "--size", "24x24", "--samples",
                   "16K,64K,256K,1M,4M", "--steps", "2,1,0.5", "--repeat", "1", "--no-plot"}),
              0);
    const Csv csv = readCsv(out / "results.csv");
    const std::vector<std::string> first = {"method",       "parameter", "samples",  "view",
                                            "preprocess_s", "render_s",  "rms_gray", "bias_z"};
    ASSERT_GE(csv.header.size(), first.size());
    EXPECT_EQ(std::vector<std::string>(csv.header.begin(), csv.header.begin() + 8), first);

    std::map<std::string, int> perMethod;
    for (const auto& row : csv.rows) ++perMethod[row.at("method")];
    // Two views (the defaults: azimuth 30 elevation 20, and the front view).
    EXPECT_EQ(perMethod["mc"], 2 * 5);
    EXPECT_EQ(perMethod["qmc"], 2 * 5);
    EXPECT_EQ(perMethod["hybrid"], 2 * 5);
    EXPECT_EQ(perMethod["raycast"], 2 * 3);
    EXPECT_EQ(perMethod["siddon"], 2);
    EXPECT_EQ(perMethod["fvr"], 2 * 4);
    EXPECT_EQ(perMethod["plastimatch"], PlastimatchPeer::available() ? 2 * 2 : 0);

    std::map<std::string, std::map<std::string, double>> rmsAt;  // method+view -> samples -> rms
    for (const auto& row : csv.rows) {
        const std::string& m = row.at("method");
        SCOPED_TRACE(m + " " + row.at("parameter") + " " + row.at("view"));
        if (m != "plastimatch") {
            EXPECT_GT(std::stoull(row.at("samples")), 0u);
        }
        const double rms = std::stod(row.at("rms_gray"));
        EXPECT_TRUE(std::isfinite(rms) && rms > 0.0);
        EXPECT_GE(std::stod(row.at("render_s")), 0.0);
        const bool monteCarlo = m == "mc" || m == "qmc" || m == "hybrid";
        EXPECT_EQ(row.at("bias_z").empty(), !monteCarlo);
        if (monteCarlo) {
            EXPECT_LT(std::abs(std::stod(row.at("bias_z"))), 5.0);
            rmsAt[m + row.at("view")][row.at("samples")] = rms;
        }
    }
    // Monte Carlo: 256 times the samples, 16 times less error (within noise).
    for (const char* view : {"az30_el20", "az0_el0"}) {
        const auto& mc = rmsAt[std::string("mc") + view];
        EXPECT_NEAR(mc.at("16384") / mc.at("4194304"), 16.0, 5.0) << view;
        const auto& qmc = rmsAt[std::string("qmc") + view];
        EXPECT_LT(qmc.at("4194303"), mc.at("4194304")) << view;
    }
}

TEST_F(EvalCommand, RejectsUnknownMethodsAndMissingOutput) {
    const fs::path volume = writeVolume(dir_);
    EXPECT_THROW(run({volume.string(), "--out", (dir_ / "o").string(), "--methods", "mc,magic"}),
                 Error);
    EXPECT_THROW(run({volume.string()}), Error);
    EXPECT_THROW(run({volume.string(), "--out", (dir_ / "o").string(), "--views", "30"}), Error);
}

// --mode shaded: rows for the sampling methods only, each error near the one
// the integrated reference predicts for its sample count, and no bias.
TEST_F(EvalCommand, ShadedModeMeasuresTheWeightedEstimatorAgainstItsReference) {
    const fs::path volume = writeVolume(dir_);
    const fs::path out = dir_ / "shaded";
    ASSERT_EQ(run({volume.string(), "--out", out.string(), "--mode", "shaded", "--size", "16x16",
                   "--samples", "16K,64K,256K", "--methods", "mc,qmc", "--views", "0,0;90,0",
                   "--repeat", "1", "--no-plot"}),
              0);
    const Csv csv = readCsv(out / "results.csv");
    ASSERT_EQ(csv.rows.size(), 2u * 3u * 2u);
    std::map<std::string, double> mcRms;
    for (const auto& row : csv.rows) {
        SCOPED_TRACE(row.at("method") + " " + row.at("samples") + " " + row.at("view"));
        const double rms = std::stod(row.at("rms_gray"));
        const double predicted = std::stod(row.at("predicted_rms_gray"));
        ASSERT_TRUE(std::isfinite(rms) && rms > 0.0);
        EXPECT_NE(row.at("note").find("shaded"), std::string::npos);
        if (row.at("method") == "mc") {
            // 768 values a row: the RMS error's own spread is about 3 %.
            EXPECT_NEAR(rms / predicted, 1.0, 0.15);
            EXPECT_LT(std::abs(std::stod(row.at("bias_z"))), 4.0);
            mcRms[row.at("view") + row.at("samples")] = rms;
        } else {
            EXPECT_LT(rms, 1.1 * predicted);  // quasi-Monte Carlo does no worse
        }
    }
    EXPECT_NEAR(mcRms.at("az0_el016384") / mcRms.at("az0_el0262144"), 4.0, 0.6);

    // X-ray-only methods and non-axis views are refused with their reason.
    EXPECT_THROW(run({volume.string(), "--out", out.string(), "--mode", "shaded", "--methods",
                      "mc,raycast"}),
                 ArgumentError);
    EXPECT_THROW(run({volume.string(), "--out", out.string(), "--mode", "shaded", "--methods", "mc",
                      "--samples", "1K", "--views", "30,20", "--no-plot"}),
                 ArgumentError);
}

// The chart script on a CSV from a short run, where matplotlib is installed.
TEST_F(EvalCommand, ChartScriptDrawsBothCharts) {
    const fs::path script = fs::path(MCVR_SOURCE_DIR) / "bench" / "plot_eval.py";
    const auto python = test::plottingPython();
    if (!python) GTEST_SKIP() << test::kNoPlottingPython;
    const fs::path volume = writeVolume(dir_);
    const fs::path out = dir_ / "out";
    ASSERT_EQ(run({volume.string(), "--out", out.string(), "--size", "16x16", "--samples",
                   "1K,4K,16K", "--methods", "mc,qmc,raycast,fvr", "--filters", "cubic", "--repeat",
                   "1", "--no-plot"}),
              0);
    const std::string cmd =
        *python + " '" + script.string() + "' '" + (out / "results.csv").string() + "' >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (const char* png : {"error_vs_time.png", "error_vs_samples.png"}) {
        ASSERT_TRUE(fs::exists(out / png)) << png;
        EXPECT_GT(fs::file_size(out / png), 10000u) << png;
    }
}

}  // namespace
}  // namespace mcvr
