// `mcvr-server preprocess` writes format v2 unless told --format v1: set-coded
// chunks at a quarter of a voxel, 4K samples first and doubling up to the
// --chunk size, byte for byte what `--format v2` writes; v2's own options are
// refused beside --format v1. A density mapping gives a v3 cloud that names
// it, which `info` prints; so does a DICOM series' folder with its axes.
// --residual auto draws the cloud of the candidate it prints as cheapest.

#include <signal.h>

#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/set_chunk.h"
#include "tests/core/volume/dicom_test_slice.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/support/child_process.h"

namespace mcvr {
namespace {

namespace fs = std::filesystem;

class PreprocessCommand : public testing::Test {
  protected:
    /// The cloud of the embedded engine that `preprocess ... OPTIONS` writes.
    fs::path preprocess(const std::string& name, const std::string& options) {
        const fs::path out = dir_ / name;
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr --samples 64K -o '" +
                                 out.string() + "' " + options);
        EXPECT_EQ(run.exitCode, 0) << run.output;
        output_ = run.output;
        return out;
    }

    test::TempDir dir_;
    std::string output_;
};

TEST_F(PreprocessCommand, WritesSetCodedVersionTwoByDefault) {
    const fs::path cloud = preprocess("default.mcpc", "");
    EXPECT_NE(output_.find("format       v2, set-coded at 1/4 voxel, chunks 4K..64K"),
              std::string::npos)
        << output_;
    const CloudHeader h = CloudReader(cloud).header();
    EXPECT_EQ(h.formatVersion, 2);
    EXPECT_EQ(h.chunkCoding, ChunkCoding::Set);
    EXPECT_EQ(h.precision, 0.25);
    EXPECT_EQ(h.chunkSchedule, (std::vector<uint32_t>{4096, 8192, 16384, 32768}));
    EXPECT_EQ(h.chunkSamples, 65536u);
    EXPECT_EQ(test::fileContents(cloud), test::fileContents(preprocess("v2.mcpc", "--format v2")));
}

TEST_F(PreprocessCommand, WritesVersionOneOnRequest) {
    const fs::path cloud = preprocess("v1.mcpc", "--format v1 --chunk 16K");
    const CloudHeader h = CloudReader(cloud).header();
    EXPECT_EQ(h.formatVersion, 1);
    EXPECT_EQ(h.chunkCoding, ChunkCoding::Plain);
    EXPECT_TRUE(h.chunkSchedule.empty());
    EXPECT_EQ(h.chunkSamples, 16384u);
    // 16-bit positions, 6 bytes a sample: more than twice the set-coded cloud.
    EXPECT_GT(fs::file_size(cloud), 6u * 65536u);
    EXPECT_GT(fs::file_size(cloud), 2 * fs::file_size(preprocess("v2.mcpc", "--chunk 16K")));
}

TEST_F(PreprocessCommand, RefusesTheOptionsOfVersionTwoBesideVersionOne) {
    for (const std::string option :
         {"--precision 1/8", "--for-size 64x64", "--chunk-schedule 4K..16K"}) {
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr -o '" +
                                 (dir_ / "x.mcpc").string() + "' --format v1 " + option);
        EXPECT_EQ(run.exitCode, 2) << option;
        EXPECT_NE(run.output.find("options of format v2"), std::string::npos) << run.output;
        EXPECT_FALSE(fs::exists(dir_ / "x.mcpc")) << option;
    }
    const test::ProgramRun help = test::runProgram(MCVR_SERVER_EXE, "preprocess --help");
    EXPECT_NE(help.output.find("(default v2)"), std::string::npos) << help.output;
}

// A small CT in Hounsfield units: air around a water cylinder with a bone
// core.
fs::path writeHounsfieldVolume(const fs::path& dir) {
    std::vector<double> hu;
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) {
                const double r = std::hypot(i - 7.5, j - 7.5);
                hu.push_back(r < 3 ? 1200.0 : r < 7 ? 0.0 + 10 * k : -1000.0);
            }
    const fs::path path = dir / "ct.nrrd";
    test::writeFile(path,
                    "NRRD0004\ntype: int16\ndimension: 3\nsizes: 16 16 8\nspacings: 1 1 2\n"
                    "endian: little\nencoding: raw\n\n" +
                        test::encodeSamples(hu, ScalarType::Int16));
    return path;
}

TEST_F(PreprocessCommand, ADensityMappingIsPartOfTheCloud) {
    const fs::path ct = writeHounsfieldVolume(dir_.path());
    const auto cloudOf = [&](const std::string& name, const std::string& options) {
        const fs::path out = dir_ / name;
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE,
            "preprocess '" + ct.string() + "' --samples 16K -o '" + out.string() + "' " + options);
        EXPECT_EQ(run.exitCode, 0) << run.output;
        output_ = run.output;
        return CloudReader(out).header();
    };
    const CloudHeader hu = cloudOf("hu.mcpc", "--density hu");
    EXPECT_NE(output_.find("format       v3, set-coded"), std::string::npos) << output_;
    EXPECT_EQ(hu.formatVersion, 3);
    EXPECT_EQ(hu.volume.density.transfer, DensityTransfer::Hounsfield);
    EXPECT_EQ(hu.volume.density.muWater, 0.022);
    const CloudHeader bone = cloudOf("bone.mcpc", "--window bone");
    EXPECT_EQ(bone.volume.density.label, "bone");
    EXPECT_EQ(bone.volumeHash, hu.volumeHash);  // the hash is of the values
    EXPECT_NE(bone.contentHash(), hu.contentHash());

    const test::ProgramRun info =
        test::runProgram(MCVR_SERVER_EXE, "info '" + (dir_ / "bone.mcpc").string() + "'");
    EXPECT_NE(info.output.find("density      window -500 .. 1300 (bone)"), std::string::npos)
        << info.output;
    const test::ProgramRun volume = test::runProgram(
        MCVR_SERVER_EXE, "info '" + ct.string() + "' --density hu --mu-water 0.02");
    EXPECT_NE(volume.output.find("density      hu: mu = 0.02/mm"), std::string::npos)
        << volume.output;
    EXPECT_NE(volume.output.find("values       -1000 .. 1200"), std::string::npos) << volume.output;
    EXPECT_NE(volume.output.find("range        0 .. 0.044"), std::string::npos) << volume.output;
}

TEST_F(PreprocessCommand, RefusesWhatADensityMappingCannotDo) {
    const fs::path ct = writeHounsfieldVolume(dir_.path());
    const auto refused = [&](const std::string& options, const std::string& why) {
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess '" + ct.string() + "' --samples 16K -o '" +
                                 (dir_ / "x.mcpc").string() + "' " + options);
        EXPECT_NE(run.exitCode, 0) << options;
        EXPECT_NE(run.output.find(why), std::string::npos) << options << ": " << run.output;
        EXPECT_FALSE(fs::exists(dir_ / "x.mcpc")) << options;
    };
    refused("", "--density hu");
    refused("--window bone --format v1", "format v1 cannot hold");
    refused("--window bone --density hu", "give one of");
    refused("--window 3000,4000", "maps every sample to 0");
    refused("--mu-water 0.02", "parameters of --density hu");
}

TEST_F(PreprocessCommand, WritesAResidualCloudThatInfoAndRenderRead) {
    const fs::path cloud = preprocess("r.mcpc", "--residual 4");
    EXPECT_NE(output_.find("residual     K = 4 (block means), D/F = 0.24"), std::string::npos)
        << output_;
    CloudReader reader(cloud);
    EXPECT_EQ(reader.header().formatVersion, 3);
    EXPECT_EQ(reader.header().residual->factor, 4);
    ASSERT_TRUE(reader.coarse().has_value());
    EXPECT_EQ(reader.coarse()->dims, (std::array<int64_t, 3>{65, 65, 33}));

    const test::ProgramRun info =
        test::runProgram(MCVR_SERVER_EXE, "info '" + cloud.string() + "'");
    EXPECT_EQ(info.exitCode, 0) << info.output;
    EXPECT_NE(info.output.find("coarse grid  65x65x33 knots, section "), std::string::npos)
        << info.output;
    const test::ProgramRun render = test::runProgram(
        MCVR_SERVER_EXE, "render '" + cloud.string() + "' --size 32x32 --samples auto -o '" +
                             (dir_ / "r.png").string() + "'");
    EXPECT_EQ(render.exitCode, 0) << render.output;
    EXPECT_TRUE(fs::exists(dir_ / "r.png"));
    const test::ProgramRun shaded =
        test::runProgram(MCVR_SERVER_EXE, "render '" + cloud.string() + "' --mode shaded -o '" +
                                              (dir_ / "s.png").string() + "'");
    EXPECT_NE(shaded.exitCode, 0);
    EXPECT_NE(shaded.output.find("X-ray images only"), std::string::npos) << shaded.output;
}

TEST_F(PreprocessCommand, ResidualAutoDrawsTheCandidateOfFewestBytes) {
    const fs::path cloud = preprocess("auto.mcpc", "--residual auto");
    EXPECT_NE(output_.find("auto         plain  D/F 1.000, 67108608 samples"), std::string::npos)
        << output_;
    EXPECT_NE(output_.find("K = 2  D/F 0.09"), std::string::npos) << output_;
    EXPECT_NE(output_.find("  <- chosen\n             K = 4"), std::string::npos) << output_;
    EXPECT_EQ(CloudReader(cloud).header().residual->factor, 2);
    // The plan it chose draws the cloud --residual 2 draws, byte for byte.
    EXPECT_EQ(test::fileContents(cloud),
              test::fileContents(preprocess("two.mcpc", "--residual 2")));
}

TEST_F(PreprocessCommand, ResidualAutoKeepsThePlainCloudOfIsolatedSpikes) {
    // A coarse fit only smears a spike: D > F for every K.
    std::string voxels(32 * 32 * 32, '\0');
    for (size_t k = 3; k < 32; k += 7)
        for (size_t j = 5; j < 32; j += 11)
            for (size_t i = 4; i < 32; i += 9) voxels[(k * 32 + j) * 32 + i] = char(200);
    const fs::path raw = dir_ / "spikes.raw";
    test::writeFile(raw, voxels);
    const std::string volume =
        "preprocess '" + raw.string() + "' --dims 32x32x32 --type uint8 --samples 64K ";
    const test::ProgramRun run = test::runProgram(
        MCVR_SERVER_EXE, volume + "--residual auto -o '" + (dir_ / "a.mcpc").string() + "'");
    ASSERT_EQ(run.exitCode, 0) << run.output;
    EXPECT_NE(run.output.find("auto         plain  D/F 1.000, 67108608 samples, "),
              std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("<- chosen\n             K = 2  D/F 1."), std::string::npos)
        << run.output;
    EXPECT_FALSE(CloudReader(dir_ / "a.mcpc").header().residual.has_value());
    const test::ProgramRun plain =
        test::runProgram(MCVR_SERVER_EXE, volume + "-o '" + (dir_ / "p.mcpc").string() + "'");
    ASSERT_EQ(plain.exitCode, 0) << plain.output;
    EXPECT_EQ(test::fileContents(dir_ / "a.mcpc"), test::fileContents(dir_ / "p.mcpc"));
}

// The bytes a sample auto compares with are those of a uniform density: the
// engine's denser ones, plain and residual, take less, and not much less.
TEST_F(PreprocessCommand, TheUniformBytesASampleBoundTheEnginesChunks) {
    for (const std::string option : {"", "--residual 2"}) {
        CloudReader reader(preprocess("b.mcpc", "--samples 1M " + option));
        const double bound = uniformSetBytesPerSample(reader.header());
        DecodedChunk chunk;
        uint64_t samples = 0, bytes = 0;
        while (reader.next(chunk))
            if (chunk.count == reader.header().chunkSamples) {
                samples += chunk.count;
                bytes += reader.lastChunkBytes();
            }
        ASSERT_GT(samples, 0u) << option;
        const double perSample = double(bytes) / double(samples);
        EXPECT_LT(perSample, bound) << option;
        EXPECT_GT(perSample, 0.75 * bound) << option;
    }
}

TEST_F(PreprocessCommand, ReadsADicomFolderWhoseAxesInfoPrints) {
    // A sagittal series: rows toward posterior, columns toward superior,
    // slices stacked toward the left.
    const fs::path folder = dir_ / "sagittal";
    fs::create_directories(folder);
    for (int k = 0; k < 4; ++k) {
        test::DicomSlice s;
        s.orientation = {0, 1, 0, 0, 0, 1};
        s.position = {1.25 * k, 0, 0};
        s.pixelRepresentation = 0;
        s.pixels = std::string(size_t(s.rows * s.columns * 2), '\3');
        writeDicomSlice(folder / (std::to_string(k) + ".dcm"), s, k);
    }
    const fs::path cloud = dir_ / "sagittal.mcpc";
    const test::ProgramRun run =
        test::runProgram(MCVR_SERVER_EXE, "preprocess '" + folder.string() + "' --samples 4K -o '" +
                                              cloud.string() + "'");
    ASSERT_EQ(run.exitCode, 0) << run.output;
    const CloudHeader h = CloudReader(cloud).header();
    EXPECT_EQ(h.formatVersion, 3);
    EXPECT_EQ(h.volume.spacing, glm::dvec3(0.5, 0.75, 1.25));
    for (const fs::path& path : {folder, cloud}) {
        const test::ProgramRun info =
            test::runProgram(MCVR_SERVER_EXE, "info '" + path.string() + "'");
        EXPECT_EQ(info.exitCode, 0) << info.output;
        EXPECT_NE(info.output.find("axes         i->P j->S k->L (patient LPS)"), std::string::npos)
            << info.output;
    }
    const test::ProgramRun v1 = test::runProgram(
        MCVR_SERVER_EXE, "preprocess '" + folder.string() + "' --samples 4K --format v1 -o '" +
                             (dir_ / "v1.mcpc").string() + "'");
    EXPECT_NE(v1.exitCode, 0);
    EXPECT_NE(v1.output.find("patient axes (i->P j->S k->L)"), std::string::npos) << v1.output;
}

TEST_F(PreprocessCommand, RefusesResidualCloudsItCannotDraw) {
    for (const std::string option :
         {"--residual 3", "--residual 2 --normals", "--residual 2 --kernel box"}) {
        const test::ProgramRun run = test::runProgram(
            MCVR_SERVER_EXE, "preprocess " MCVR_SOURCE_DIR "/data/engine.nhdr -o '" +
                                 (dir_ / "x.mcpc").string() + "' " + option);
        EXPECT_EQ(run.exitCode, 2) << option << ": " << run.output;
        EXPECT_FALSE(fs::exists(dir_ / "x.mcpc")) << option;
    }
}

// Whether a file of `dir` is a temporary one (OUT.tmp-XXXX).
bool holdsTemporary(const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    return false;
}

TEST(PreprocessInterrupted, LeavesNoTemporaryFileBehind) {
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
        test::TempDir dir;
        const test::Child child = test::startChild(
            MCVR_SERVER_EXE, {"preprocess", MCVR_SOURCE_DIR "/data/engine.nhdr", "--samples", "32M",
                              "-o", (dir / "out.mcpc").string()});
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
        while (!holdsTemporary(dir.path()) && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ASSERT_TRUE(holdsTemporary(dir.path())) << "no temporary file appeared";
        ::kill(child.pid, signal);
        EXPECT_EQ(test::waitExit(child.pid, std::chrono::seconds(30)), -1) << signal;
        std::fclose(child.err);
        EXPECT_TRUE(fs::is_empty(dir.path())) << "signal " << signal;
    }
}

}  // namespace
}  // namespace mcvr
