// Patient (LPS) axes: read from DICOM, NIfTI and NRRD files, part of a
// cloud's identity, and turned by the camera so that the same anatomy
// gives the same image whatever order the file stores it in.

#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/cloud/cloud_header.h"
#include "core/reference/axis_projection.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "core/volume_io/metaimage_reader.h"
#include "core/volume_io/nrrd_reader.h"
#include "core/volume_io/open_volume.h"
#include "core/volume_io/patient_axes.h"
#include "tests/core/volume/dicom_test_slice.h"
#include "tests/core/volume/nifti_test_file.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

// A small CT in Hounsfield units: air around a water ball holding a bone
// rod off its centre, so that flips and swaps of the axes show.
constexpr int kNx = 16, kNy = 12, kNz = 8;
constexpr double kSx = 0.5, kSy = 0.75, kSz = 2.0;

int hu(int i, int j, int k) {
    const double x = (i - 7.5) / 7.0, y = (j - 5.5) / 5.0, z = (k - 3.5) / 3.5;
    if (x * x + y * y + z * z > 1.0) return -1000;
    return (i > 9 && j < 5) ? 1200 : (i + j + k) % 7 - 3;
}

std::string storedBytes(int offset, bool asUnsigned) {
    std::string bytes;
    for (int k = 0; k < kNz; ++k)
        for (int j = 0; j < kNy; ++j)
            for (int i = 0; i < kNx; ++i) {
                const int v = hu(i, j, k) + offset;
                if (asUnsigned)
                    test::appendValue(bytes, uint16_t(v), false);
                else
                    test::appendValue(bytes, int16_t(v), false);
            }
    return bytes;
}

std::filesystem::path writeNrrd(const test::TempDir& dir, const std::string& name,
                                const std::string& space, const std::string& directions,
                                const std::string& samples, const std::string& sizes) {
    const auto path = dir / (name + ".nrrd");
    test::writeFile(path, "NRRD0005\ntype: int16\ndimension: 3\nsizes: " + sizes +
                              "\nspace: " + space + "\nspace directions: " + directions +
                              "\nendian: little\nencoding: raw\n\n" + samples);
    return path;
}

std::filesystem::path writeDicom(const test::TempDir& dir) {
    const auto folder = dir / "ct_series";
    std::filesystem::create_directories(folder);
    const std::string all = storedBytes(1024, true);
    const size_t slice = size_t(kNx) * kNy * 2;
    for (int k = 0; k < kNz; ++k) {
        test::DicomSlice s;
        s.columns = kNx;
        s.rows = kNy;
        s.pixelRepresentation = 0;
        s.pixelSpacing = {kSy, kSx};
        s.position = {-4.0, 7.0, 30.0 + k * kSz};
        s.intercept = -1024;
        s.pixels = all.substr(size_t(k) * slice, slice);
        writeDicomSlice(folder / ("slice" + std::to_string((k * 5) % kNz) + ".dcm"), s, k);
    }
    return folder;
}

std::filesystem::path writeNifti(const test::TempDir& dir) {
    test::NiftiFile f;
    f.datatype = 512;  // uint16
    f.dim = {3, kNx, kNy, kNz};
    f.pixdim = {1, kSx, kSy, kSz};
    f.sclSlope = 1;
    f.sclInter = -1024;
    f.sformCode = 1;  // RAS: x toward the right is -L
    f.srow = {-kSx, 0, 0, 0, 0, -kSy, 0, 0, 0, 0, kSz, 0};
    return f.write(dir, "ct.nii.gz", storedBytes(1024, true));
}

PointCloud huCloud(const std::filesystem::path& path) {
    VolumeOpenOptions open;
    open.density.transfer = DensityTransfer::Hounsfield;
    auto source = openVolume(path, open);
    PreprocessOptions o;
    o.samples = 50000;
    return preprocess(*source, o);
}

std::vector<uint32_t> image(const PointCloud& cloud, const ViewParams& view) {
    const Camera camera(cloud.header().volume, view, {24, 24});
    Accumulator a(camera.size());
    a.add(cloud.header(), cloud.positions(), camera);
    return {a.counts().begin(), a.counts().end()};
}

TEST(PatientAxes, DicomNiftiAndNrrdOfOneVolumeGiveOneCloudAndImage) {
    test::TempDir dir;
    const std::string nrrdSizes =
        std::to_string(kNx) + " " + std::to_string(kNy) + " " + std::to_string(kNz);
    const auto lps = writeNrrd(dir, "ct_lps", "left-posterior-superior",
                               "(0.5,0,0) (0,0.75,0) (0,0,2)", storedBytes(0, false), nrrdSizes);
    const auto ras = writeNrrd(dir, "ct_ras", "right-anterior-superior",
                               "(-0.5,0,0) (0,-0.75,0) (0,0,2)", storedBytes(0, false), nrrdSizes);
    const PointCloud reference = huCloud(lps);
    ViewParams oblique;
    oblique.azimuthDeg = 30;
    oblique.elevationDeg = 20;
    for (const auto& path : {writeDicom(dir), writeNifti(dir), ras}) {
        SCOPED_TRACE(path.string());
        const PointCloud cloud = huCloud(path);
        EXPECT_TRUE(isIndexAligned(cloud.header().volume.axes));
        EXPECT_EQ(cloud.header().volume.spacing, glm::dvec3(kSx, kSy, kSz));
        EXPECT_EQ(cloud.header().volumeHash, reference.header().volumeHash);
        EXPECT_EQ(cloud.header().contentHash(), reference.header().contentHash());
        for (const ViewParams& v : {ViewParams{}, oblique})
            EXPECT_EQ(image(cloud, v), image(reference, v));
    }
}

// The same anatomy stored with i flipped and i, j swapped: its exact axis
// images are those of the plain volume wherever the camera looks.
TEST(PatientAxes, AFlippedAndSwappedVolumeGivesTheSameImages) {
    std::vector<float> plain, turned;
    for (int k = 0; k < kNz; ++k)
        for (int j = 0; j < kNy; ++j)
            for (int i = 0; i < kNx; ++i) plain.push_back(float(hu(i, j, k) + 1000));
    // turned(i', j', k) = plain(kNx - 1 - j', i', k): i' runs along +P, j' toward R.
    for (int k = 0; k < kNz; ++k)
        for (int jt = 0; jt < kNx; ++jt)
            for (int it = 0; it < kNy; ++it)
                turned.push_back(plain[size_t((k * kNy + it) * kNx + (kNx - 1 - jt))]);
    VolumeInfo a;
    a.dims = {kNx, kNy, kNz};
    a.spacing = {kSx, kSy, kSz};
    VolumeInfo b = a;
    b.dims = {kNy, kNx, kNz};
    b.spacing = {kSy, kSx, kSz};
    b.axes = patientAxes({glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1)}, "test");
    EXPECT_EQ(describeAxes(b.axes), "i->P j->R k->S");
    const InMemoryVolume va(a, plain), vb(b, turned);
    for (const double azimuth : {0.0, 90.0, 180.0, 270.0})
        for (const double elevation : {0.0, 90.0}) {
            SCOPED_TRACE(std::to_string(azimuth) + " " + std::to_string(elevation));
            ViewParams v;
            v.azimuthDeg = azimuth;
            v.elevationDeg = elevation;
            const auto ia = exactAxisImage(va, KernelType::Tent, Camera(a, v, {20, 20}));
            const auto ib = exactAxisImage(vb, KernelType::Tent, Camera(b, v, {20, 20}));
            ASSERT_EQ(ia.size(), ib.size());
            for (size_t p = 0; p < ia.size(); ++p) EXPECT_NEAR(ia[p], ib[p], 1e-12);
        }
}

TEST(PatientAxes, AreInTheCloudHeaderAndItsIdentity) {
    CloudHeader h;
    h.volume.dims = {4, 5, 6};
    h.volume.name = "v";
    h.volumeHash = "abc";
    h.sampleCount = 10;
    h.frame.hi = glm::dvec3(3.0);
    const std::string plainId = h.contentHash();
    h.volume.axes =
        patientAxes({glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0)}, "test");
    EXPECT_EQ(requiredFormatVersion(h), 3);
    h.formatVersion = 3;
    const nlohmann::json j = h;
    EXPECT_EQ(j["volume"]["axes"].dump(), "[[-1.0,0.0,0.0],[0.0,0.0,1.0],[0.0,1.0,0.0]]");
    const CloudHeader back = j.get<CloudHeader>();
    EXPECT_EQ(back.volume.axes, h.volume.axes);
    EXPECT_EQ(back.contentHash(), h.contentHash());
    EXPECT_NE(h.contentHash(), plainId);
    nlohmann::json sheared = j;
    sheared["volume"]["axes"][1] = {0.6, 0.0, 0.8};
    EXPECT_THROW(sheared.get<CloudHeader>(), CloudError);
    nlohmann::json early = j;
    early["formatVersion"] = 2;
    try {
        early.get<CloudHeader>();
        ADD_FAILURE() << "axes in a version-2 header were accepted";
    } catch (const CloudError& e) {
        EXPECT_NE(std::string(e.what()).find("volume.axes"), std::string::npos) << e.what();
    }
}

TEST(PatientAxes, NrrdSpaceDirectionsInAPatientSpace) {
    const auto axesOf = [](const std::string& fields) {
        std::istringstream in(
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 3 4\n"
            "encoding: raw\ndata file: x.raw\n" +
            fields);
        return parseNrrdHeader(in, "dir/test.nhdr").info.axes;
    };
    EXPECT_EQ(describeAxes(axesOf("space: RAS\nspace directions: (0.5,0,0) (0,0.25,0) (0,0,2)\n")),
              "i->R j->A k->S");
    EXPECT_EQ(describeAxes(axesOf("space: left-anterior-superior\nspace directions: (0,0,-3) "
                                  "(1,0,0) (0,2,0)\n")),
              "i->I j->L k->A");
    // No patient space: the index-aligned world, as before.
    EXPECT_TRUE(isIndexAligned(axesOf("space directions: (0,3,4) (-2,0,0) (0,0,1.5)\n")));
    test::expectVolumeError(
        [&] { axesOf("space: LPS\nspace directions: (0,3,4) (-2,0,0) (0,0,1.5)\n"); },
        {"dir/test.nhdr", "space directions", "not perpendicular"});
}

TEST(PatientAxes, MetaImageTransformMatrixRowsAreTheLpsAxes) {
    const auto axesOf = [](const std::string& fields, const std::string& dims = "3") {
        std::istringstream in("ObjectType = Image\nNDims = " + dims + "\nDimSize = 2 3" +
                              (dims == "3" ? " 4" : "") + "\nElementType = MET_UCHAR\n" + fields +
                              "ElementDataFile = x.raw\n");
        return parseMetaImageHeader(in, "dir/test.mhd").info.axes;
    };
    EXPECT_TRUE(isIndexAligned(axesOf("")));
    EXPECT_TRUE(isIndexAligned(axesOf("TransformMatrix = 1 0 0 0 1 0 0 0 1\n")));
    // AnatomicalOrientation names the axes but does not set them.
    EXPECT_TRUE(isIndexAligned(axesOf("AnatomicalOrientation = RAI\n")));
    EXPECT_EQ(describeAxes(axesOf("TransformMatrix = -1 0 0 0 -1 0 0 0 1\n"
                                  "AnatomicalOrientation = LPI\n")),
              "i->R j->A k->S");
    EXPECT_EQ(describeAxes(axesOf("Rotation = 0 0 -1 1 0 0 0 -1 0\n")), "i->I j->L k->A");
    EXPECT_EQ(describeAxes(axesOf("Orientation = 0 1 0 -1 0 0 0 0 1\n")), "i->P j->R k->S");
    const double c = std::sqrt(0.5);
    const glm::dmat3 oblique =
        axesOf("TransformMatrix = " + std::to_string(c) + " " + std::to_string(c) + " 0 " +
               std::to_string(-c) + " " + std::to_string(c) + " 0 0 0 1\n");
    EXPECT_NEAR(oblique[0].y, c, 1e-6);
    EXPECT_NEAR(oblique[1].x, -c, 1e-6);
    // A 2-D image's matrix is of its plane alone: the slice keeps the index axes.
    EXPECT_TRUE(isIndexAligned(axesOf("TransformMatrix = 0 1 1 0\n", "2")));
    test::expectVolumeError([&] { axesOf("TransformMatrix = 1 0 0 0.6 0.8 0 0 0 1\n"); },
                            {"dir/test.mhd", "TransformMatrix", "not perpendicular"});
    test::expectVolumeError([&] { axesOf("TransformMatrix = 1 0 0 0 1 0 0 0\n"); },
                            {"dir/test.mhd", "TransformMatrix"});
}

TEST(PatientAxes, AMetaImageFileKeepsItsAxesInItsCloud) {
    test::TempDir dir;
    const auto path = dir / "ct.mha";
    test::writeFile(path, "ObjectType = Image\nNDims = 3\nDimSize = " + std::to_string(kNx) + " " +
                              std::to_string(kNy) + " " + std::to_string(kNz) +
                              "\nElementSpacing = 0.5 0.75 2\nElementType = MET_SHORT\n"
                              "TransformMatrix = -1 0 0 0 0 1 0 1 0\nElementDataFile = LOCAL\n" +
                              storedBytes(0, false));
    const PointCloud cloud = huCloud(path);
    EXPECT_EQ(describeAxes(cloud.header().volume.axes), "i->R j->S k->P");
    EXPECT_EQ(cloud.header().volume.spacing, glm::dvec3(kSx, kSy, kSz));
}

TEST(PatientAxes, NiftiQformAndObliqueSform) {
    test::TempDir dir;
    test::NiftiFile f;
    f.qformCode = 1;
    f.quatern = {0, 0, 1};  // 180 degrees about z: RAS -x, -y, z, which is LPS
    const auto samples = test::encodeSamples(test::patternValues(5, 4, 6), ScalarType::Int16);
    EXPECT_TRUE(isIndexAligned(openVolume(f.write(dir, "q.nii", samples))->info().axes));
    f.qformCode = 0;
    f.sformCode = 2;
    const double c = std::sqrt(0.5);
    f.srow = {c, -c, 0, 0, c, c, 0, 0, 0, 0, 2, 0};
    const VolumeInfo info = openVolume(f.write(dir, "o.nii", samples))->info();
    EXPECT_EQ(describeAxes(info.axes).substr(0, 2), "i(");
    EXPECT_NEAR(info.axes[0].x, -c, 1e-6);
    f.srow = {1, 0.5, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    test::expectVolumeError([&] { openVolume(f.write(dir, "s.nii", samples)); },
                            {"s.nii", "sform", "not perpendicular"});
}

}  // namespace
}  // namespace mcvr
