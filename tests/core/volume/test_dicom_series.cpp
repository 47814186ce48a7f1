// The DICOM series reader: slices put in order along their normal, the
// spacing from their positions, the rescale and the patient axes from their
// tags, slab by slab; and every bad series refused with a message that names
// the files and the remedy.

#include <functional>
#include <tuple>

#include <gtest/gtest.h>

#include "core/volume_io/dicom_series.h"
#include "core/volume_io/dicom_volume.h"
#include "core/volume_io/open_volume.h"
#include "core/volume_io/patient_axes.h"
#include "tests/core/volume/dicom_test_slice.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

using test::DicomSlice;

constexpr int kSlices = 6;
constexpr double kGap = 2.0;

// The stored value of sample (i, j) of slice k: distinct, some negative.
int storedValue(int i, int j, int k) {
    return (k * 20 + j * 5 + i) * 7 - 300;
}

std::string slicePixels(const DicomSlice& s, int k) {
    std::string bytes;
    for (int j = 0; j < s.rows; ++j)
        for (int i = 0; i < s.columns; ++i) {
            const int v = s.pixelRepresentation ? storedValue(i, j, k) : storedValue(i, j, k) + 300;
            if (s.bitsAllocated == 8)
                bytes.push_back(char(uint8_t(v & 0xff)));
            else
                test::appendValue(bytes, uint16_t(v), false);
        }
    return bytes;
}

// Writes slices k = 0 .. n-1 at z = k * kGap, in reverse order of their
// file names so that the reader has to sort them; `change` edits slice k.
void writeSeries(const test::TempDir& dir, int n,
                 const std::function<void(int, DicomSlice&)>& change = {}) {
    for (int k = 0; k < n; ++k) {
        DicomSlice s;
        s.position.z = k * kGap;
        if (change) change(k, s);
        if (s.pixels.empty()) s.pixels = slicePixels(s, k);
        writeDicomSlice(dir / ("IM" + std::to_string(100 - k) + ".dcm"), s, k);
    }
}

std::vector<float> expectedValues(const DicomSlice& s, int n, const Rescale& rescale) {
    std::vector<float> v;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < s.rows; ++j)
            for (int i = 0; i < s.columns; ++i) {
                const int stored =
                    s.pixelRepresentation ? storedValue(i, j, k) : storedValue(i, j, k) + 300;
                const int wrapped =
                    s.bitsAllocated == 8
                        ? (s.pixelRepresentation ? int(int8_t(stored & 0xff)) : stored & 0xff)
                        : stored;
                v.push_back(float(rescale.apply(wrapped)));
            }
    return v;
}

TEST(DicomSeries, SortsSlicesAlongTheNormalAndReadsThemSlabBySlab) {
    test::TempDir dir;
    writeSeries(dir, kSlices, [](int, DicomSlice& s) {
        s.slope = 2;
        s.intercept = -1024;
    });
    test::writeFile(dir / "README.txt", "not a slice");
    auto volume = openDicomSeries(dir.path(), NegativeSamples::Keep);
    const VolumeInfo& info = volume->info();
    EXPECT_EQ(info.dims, (std::array<int64_t, 3>{5, 4, kSlices}));
    EXPECT_EQ(info.spacing, glm::dvec3(0.5, 0.75, kGap));
    EXPECT_EQ(info.type, ScalarType::Int16);
    EXPECT_EQ(info.rescale, (Rescale{2, -1024}));
    EXPECT_TRUE(isIndexAligned(info.axes));
    EXPECT_EQ(info.name, dir.path().filename().string());
    const std::vector<float> expected = expectedValues(DicomSlice{}, kSlices, {2, -1024});
    for (const int64_t slab : {1, 4, kSlices})
        EXPECT_EQ(test::readSamples(*volume, slab), expected);
}

TEST(DicomSeries, ReadsUnsignedAndEightBitSamples) {
    for (const auto& [bits, sign, type] :
         {std::tuple{16, 0, ScalarType::UInt16}, std::tuple{8, 0, ScalarType::UInt8},
          std::tuple{8, 1, ScalarType::Int8}}) {
        SCOPED_TRACE(scalarName(type));
        test::TempDir dir;
        writeSeries(dir, 3, [&](int, DicomSlice& s) {
            s.bitsAllocated = bits;
            s.pixelRepresentation = sign;
        });
        auto volume = openDicomSeries(dir.path(), NegativeSamples::Keep);
        EXPECT_EQ(volume->info().type, type);
        DicomSlice like;
        like.bitsAllocated = bits;
        like.pixelRepresentation = sign;
        EXPECT_EQ(test::readSamples(*volume, 2), expectedValues(like, 3, {}));
    }
}

TEST(DicomSeries, DecodesCompressedSlicesAsTheUncompressedOnes) {
    test::TempDir plain, packed;
    writeSeries(plain, 3);
    writeSeries(packed, 3);
    const gdcm::TransferSyntax::TSType syntaxes[] = {gdcm::TransferSyntax::RLELossless,
                                                     gdcm::TransferSyntax::JPEGLSLossless,
                                                     gdcm::TransferSyntax::JPEGLosslessProcess14_1};
    for (int k = 0; k < 3; ++k)
        test::recompressDicomSlice(packed / ("IM" + std::to_string(100 - k) + ".dcm"), syntaxes[k]);
    auto a = openDicomSeries(plain.path(), NegativeSamples::Keep);
    auto b = openDicomSeries(packed.path(), NegativeSamples::Keep);
    EXPECT_EQ(test::readSamples(*b, 1), test::readSamples(*a, 3));
}

TEST(DicomSeries, TakesTheAxesFromImageOrientationAndPosition) {
    // Rows run toward the patient's posterior, columns toward superior: a
    // sagittal series, stacked toward the left.
    test::TempDir dir;
    writeSeries(dir, 3, [](int k, DicomSlice& s) {
        s.orientation = {0, 1, 0, 0, 0, 1};
        s.position = {k * kGap, 0, 0};
    });
    auto volume = openDicomSeries(dir.path(), NegativeSamples::Keep);
    EXPECT_EQ(describeAxes(volume->info().axes), "i->P j->S k->L");
    EXPECT_EQ(volume->info().spacing.z, kGap);
}

// Expects the series `change` makes to be refused with all of `parts`.
void refused(int n, const std::function<void(int, DicomSlice&)>& change,
             std::initializer_list<std::string> parts) {
    test::TempDir dir;
    writeSeries(dir, n, change);
    test::expectVolumeError(
        [&] {
            auto v = openDicomSeries(dir.path(), NegativeSamples::Keep);
            test::readSamples(*v, 2);
        },
        parts);
}

TEST(DicomSeries, RefusesUnevenMissingAndDuplicatedSlices) {
    refused(kSlices, [](int k, DicomSlice& s) { s.position.z = k * kGap + (k >= 3 ? 0.5 : 0.0); },
            {"uneven spacing", "IM98.dcm and IM97.dcm", "2.5 mm", "2 mm"});
    refused(kSlices, [](int k, DicomSlice& s) { s.position.z = k * kGap + (k >= 3 ? kGap : 0.0); },
            {"missing slices", "IM98.dcm and IM97.dcm", "4 mm", "1 slices missing"});
    refused(kSlices, [](int k, DicomSlice& s) { s.position.z = (k == 4 ? 3 : k) * kGap; },
            {"same position", "duplicated", "IM97.dcm", "IM96.dcm"});
}

TEST(DicomSeries, RefusesTwoSeriesInOneFolderNamingBoth) {
    refused(4, [](int k, DicomSlice& s) { s.series += k % 2 ? ".2" : ".3"; },
            {"2 series", "1.2.826.0.1.3680043.9.7777.1.2", "1.2.826.0.1.3680043.9.7777.1.3",
             "Which one", "folder of their own"});
}

TEST(DicomSeries, RefusesMultiFrameColourAndUnlikeSlices) {
    refused(3, [](int k, DicomSlice& s) { s.frames = k == 1 ? 3 : 1; },
            {"IM99.dcm", "multi-frame", "3 frames", "single-frame"});
    refused(3,
            [](int k, DicomSlice& s) {
                if (k == 2) s.rows = 6;
            },
            {"IM100.dcm and IM98.dcm", "differ in columns, rows or bits", "5x4", "5x6"});
    refused(3,
            [](int k, DicomSlice& s) {
                if (k == 2) s.pixelRepresentation = 0;
            },
            {"IM98.dcm", "signed", "unsigned"});
    refused(3,
            [](int k, DicomSlice& s) {
                if (k == 1) s.intercept = -1000;
            },
            {"IM99.dcm", "Rescale Slope and Intercept"});
    refused(3, [](int k, DicomSlice& s) { s.position.x = k * 1.5; },
            {"not perpendicular", "sheared grid", "tilted gantry"});
}

TEST(DicomSeries, RefusesTruncatedAndUndecodablePixelData) {
    {
        test::TempDir dir;
        writeSeries(dir, 3);
        const auto file = dir / "IM99.dcm";
        const std::string bytes = test::fileContents(file);
        test::writeFile(file, bytes.substr(0, bytes.size() - 11));
        test::expectVolumeError(
            [&] {
                auto v = openDicomSeries(dir.path(), NegativeSamples::Keep);
                test::readSamples(*v, 3);
            },
            {"slice 1 of 3", "IM99.dcm", "truncated", "intact copy"});
    }
    refused(
        3,
        [](int k, DicomSlice& s) {
            if (k != 2) return;
            s.syntax = gdcm::TransferSyntax::JPEG2000Lossless;
            s.pixels = std::string(64, '\x5a');
        },
        {"slice 2 of 3", "IM98.dcm", "cannot decode", "1.2.840.10008.1.2.4.90", "gdcmconv --raw"});
}

TEST(DicomSeries, RefusesAFolderWithoutSlicesAndASingleSliceFile) {
    test::TempDir dir;
    test::writeFile(dir / "notes.txt", "no DICOM here");
    test::expectVolumeError([&] { scanDicomSeries(dir.path()); }, {"no DICOM image file"});
    EXPECT_FALSE(isDicomFolder(dir.path()));
    writeSeries(dir, 2);
    EXPECT_TRUE(isDicomFolder(dir.path()));
    test::expectVolumeError([&] { openVolume(dir / "IM99.dcm"); },
                            {"IM99.dcm", "one DICOM slice", "give the folder"});
}

}  // namespace
}  // namespace mcvr
