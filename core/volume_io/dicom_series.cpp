#include "core/volume_io/dicom_series.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include <gdcmAttribute.h>
#include <gdcmReader.h>
#include <glm/geometric.hpp>

#include "core/util/error.h"
#include "core/util/parse.h"
#include "core/volume_io/data_layout.h"
#include "core/volume_io/header_fields.h"
#include "core/volume_io/patient_axes.h"

namespace mcvr {
namespace fs = std::filesystem;

namespace {

// What the geometry pass needs of one slice file.
struct SliceHeader {
    fs::path file;
    std::string series;
    int rows = 0, columns = 0, bitsAllocated = 0, bitsStored = 0, pixelRepresentation = 0;
    int samplesPerPixel = 1, frames = 1;
    std::optional<std::array<double, 6>> orientation;  ///< row, then column direction cosines
    std::optional<glm::dvec3> position;
    std::array<double, 2> pixelSpacing{1.0, 1.0};  ///< between rows, between columns
    double sliceThickness = 0.0;
    Rescale rescale;
};

// A string element without its padding (spaces, NULs); empty when absent.
std::string text(const gdcm::DataSet& ds, uint16_t group, uint16_t element) {
    const gdcm::Tag tag(group, element);
    if (!ds.FindDataElement(tag)) return {};
    const gdcm::ByteValue* value = ds.GetDataElement(tag).GetByteValue();
    if (!value) return {};
    std::string s(value->GetPointer(), value->GetLength());
    s.erase(std::remove(s.begin(), s.end(), '\0'), s.end());
    return header::trim(s);
}

// A decimal-string element of `count` values separated by backslashes.
std::optional<std::vector<double>> numbers(const gdcm::DataSet& ds, uint16_t group,
                                           uint16_t element, size_t count, const fs::path& file,
                                           const std::string& name) {
    std::string s = text(ds, group, element);
    if (s.empty()) return std::nullopt;
    std::replace(s.begin(), s.end(), '\\', ' ');
    return header::parseDoubles(file.string(), name, s, count);
}

template <uint16_t Group, uint16_t Element>
int unsignedShort(const gdcm::DataSet& ds, int fallback) {
    if (!ds.FindDataElement(gdcm::Tag(Group, Element))) return fallback;
    gdcm::Attribute<Group, Element> a;
    a.SetFromDataSet(ds);
    return int(a.GetValue());
}

void readGeometry(const gdcm::DataSet& ds, SliceHeader& h) {
    if (const auto v = numbers(ds, 0x0020, 0x0037, 6, h.file, "Image Orientation (Patient)"))
        h.orientation = std::array<double, 6>{(*v)[0], (*v)[1], (*v)[2], (*v)[3], (*v)[4], (*v)[5]};
    if (const auto v = numbers(ds, 0x0020, 0x0032, 3, h.file, "Image Position (Patient)"))
        h.position = glm::dvec3((*v)[0], (*v)[1], (*v)[2]);
    if (const auto v = numbers(ds, 0x0028, 0x0030, 2, h.file, "Pixel Spacing"))
        h.pixelSpacing = {(*v)[0], (*v)[1]};
    if (const auto v = numbers(ds, 0x0018, 0x0050, 1, h.file, "Slice Thickness"))
        h.sliceThickness = (*v)[0];
    const auto slope = numbers(ds, 0x0028, 0x1053, 1, h.file, "Rescale Slope");
    const auto intercept = numbers(ds, 0x0028, 0x1052, 1, h.file, "Rescale Intercept");
    h.rescale = {slope ? (*slope)[0] : 1.0, intercept ? (*intercept)[0] : 0.0};
}

// The header of `file` up to its pixel data; none for a file that is no
// DICOM image (no Rows), or that GDCM cannot parse and is not named .dcm.
std::optional<SliceHeader> readSliceHeader(const fs::path& file) {
    gdcm::Reader reader;
    reader.SetFileName(file.c_str());
    const bool named = header::lower(file.extension().string()) == ".dcm";
    if (!reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010))) {
        if (!named) return std::nullopt;
        throw VolumeError(file.string() +
                          ": not a readable DICOM file (GDCM cannot parse its header): remove it "
                          "from the series' folder, or replace it with an intact copy");
    }
    const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    if (!ds.FindDataElement(gdcm::Tag(0x0028, 0x0010))) return std::nullopt;
    SliceHeader h;
    h.file = file;
    h.series = text(ds, 0x0020, 0x000e);
    h.rows = unsignedShort<0x0028, 0x0010>(ds, 0);
    h.columns = unsignedShort<0x0028, 0x0011>(ds, 0);
    h.bitsAllocated = unsignedShort<0x0028, 0x0100>(ds, 0);
    h.bitsStored = unsignedShort<0x0028, 0x0101>(ds, h.bitsAllocated);
    h.pixelRepresentation = unsignedShort<0x0028, 0x0103>(ds, 0);
    h.samplesPerPixel = unsignedShort<0x0028, 0x0002>(ds, 1);
    const std::string frames = text(ds, 0x0028, 0x0008);
    h.frames =
        frames.empty() ? 1 : int(header::parseInt(file.string(), "Number of Frames", frames));
    readGeometry(ds, h);
    return h;
}

[[noreturn]] void fail(const fs::path& folder, const std::string& problem) {
    throw VolumeError(folder.string() + ": DICOM series: " + problem);
}

std::vector<SliceHeader> readHeaders(const fs::path& folder) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
        const std::string name = e.path().filename().string();
        std::error_code kind;
        if (!name.empty() && name[0] != '.' && e.is_regular_file(kind)) files.push_back(e.path());
    }
    if (ec) fail(folder, "cannot list the folder (" + ec.message() + ")");
    std::sort(files.begin(), files.end());
    std::vector<SliceHeader> slices;
    for (const fs::path& f : files)
        if (auto h = readSliceHeader(f)) slices.push_back(std::move(*h));
    if (slices.empty())
        fail(folder,
             "the folder holds no DICOM image file (a file with Rows, Columns and Pixel "
             "Data): give the folder of one series' slice files");
    return slices;
}

void checkOneSeries(const fs::path& folder, const std::vector<SliceHeader>& slices) {
    std::map<std::string, std::vector<const SliceHeader*>> bySeries;
    for (const SliceHeader& s : slices) bySeries[s.series].push_back(&s);
    if (bySeries.size() == 1) return;
    std::string list;
    for (const auto& [uid, members] : bySeries)
        list += (list.empty() ? "" : "; ") + std::string("series ") +
                (uid.empty() ? "(no Series Instance UID)" : uid) + ": " +
                std::to_string(members.size()) + " files, such as " +
                members.front()->file.filename().string();
    fail(folder, "the folder holds " + std::to_string(bySeries.size()) +
                     " series (Series Instance UID): " + list +
                     ". Which one is to be read? Move its files into a folder of their own");
}

void checkSlice(const fs::path& folder, const SliceHeader& first, const SliceHeader& s) {
    const std::string name = s.file.filename().string();
    if (s.frames != 1)
        fail(folder, name + " is a multi-frame file (" + std::to_string(s.frames) +
                         " frames, such as an enhanced CT or MR object); the reader takes one "
                         "slice per file: split it into single-frame files first");
    if (s.samplesPerPixel != 1)
        fail(folder, name + " has " + std::to_string(s.samplesPerPixel) +
                         " samples per pixel (a colour image): a density volume needs one");
    if (s.bitsAllocated != 8 && s.bitsAllocated != 16)
        fail(folder, name + " has Bits Allocated " + std::to_string(s.bitsAllocated) +
                         ": the reader takes 8- and 16-bit samples");
    if (!s.orientation || !s.position)
        fail(folder, name + " has no Image " + (s.position ? "Orientation" : "Position") +
                         " (Patient), without which the slices cannot be put in order");
    const auto differs = [&](const std::string& what, const std::string& a, const std::string& b) {
        if (a != b)
            fail(folder, "slices " + first.file.filename().string() + " and " + name +
                             " differ in " + what + " (" + a + " and " + b +
                             "): every slice of a volume must have the same");
    };
    const auto grid = [](const SliceHeader& h) {
        return std::to_string(h.columns) + "x" + std::to_string(h.rows) + ", " +
               std::to_string(h.bitsAllocated) + " bits allocated, " +
               std::to_string(h.bitsStored) + " stored, " +
               (h.pixelRepresentation ? "signed" : "unsigned");
    };
    differs("columns, rows or bits", grid(first), grid(s));
    const auto spacing = [](const SliceHeader& h) {
        return formatNumber(h.pixelSpacing[0]) + "\\" + formatNumber(h.pixelSpacing[1]);
    };
    differs("Pixel Spacing", spacing(first), spacing(s));
    const auto rescale = [](const SliceHeader& h) {
        return formatNumber(h.rescale.slope) + ", " + formatNumber(h.rescale.intercept);
    };
    differs("Rescale Slope and Intercept", rescale(first), rescale(s));
    if (!(s.rescale.slope != 0.0 && std::isfinite(s.rescale.slope) &&
          std::isfinite(s.rescale.intercept)))
        fail(folder, name + " has Rescale Slope and Intercept " + rescale(s) +
                         ": expected finite numbers, the slope not 0");
    for (size_t c = 0; c < 6; ++c)
        if (std::abs((*first.orientation)[c] - (*s.orientation)[c]) > 1e-4)
            fail(folder, "slices " + first.file.filename().string() + " and " + name +
                             " differ in Image Orientation (Patient): every slice of a volume "
                             "must lie in parallel planes");
}

// The distance between neighbours along the normal that most of them have.
double typicalGap(const std::vector<double>& along) {
    std::vector<double> gaps;
    for (size_t k = 1; k < along.size(); ++k) gaps.push_back(along[k] - along[k - 1]);
    std::nth_element(gaps.begin(), gaps.begin() + std::ptrdiff_t(gaps.size() / 2), gaps.end());
    return gaps[gaps.size() / 2];
}

// Two positions closer than kSameMm are one; a gap off the spacing by more
// than kGapTolerance of it is uneven, or missing slices near a multiple.
constexpr double kSameMm = 1e-3;
constexpr double kGapTolerance = 0.01;

void checkGaps(const fs::path& folder, const std::vector<SliceHeader>& slices,
               const std::vector<double>& along) {
    const auto pair = [&](size_t k) {
        return slices[k - 1].file.filename().string() + " and " +
               slices[k].file.filename().string();
    };
    for (size_t k = 1; k < along.size(); ++k)
        if (along[k] - along[k - 1] < kSameMm)
            fail(folder, "slices " + pair(k) + " lie at the same position (" +
                             formatNumber(along[k]) +
                             " mm along the normal): a duplicated slice; remove one of them");
    if (along.size() < 3) return;
    const double spacing = typicalGap(along);
    for (size_t k = 1; k < along.size(); ++k) {
        const double gap = along[k] - along[k - 1], times = std::round(gap / spacing);
        if (std::abs(gap - spacing) <= kGapTolerance * spacing) continue;
        const std::string what = "between slices " + pair(k) + " the gap is " + formatNumber(gap) +
                                 " mm where the others are " + formatNumber(spacing) + " mm";
        if (times >= 2 && std::abs(gap - times * spacing) <= kGapTolerance * spacing)
            fail(folder, "missing slices: " + what + " (about " + formatNumber(times) +
                             " times as wide: " + formatNumber(times - 1) +
                             " slices missing); add the missing files");
        fail(folder, "uneven spacing: " + what +
                         "; resample the series onto even slices, or give the slices of one "
                         "acquisition only");
    }
}

glm::dvec3 rowDirection(const SliceHeader& s) {
    const std::array<double, 6>& o = *s.orientation;
    return {o[0], o[1], o[2]};
}
glm::dvec3 columnDirection(const SliceHeader& s) {
    const std::array<double, 6>& o = *s.orientation;
    return {o[3], o[4], o[5]};
}

ScalarType storedType(const SliceHeader& s) {
    if (s.bitsAllocated == 8) return s.pixelRepresentation ? ScalarType::Int8 : ScalarType::UInt8;
    return s.pixelRepresentation ? ScalarType::Int16 : ScalarType::UInt16;
}

std::string folderName(const fs::path& folder) {
    const fs::path normal = folder.lexically_normal();
    const std::string name = normal.filename().string();
    return name.empty() ? normal.parent_path().filename().string() : name;
}

VolumeInfo seriesInfo(const fs::path& folder, const std::vector<SliceHeader>& slices,
                      const std::vector<double>& along) {
    const SliceHeader& first = slices.front();
    VolumeInfo info;
    info.path = folder.string();
    info.name = folderName(folder);
    info.dims = {first.columns, first.rows, int64_t(slices.size())};
    info.type = storedType(first);
    info.rescale = first.rescale;
    const double n = double(slices.size() - 1);
    const double sz = slices.size() > 1          ? (along.back() - along.front()) / n
                      : first.sliceThickness > 0 ? first.sliceThickness
                                                 : 1.0;
    info.spacing = {first.pixelSpacing[1], first.pixelSpacing[0], sz};
    const glm::dvec3 stack = slices.size() > 1
                                 ? *slices.back().position - *first.position
                                 : glm::cross(rowDirection(first), columnDirection(first));
    info.axes = patientAxes({rowDirection(first), columnDirection(first), stack},
                            folder.string() + ": DICOM series (Image Orientation and Position)");
    return info;
}

}  // namespace

DicomSeries scanDicomSeries(const fs::path& folder) {
    std::vector<SliceHeader> slices = readHeaders(folder);
    checkOneSeries(folder, slices);
    for (const SliceHeader& s : slices) checkSlice(folder, slices.front(), s);
    const glm::dvec3 cross =
        glm::cross(rowDirection(slices.front()), columnDirection(slices.front()));
    if (!(glm::length(cross) > 0.5))
        fail(folder, slices.front().file.filename().string() +
                         ": Image Orientation (Patient) gives no plane (its row and column "
                         "directions are parallel, or not unit vectors)");
    const glm::dvec3 normal = glm::normalize(cross);
    const auto along = [&](const SliceHeader& s) { return glm::dot(*s.position, normal); };
    std::stable_sort(slices.begin(), slices.end(), [&](const SliceHeader& a, const SliceHeader& b) {
        return along(a) < along(b);
    });
    std::vector<double> distances;
    for (const SliceHeader& s : slices) distances.push_back(along(s));
    checkGaps(folder, slices, distances);
    DicomSeries series;
    series.info = seriesInfo(folder, slices, distances);
    checkGeometry(series.info);
    for (const SliceHeader& s : slices) series.files.push_back(s.file);
    return series;
}

bool isDicomFolder(const fs::path& folder) {
    constexpr int kFilesLooked = 16;
    int looked = 0;
    std::error_code ec;
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
        if (header::lower(e.path().extension().string()) == ".dcm") return true;
        if (looked >= kFilesLooked || !e.is_regular_file(ec)) continue;
        ++looked;
        std::ifstream in(e.path(), std::ios::binary);
        char bytes[132] = {};
        if (in.read(bytes, sizeof bytes) && std::string_view(bytes + 128, 4) == "DICM") return true;
    }
    return false;
}

}  // namespace mcvr
