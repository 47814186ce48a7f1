// PointCloud storage: attributes sized by the registry, prefixes by resize().

#include <gtest/gtest.h>

#include <algorithm>

#include "core/cloud/point_cloud.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

TEST(PointCloud, AnXrayCloudHasNoAttributes) {
    const PointCloud cloud(test::makeHeader(100));
    EXPECT_EQ(cloud.attributeCount(), 0u);
    EXPECT_EQ(cloud.unorm16().size(), 300u);
    EXPECT_TRUE(cloud.float32().empty());
    EXPECT_FALSE(cloud.findAttribute("normal_oct16").has_value());
}

TEST(PointCloud, AttributesAreSizedByTheRegistry) {
    const PointCloud cloud(
        test::makeHeader(100, 10, PositionEncoding::Float32, {"gradmag_f16", "normal_oct32"}));
    ASSERT_EQ(cloud.attributeCount(), 2u);
    EXPECT_EQ(cloud.attributeStride(0), 2);
    EXPECT_EQ(cloud.attributeStride(1), 4);
    EXPECT_EQ(cloud.attribute(0).size(), 200u);
    EXPECT_EQ(cloud.attribute(1).size(), 400u);
    EXPECT_EQ(cloud.findAttribute("normal_oct32"), 1u);
    EXPECT_EQ(cloud.float32().size(), 300u);
    EXPECT_TRUE(cloud.unorm16().empty());
    EXPECT_THROW(PointCloud(test::makeHeader(1, 10, PositionEncoding::UNorm16, {"curvature"})),
                 CloudError);
}

TEST(PointCloud, ResizeKeepsThePrefix) {
    PointCloud cloud = test::makeCloud(30, 10, PositionEncoding::UNorm16, {"normal_oct16"});
    const PointCloud original = cloud;
    cloud.resize(12);
    EXPECT_EQ(cloud.size(), 12u);
    EXPECT_EQ(cloud.header().sampleCount, 12u);
    EXPECT_EQ(cloud.positions().count, 12u);
    EXPECT_TRUE(
        std::equal(cloud.unorm16().begin(), cloud.unorm16().end(), original.unorm16().begin()));
    EXPECT_TRUE(std::equal(cloud.attribute(0).begin(), cloud.attribute(0).end(),
                           original.attribute(0).begin()));
    cloud.reserve(40);
    cloud.resize(40);
    EXPECT_EQ(cloud.attribute(0).size(), 80u);
    EXPECT_EQ(cloud.unorm16()[3 * 39], 0);
}

TEST(PointCloud, SetQuantizesOverTheFrame) {
    PointCloud cloud(test::makeHeader(2));
    const PositionFrame& f = cloud.header().frame;
    cloud.set(0, f.lo);
    cloud.set(1, f.hi + 5.0);  // clamped
    EXPECT_EQ(cloud.unorm16()[0], 0);
    EXPECT_EQ(cloud.unorm16()[5], 65535);
}

}  // namespace
}  // namespace mcvr
