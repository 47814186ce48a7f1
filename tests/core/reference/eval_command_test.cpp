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
    EXPECT_EQ(perMethod["residual"], 2 * 5 * 2);  // K = 2 and 4
    EXPECT_EQ(perMethod["raycast"], 2 * 3);
    EXPECT_EQ(perMethod["siddon"], 2);
    EXPECT_EQ(perMethod["fvr"], 2 * 4);
    EXPECT_EQ(perMethod["plastimatch"], PlastimatchPeer::available() ? 2 * 2 : 0);
    EXPECT_FALSE(fs::exists(out / "plastimatch"));  // the peer's files go with it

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
        if (m == "residual") {
            EXPECT_FALSE(row.at("predicted_rms_gray").empty());
            continue;  // its rows are checked by ResidualRowsMatchTheirPrediction
        }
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

// The phantom of writeVolume in Hounsfield units (air, water and bone) as
// int16, and the attenuation plastimatch's mapping gives it as float.
std::pair<fs::path, fs::path> writeHounsfieldPhantom(const fs::path& dir) {
    std::vector<int16_t> hu;
    std::vector<float> mu;
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 20; ++i) {
                const double r = std::hypot((i - 9.5) / 8.0, (j - 7.0) / 6.0, (k - 6.0) / 5.0);
                hu.push_back(int16_t(r < 0.6 ? 900 + 20 * k : r < 1.0 ? 40 - 5 * i : -1000));
                mu.push_back(hu.back() <= -800 ? 0.0f : float(0.022 * (1.0 + hu.back() / 1000.0)));
            }
    const auto write = [&](const char* name, const char* type, const void* data, size_t bytes) {
        std::ofstream(dir / name, std::ios::binary)
            << "NRRD0004\ntype: " << type << "\ndimension: 3\nsizes: 20 16 12\nspacings: 1 1.2 "
            << "0.9\nendian: little\nencoding: raw\n\n"
            << std::string(static_cast<const char*>(data), bytes);
        return dir / name;
    };
    return {write("hu.nrrd", "int16", hu.data(), hu.size() * 2),
            write("mu.nrrd", "float", mu.data(), mu.size() * 4)};
}

// --density hu hands plastimatch the Hounsfield units to map itself: its
// images equal those of the attenuation given as densities, and so do ours.
TEST_F(EvalCommand, DensityHuAgreesWithPlastimatchsOwnMapping) {
    if (!PlastimatchPeer::available()) GTEST_SKIP() << "plastimatch is not on PATH";
    const auto [hu, mu] = writeHounsfieldPhantom(dir_);
    const auto evaluate = [&](const fs::path& volume, const std::string& out,
                              std::vector<std::string> extra) {
        std::vector<std::string> args = {
            volume.string(), "--out",     (dir_ / out).string(), "--size",   "24x24", "--samples",
            "256K",          "--methods", "mc,plastimatch",      "--repeat", "1",     "--no-plot"};
        args.insert(args.end(), extra.begin(), extra.end());
        EXPECT_EQ(run(args), 0);
        std::map<std::string, std::map<std::string, std::string>> rows;
        for (const auto& row : readCsv(dir_ / out / "results.csv").rows)
            rows[row.at("method") + " " + row.at("parameter") + " " + row.at("view")] = row;
        return rows;
    };
    const auto mapped = evaluate(hu, "hu", {"--density", "hu"});
    const auto given = evaluate(mu, "mu", {});
    ASSERT_EQ(mapped.size(), 2u * 3u);  // mc, plastimatch exact and uniform, two views
    for (const auto& [key, row] : mapped) {
        SCOPED_TRACE(key);
        const auto& other = given.at(key);
        const double a = std::stod(row.at("rms_gray")), b = std::stod(other.at("rms_gray"));
        if (row.at("method") == "mc") {
            EXPECT_EQ(a, b);  // the same densities, the same samples
            continue;
        }
        EXPECT_NE(row.at("note").find("-P preprocess"), std::string::npos) << row.at("note");
        EXPECT_EQ(other.at("note").find("-P preprocess"), std::string::npos);
        EXPECT_NEAR(a, b, 1e-3 * b + 1e-4);
    }
}

// Residual rows: the measured error within 15 % of the prediction from the
// exact images of the residual's parts, no bias, less error than the plain
// cloud's at the same count, and the render time including the coarse
// projection.
TEST_F(EvalCommand, ResidualRowsMatchTheirPrediction) {
    const fs::path volume = writeVolume(dir_);
    const fs::path out = dir_ / "residual";
    ASSERT_EQ(run({volume.string(), "--out", out.string(), "--size", "32x32", "--samples",
                   "16K,64K,256K", "--methods", "mc,residual", "--residual-factors", "2,4",
                   "--repeat", "1", "--no-plot"}),
              0);
    std::map<std::string, double> plain;
    std::vector<std::map<std::string, std::string>> residual;
    for (const auto& row : readCsv(out / "results.csv").rows) {
        if (row.at("method") == "mc")
            plain[row.at("samples") + row.at("view")] = std::stod(row.at("rms_gray"));
        else
            residual.push_back(row);
    }
    ASSERT_EQ(residual.size(), 2u * 3u * 2u);
    for (const auto& row : residual) {
        SCOPED_TRACE(row.at("parameter") + " " + row.at("samples") + " " + row.at("view"));
        EXPECT_EQ(row.at("method"), "residual");
        const double rms = std::stod(row.at("rms_gray"));
        EXPECT_NEAR(rms / std::stod(row.at("predicted_rms_gray")), 1.0, 0.15);
        if (!row.at("bias_z").empty()) {
            EXPECT_LT(std::abs(std::stod(row.at("bias_z"))), 4.0);
        }
        EXPECT_LT(rms, plain.at(row.at("samples") + row.at("view")));
        EXPECT_GT(std::stod(row.at("render_s")), 0.0);
    }
    // Residual clouds are drawn with the tent kernel, at K = 2, 4 or 8.
    EXPECT_THROW(
        run({volume.string(), "--out", out.string(), "--methods", "residual", "--kernel", "box"}),
        ArgumentError);
    EXPECT_THROW(run({volume.string(), "--out", out.string(), "--methods", "residual",
                      "--residual-factors", "3"}),
                 ArgumentError);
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
