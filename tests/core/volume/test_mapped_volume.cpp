// Volumes opened with a density mapping: a CT in Hounsfield units read as
// densities slab by slab, its content hash of the values, and the refusals
// (negative values without a mapping, a mapping that leaves nothing).

#include <algorithm>

#include <gtest/gtest.h>

#include "core/util/error.h"
#include "core/volume/volume_hash.h"
#include "core/volume/volume_stats.h"
#include "core/volume_io/mapped_volume.h"
#include "core/volume_io/open_volume.h"
#include "volume_test_files.h"

namespace mcvr {
namespace {

using test::expectVolumeError;

constexpr int64_t kNx = 6, kNy = 5, kNz = 7;

// Air, water, soft tissue and bone in Hounsfield units.
std::vector<double> ctValues() {
    std::vector<double> v;
    for (int64_t k = 0; k < kNz; ++k)
        for (int64_t j = 0; j < kNy; ++j)
            for (int64_t i = 0; i < kNx; ++i)
                v.push_back(i == 0 ? -1024.0 : double((i * 131 + j * 57 + k * 29) % 1800) - 600.0);
    return v;
}

std::filesystem::path writeCt(const test::TempDir& dir, const std::vector<double>& values) {
    const auto path = dir / "ct.nrrd";
    test::writeFile(path, "NRRD0004\ntype: int16\ndimension: 3\nsizes: " + std::to_string(kNx) +
                              " " + std::to_string(kNy) + " " + std::to_string(kNz) +
                              "\nspacings: 0.5 0.5 1.25\nendian: little\nencoding: raw\n\n" +
                              test::encodeSamples(values, ScalarType::Int16));
    return path;
}

VolumeOpenOptions mapped(const DensityMapping& m) {
    VolumeOpenOptions o;
    o.density = m;
    return o;
}

DensityMapping hounsfield() {
    DensityMapping m;
    m.transfer = DensityTransfer::Hounsfield;
    return m;
}

TEST(MappedVolume, HounsfieldUnitsAreReadAsAttenuation) {
    test::TempDir dir;
    const std::vector<double> values = ctValues();
    const auto path = writeCt(dir, values);
    auto volume = openVolume(path, mapped(hounsfield()));
    EXPECT_EQ(volume->info().density, hounsfield());
    for (const int64_t slab : {int64_t(1), int64_t(3), kNz}) {
        const std::vector<float> densities = test::readSamples(*volume, slab);
        for (size_t i = 0; i < values.size(); ++i)
            ASSERT_EQ(densities[i], float(hounsfield().map(values[i]))) << "voxel " << i;
    }
}

TEST(MappedVolume, TheHashIsOfTheValuesWhateverTheMapping) {
    test::TempDir dir;
    const std::vector<double> values = ctValues();
    const auto path = writeCt(dir, values);
    auto hu = openVolume(path, mapped(hounsfield()));
    auto window = openVolume(path, mapped(parseWindow("bone", "--window")));
    InMemoryVolume plain(hu->info(), test::asFloats(values));
    const std::string expected = hashVolume(plain);
    EXPECT_EQ(hashVolume(*hu), expected);
    EXPECT_EQ(hashVolume(*window), expected);
    VolumeStats valueStats;
    const VolumeStats densities = scanVolume(*window, &valueStats);
    EXPECT_EQ(valueStats.min, -1024.0f);
    EXPECT_EQ(densities.min, 0.0f);
    EXPECT_LE(densities.max, 1.0f);
}

TEST(MappedVolume, NegativeValuesNeedAMapping) {
    test::TempDir dir;
    const auto path = writeCt(dir, ctValues());
    expectVolumeError([&] { test::readSamples(*openVolume(path), kNz); },
                      {"ct.nrrd", "(0, 0, 0)", "-1024", "--density hu", "--clamp-negative"});
}

TEST(MappedVolume, ARescaleAloneKeepsTheRuleForNegativeValues) {
    test::TempDir dir;
    std::vector<double> stored = ctValues();
    for (double& v : stored) v += 1024.0;  // unsigned storage, as scanners write it
    const auto path = writeCt(dir, stored);
    DensityMapping rescale;
    rescale.rescale = {1.0, -1024.0};
    expectVolumeError([&] { test::readSamples(*openVolume(path, mapped(rescale)), 2); },
                      {"ct.nrrd", "(0, 0, 0)", "-1024", "non-negative"});
    VolumeOpenOptions clamp = mapped(rescale);
    clamp.clampNegative = true;
    const std::vector<float> clamped = test::readSamples(*openVolume(path, clamp), 2);
    const std::vector<double> values = ctValues();
    for (size_t i = 0; i < values.size(); ++i)
        ASSERT_EQ(clamped[i], float(std::max(0.0, values[i])));
}

TEST(MappedVolume, AMappingThatLeavesNothingIsRefused) {
    test::TempDir dir;
    const std::vector<double> values = ctValues();
    const auto path = writeCt(dir, values);
    const int top = int(*std::max_element(values.begin(), values.end()));
    auto volume = openVolume(path, mapped(parseWindow("5000,6000", "--window")));
    expectVolumeError([&] { test::readSamples(*volume, 2); },
                      {"ct.nrrd", "window 5000 .. 6000", "maps every sample to 0",
                       "from -1024 to " + std::to_string(top)});
    // A pass that finds a density is not refused, however few it finds.
    const std::string last = std::to_string(top - 1) + "," + std::to_string(top);
    auto one = openVolume(path, mapped(parseWindow(last, "--window")));
    EXPECT_NO_THROW(test::readSamples(*one, 2));
}

TEST(MappedVolume, AnUnusableMappingIsAnArgumentError) {
    test::TempDir dir;
    const auto path = writeCt(dir, ctValues());
    DensityMapping bad;
    bad.transfer = DensityTransfer::Window;
    bad.low = 3;
    bad.high = 3;
    EXPECT_THROW(openVolume(path, mapped(bad)), ArgumentError);
}

}  // namespace
}  // namespace mcvr
