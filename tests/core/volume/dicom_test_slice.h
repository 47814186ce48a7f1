#pragma once
// DICOM slice files written with GDCM for the tests of the series reader:
// a CT image with the tags the reader reads, each of which a test can set
// to a bad value.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gdcmDataElement.h>
#include <gdcmFile.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmWriter.h>
#include <glm/vec3.hpp>

#include "core/util/parse.h"

namespace mcvr::test {

/// One slice: its tags and its samples (little-endian, x fastest).
struct DicomSlice {
    int rows = 4, columns = 5;
    int bitsAllocated = 16, pixelRepresentation = 1;
    std::string series = "1.2.826.0.1.3680043.9.7777.1";
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    glm::dvec3 position{-10.0, 20.0, 0.0};
    std::array<double, 2> pixelSpacing{0.75, 0.5};  ///< between rows, between columns
    double slope = 1.0, intercept = 0.0;
    int frames = 1;
    std::string pixels;  ///< the Pixel Data bytes
    /// Encapsulated pixel data under this transfer syntax instead of raw.
    gdcm::TransferSyntax::TSType syntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
};

inline std::string dicomNumbers(std::initializer_list<double> values) {
    std::string s;
    for (const double v : values) {
        if (!s.empty()) s.push_back('\\');
        s.append(formatNumber(v));
    }
    return s;
}

inline void putText(gdcm::DataSet& ds, uint16_t group, uint16_t element, gdcm::VR vr,
                    std::string value) {
    if (value.size() % 2) value += vr == gdcm::VR::UI ? '\0' : ' ';
    gdcm::DataElement e(gdcm::Tag(group, element));
    e.SetVR(vr);
    e.SetByteValue(value.data(), uint32_t(value.size()));
    ds.Insert(e);
}

inline void putShort(gdcm::DataSet& ds, uint16_t group, uint16_t element, int value) {
    const uint16_t v = uint16_t(value);
    gdcm::DataElement e(gdcm::Tag(group, element));
    e.SetVR(gdcm::VR::US);
    e.SetByteValue(reinterpret_cast<const char*>(&v), 2);
    ds.Insert(e);
}

inline void putPixels(gdcm::DataSet& ds, const DicomSlice& s) {
    gdcm::DataElement e(gdcm::Tag(0x7fe0, 0x0010));
    if (s.syntax == gdcm::TransferSyntax::ExplicitVRLittleEndian) {
        e.SetVR(s.bitsAllocated == 8 ? gdcm::VR::OB : gdcm::VR::OW);
        e.SetByteValue(s.pixels.data(), uint32_t(s.pixels.size()));
    } else {
        gdcm::SmartPointer<gdcm::SequenceOfFragments> fragments = new gdcm::SequenceOfFragments;
        gdcm::Fragment f;
        f.SetByteValue(s.pixels.data(), uint32_t(s.pixels.size()));
        fragments->AddFragment(f);
        e.SetVR(gdcm::VR::OB);
        e.SetValue(*fragments);
    }
    ds.Insert(e);
}

/// Writes `s` as the `instance`-th image of its series.
inline void writeDicomSlice(const std::filesystem::path& path, const DicomSlice& s, int instance) {
    gdcm::Writer writer;
    gdcm::DataSet& ds = writer.GetFile().GetDataSet();
    putText(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.2");
    putText(ds, 0x0008, 0x0018, gdcm::VR::UI, s.series + "." + std::to_string(instance + 1));
    putText(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
    putText(ds, 0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.9.7777");
    putText(ds, 0x0020, 0x000e, gdcm::VR::UI, s.series);
    putText(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(instance + 1));
    const glm::dvec3& p = s.position;
    putText(ds, 0x0020, 0x0032, gdcm::VR::DS, dicomNumbers({p.x, p.y, p.z}));
    const auto& o = s.orientation;
    putText(ds, 0x0020, 0x0037, gdcm::VR::DS, dicomNumbers({o[0], o[1], o[2], o[3], o[4], o[5]}));
    putShort(ds, 0x0028, 0x0002, 1);
    putText(ds, 0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME2");
    if (s.frames != 1) putText(ds, 0x0028, 0x0008, gdcm::VR::IS, std::to_string(s.frames));
    putShort(ds, 0x0028, 0x0010, s.rows);
    putShort(ds, 0x0028, 0x0011, s.columns);
    putText(ds, 0x0028, 0x0030, gdcm::VR::DS, dicomNumbers({s.pixelSpacing[0], s.pixelSpacing[1]}));
    putShort(ds, 0x0028, 0x0100, s.bitsAllocated);
    putShort(ds, 0x0028, 0x0101, s.bitsAllocated);
    putShort(ds, 0x0028, 0x0102, s.bitsAllocated - 1);
    putShort(ds, 0x0028, 0x0103, s.pixelRepresentation);
    putText(ds, 0x0028, 0x1052, gdcm::VR::DS, formatNumber(s.intercept));
    putText(ds, 0x0028, 0x1053, gdcm::VR::DS, formatNumber(s.slope));
    putPixels(ds, s);
    writer.GetFile().GetHeader().SetDataSetTransferSyntax(s.syntax);
    writer.SetFileName(path.c_str());
    if (!writer.Write()) throw std::runtime_error("GDCM cannot write " + path.string());
}

/// Rewrites the slice file `path` under another transfer syntax (RLE,
/// JPEG-LS, ...), which GDCM encodes.
inline void recompressDicomSlice(const std::filesystem::path& path,
                                 gdcm::TransferSyntax::TSType syntax) {
    gdcm::ImageReader reader;
    reader.SetFileName(path.c_str());
    if (!reader.Read()) throw std::runtime_error("GDCM cannot read " + path.string());
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(syntax);
    change.SetInput(reader.GetImage());
    if (!change.Change()) throw std::runtime_error("GDCM cannot compress " + path.string());
    gdcm::ImageWriter writer;
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    writer.SetFileName(path.c_str());
    if (!writer.Write()) throw std::runtime_error("GDCM cannot write " + path.string());
}

}  // namespace mcvr::test
