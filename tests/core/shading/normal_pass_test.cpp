// The normal attribute pass: on a Gaussian sphere phantom with a known
// analytic gradient the stored normals point along the analytic normal
// (the angular error is printed), for every kernel and with anisotropic
// voxels; the result does not depend on slab or batch sizes; flat regions
// get the "no normal" code; a volume other than the cloud's is refused.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/sampling/preprocess.h"
#include "core/shading/normal_pass.h"
#include "core/util/error.h"
#include "tests/core/shading/shading_test_util.h"
#include "tests/support/test_volumes.h"

namespace mcvr {
namespace {

constexpr double kSigma = 5.0;  // millimetres

/// exp(-r^2 / 2 sigma^2) about the box centre, 40 x 40 x 40 mm in
/// anisotropic voxels; its normal -grad f / |grad f| is x / |x|.
std::unique_ptr<InMemoryVolume> gaussianSphere() {
    const glm::dvec3 spacing(1.0, 0.8, 1.25);
    const int64_t nx = 40, ny = 50, nz = 32;
    VolumeInfo info;
    info.dims = {nx, ny, nz};
    info.spacing = spacing;
    return test::makeVolume(
        nx, ny, nz,
        [&](int64_t i, int64_t j, int64_t k) {
            const glm::dvec3 x = info.indexToWorld(glm::dvec3(double(i), double(j), double(k)));
            return float(std::exp(-glm::dot(x, x) / (2 * kSigma * kSigma)));
        },
        spacing);
}

PointCloud draw(InMemoryVolume& volume, KernelType kernel, uint64_t samples,
                PositionEncoding positions = PositionEncoding::UNorm16) {
    PreprocessOptions o;
    o.kernel = kernel;
    o.samples = samples;
    o.positions = positions;
    o.chunkSamples = 4096;
    return preprocess(volume, o);
}

struct AngularError {
    double mean = 0.0, p99 = 0.0;
};

/// The angle between each stored normal and the analytic one at the point
/// the kernel reconstructs from: the sample itself, or for the box kernel
/// (whose gradient is constant over a voxel) the centre of its voxel.
AngularError errorAgainstAnalytic(const PointCloud& cloud) {
    std::vector<double> errors;
    const bool box = cloud.header().kernel == KernelType::Box;
    for (uint64_t k = 0; k < cloud.size(); ++k) {
        glm::dvec3 u = test::positionOf(cloud, k);
        if (box) u = glm::floor(u + 0.5);
        const glm::dvec3 x = cloud.header().volume.indexToWorld(u);
        const auto n = decodeOct16(test::normalCodeOf(cloud, k));
        if (glm::length(x) < 1e-9) continue;
        EXPECT_TRUE(n.has_value()) << "sample " << k << " has no normal";
        if (!n) continue;
        const double c = std::clamp(glm::dot(*n, glm::normalize(x)), -1.0, 1.0);
        errors.push_back(std::acos(c) * 180.0 / std::numbers::pi);
    }
    std::sort(errors.begin(), errors.end());
    AngularError e;
    for (double v : errors) e.mean += v / double(errors.size());
    e.p99 = errors[errors.size() * 99 / 100];
    return e;
}

TEST(NormalPass, SphereNormalsFollowTheAnalyticNormal) {
    auto volume = gaussianSphere();
    // Measured on this phantom (degrees, mean / 99th percentile): tent 0.50 /
    // 1.19, box 0.4 / 1.1, B-spline 0.55 / 1.21. The error is the encoding's
    // (0.31 mean) plus the tilt of central differences and of interpolating
    // them, O(h^2 / sigma^2), larger along the 1.25 mm axis.
    struct Case {
        KernelType kernel;
        double meanBound, p99Bound;
    };
    for (const Case& c : {Case{KernelType::Tent, 0.6, 1.5}, Case{KernelType::Box, 0.6, 1.5},
                          Case{KernelType::BSpline, 0.65, 1.5}}) {
        PointCloud cloud = draw(*volume, c.kernel, 200000);
        addNormals(cloud, *volume);
        const AngularError e = errorAgainstAnalytic(cloud);
        std::printf(
            "%s kernel: angular error of stored normals: mean %.3f, 99th percentile %.3f "
            "degrees\n",
            kernelName(c.kernel).c_str(), e.mean, e.p99);
        EXPECT_LT(e.mean, c.meanBound) << kernelName(c.kernel);
        EXPECT_LT(e.p99, c.p99Bound) << kernelName(c.kernel);
    }
}

TEST(NormalPass, IndependentOfSlabAndBatchSizes) {
    auto volume = gaussianSphere();
    PointCloud reference = draw(*volume, KernelType::Tent, 50000);
    addNormals(reference, *volume);
    const auto expected = reference.attribute(*reference.findAttribute(kNormalAttribute));
    for (auto [slabBytes, batch] : {std::pair<size_t, uint64_t>{1, 0xFFFFFFFFu},
                                    {size_t(200) << 10, 7000},
                                    {size_t(1) << 30, 1000}}) {
        PointCloud cloud = draw(*volume, KernelType::Tent, 50000);
        NormalPassOptions o;
        o.slabBytes = slabBytes;
        o.batchSamples = batch;
        double last = 0.0;
        o.progress = [&](double f) {
            EXPECT_GE(f, last);
            last = f;
        };
        addNormals(cloud, *volume, o);
        EXPECT_NEAR(last, 1.0, 1e-12);
        const auto got = cloud.attribute(*cloud.findAttribute(kNormalAttribute));
        ASSERT_TRUE(std::equal(got.begin(), got.end(), expected.begin(), expected.end()))
            << "slab bytes " << slabBytes << ", batch " << o.batchSamples;
    }
}

TEST(NormalPass, FloatPositionsGiveTheSameNormalsUpToRounding) {
    auto volume = gaussianSphere();
    PointCloud a = draw(*volume, KernelType::Tent, 20000, PositionEncoding::UNorm16);
    PointCloud b = draw(*volume, KernelType::Tent, 20000, PositionEncoding::Float32);
    addNormals(a, *volume);
    addNormals(b, *volume);
    for (uint64_t k = 0; k < a.size(); ++k) {
        const auto na = decodeOct16(test::normalCodeOf(a, k));
        const auto nb = decodeOct16(test::normalCodeOf(b, k));
        ASSERT_TRUE(na && nb);
        EXPECT_GT(glm::dot(*na, *nb), std::cos(2.0 * std::numbers::pi / 180.0)) << k;
    }
}

TEST(NormalPass, FlatRegionsHaveNoNormalAndFacesPointOutward) {
    auto cube = test::makeVolume(12, 12, 12, [](int64_t, int64_t, int64_t) { return 1.0f; });
    PointCloud cloud = draw(*cube, KernelType::Tent, 40000);
    addNormals(cloud, *cube);
    int flat = 0, face = 0;
    for (uint64_t k = 0; k < cloud.size(); ++k) {
        const glm::dvec3 u = test::positionOf(cloud, k);
        const uint16_t code = test::normalCodeOf(cloud, k);
        // Tent taps at 1 .. 10 on every axis see only zero central differences.
        if (glm::all(glm::greaterThanEqual(u, glm::dvec3(1.0))) &&
            glm::all(glm::lessThanEqual(u, glm::dvec3(10.0)))) {
            EXPECT_EQ(code, kNoNormal) << k;
            ++flat;
        } else if (u.x < 0.0 && u.y > 1.0 && u.y < 10.0 && u.z > 1.0 && u.z < 10.0) {
            const auto n = decodeOct16(code);
            ASSERT_TRUE(n);
            EXPECT_GT(glm::dot(*n, glm::dvec3(-1.0, 0.0, 0.0)), 0.9999) << k;
            ++face;
        }
    }
    EXPECT_GT(flat, 15000);  // (9/12)^3 of the mass
    EXPECT_GT(face, 500);
}

TEST(NormalPass, RefusesAnotherVolume) {
    auto volume = gaussianSphere();
    PointCloud cloud = draw(*volume, KernelType::Tent, 1000);
    auto smaller = test::makeLumpyVolume(40, 50, 31);
    EXPECT_THROW(addNormals(cloud, *smaller), ArgumentError);
    auto other = test::makeVolume(
        40, 50, 32, [](int64_t i, int64_t, int64_t) { return float(i + 1); },
        glm::dvec3(1.0, 0.8, 1.25));
    try {
        addNormals(cloud, *other);
        FAIL() << "a volume with other samples was accepted";
    } catch (const ArgumentError& e) {
        EXPECT_NE(std::string(e.what()).find("hash"), std::string::npos) << e.what();
    }
}

TEST(NormalPass, NormalsSurviveTheCloudFile) {
    auto volume = gaussianSphere();
    PointCloud cloud = draw(*volume, KernelType::Tent, 10000);
    addNormals(cloud, *volume);
    EXPECT_EQ(cloud.header().attributes, std::vector<std::string>{kNormalAttribute});
    std::stringstream file;
    writeCloud(file, cloud);
    const PointCloud back = readCloud(file);
    const std::span<const uint8_t> a = cloud.attribute(0);
    const std::span<const uint8_t> b = back.attribute(*back.findAttribute(kNormalAttribute));
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end()));
    EXPECT_EQ(back.header().contentHash(), cloud.header().contentHash());
    // Running the pass again rewrites the attribute in place.
    addNormals(cloud, *volume);
    EXPECT_EQ(cloud.attributeCount(), 1u);
}

}  // namespace
}  // namespace mcvr
