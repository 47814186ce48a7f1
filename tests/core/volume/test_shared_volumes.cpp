// The real CT volumes of the shared data folder (detached gzip NRRDs) read
// with the geometry and means their README gives.

#include <filesystem>

#include <gtest/gtest.h>

#include "core/volume/volume_hash.h"
#include "core/volume/volume_stats.h"
#include "core/volume_io/open_volume.h"

namespace mcvr {
namespace {

std::filesystem::path shared(const std::string& name) {
    return std::filesystem::path(MCVR_SHARED_DATA) / name;
}

#define REQUIRE_SHARED(name)                                                             \
    if (!std::filesystem::exists(shared(name)))                                          \
    GTEST_SKIP() << "shared volume " << shared(name) << " is missing (MCVR_SHARED_DATA " \
                 << MCVR_SHARED_DATA << ")"

TEST(SharedVolumes, Engine) {
    REQUIRE_SHARED("engine.nhdr");
    auto v = openVolume(shared("engine.nhdr"));
    EXPECT_EQ(v->info().dims, (std::array<int64_t, 3>{256, 256, 128}));
    EXPECT_EQ(v->info().type, ScalarType::UInt8);
    EXPECT_EQ(v->info().spacing, glm::dvec3(1, 1, 1));
    EXPECT_EQ(v->info().name, "engine");
    const VolumeStats s = scanVolume(*v);
    EXPECT_EQ(s.count, 256 * 256 * 128);
    EXPECT_NEAR(s.mean(), 22.349, 0.001);
    EXPECT_EQ(s.min, 0.0f);
    EXPECT_EQ(s.max, 255.0f);
    EXPECT_EQ(hashVolume(*v), hashVolume(*v));
}

TEST(SharedVolumes, CtHead) {
    REQUIRE_SHARED("cthead.nhdr");
    auto v = openVolume(shared("cthead.nhdr"));
    EXPECT_EQ(v->info().dims, (std::array<int64_t, 3>{256, 256, 113}));
    EXPECT_EQ(v->info().type, ScalarType::UInt16);
    EXPECT_EQ(v->info().spacing, glm::dvec3(1, 1, 2));
    const VolumeStats s = scanVolume(*v);
    EXPECT_NEAR(s.mean(), 379.542, 0.001);
    EXPECT_EQ(s.max, 3272.0f);
}

TEST(SharedVolumes, HeadSq) {
    REQUIRE_SHARED("headsq.nhdr");
    auto v = openVolume(shared("headsq.nhdr"));
    EXPECT_EQ(v->info().dims, (std::array<int64_t, 3>{64, 64, 93}));
    EXPECT_EQ(v->info().spacing, glm::dvec3(3.2, 3.2, 1.5));
    const VolumeStats s = scanVolume(*v);
    EXPECT_NEAR(s.mean(), 507.687, 0.001);
    EXPECT_EQ(s.max, 3926.0f);
}

}  // namespace
}  // namespace mcvr
