#include "core/volume_io/nrrd_reader.h"

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "core/util/error.h"
#include "core/volume_io/header_fields.h"
#include "core/volume_io/patient_axes.h"
#include "core/volume_io/stream_volume.h"
#include "core/volume_io/volume_name.h"

namespace mcvr {
namespace {

using namespace header;

// The fields of a header by name (lower case, spaces removed, so that teem's
// alternative spellings "datafile" and "data file" are one field).
struct NrrdFields {
    std::string file;
    std::map<std::string, std::string> values;
    std::vector<std::string> listedFiles;  ///< the lines after "data file: LIST"
    bool endedByBlankLine = false;
    int64_t dataOffset = 0;  ///< the byte after the blank line

    bool has(const std::string& key) const { return values.count(key) != 0; }
    const std::string& get(const std::string& key) const {
        const auto it = values.find(key);
        if (it == values.end())
            throw VolumeError(file + ": the header has no '" + key +
                              ":' field, which every NRRD header needs");
        return it->second;
    }
};

std::string fieldKey(std::string_view text) {
    std::string key;
    for (char c : lower(trim(text)))
        if (c != ' ' && c != '\t') key += c;
    return key;
}

void checkMagic(std::istream& in, const std::string& file) {
    char magic[8] = {};
    in.read(magic, sizeof magic);
    const std::string found(magic, static_cast<size_t>(in.gcount()));
    const bool ok = found.size() == 8 && found.compare(0, 7, "NRRD000") == 0 && found[7] >= '1' &&
                    found[7] <= '5';
    std::string rest;
    if (!ok || !readLine(in, rest, file) || !trim(rest).empty())
        throw VolumeError(file + ": not a NRRD file: it starts with '" + quote(found + rest) +
                          "', expected a first line NRRD0001 to NRRD0005");
}

bool startsList(const std::string& value) {
    const std::vector<std::string> w = words(value);
    return !w.empty() && w[0] == "LIST";
}

NrrdFields readFields(std::istream& in, const std::string& file) {
    NrrdFields f;
    f.file = file;
    bool listing = false;
    std::string line;
    while (readLine(in, line, file)) {
        if (line.empty()) {
            f.endedByBlankLine = true;
            break;
        }
        if (line[0] == '#') continue;
        if (listing) {
            f.listedFiles.push_back(trim(line));
            continue;
        }
        const size_t colon = line.find(':');
        if (colon == std::string::npos)
            throw VolumeError(file + ": header line '" + quote(line) +
                              "' is not 'field: value', 'key:=value' or a '#' comment");
        if (line.compare(colon, 2, ":=") == 0) continue;  // key/value pairs carry no geometry
        const std::string key = fieldKey(std::string_view(line).substr(0, colon));
        if (!f.values.emplace(key, trim(std::string_view(line).substr(colon + 1))).second)
            throw VolumeError(file + ": field '" + key + "' appears twice in the header");
        listing = key == "datafile" && startsList(f.values[key]);
    }
    in.clear();
    f.dataOffset = static_cast<int64_t>(in.tellg());
    return f;
}

int dimensionOf(const NrrdFields& f) {
    const int64_t d = parseInt(f.file, "dimension", f.get("dimension"));
    if (d != 2 && d != 3)
        throw VolumeError(f.file + ": dimension " + std::to_string(d) +
                          ": only 3-D volumes can be read (dimension: 3; dimension: 2 is read "
                          "as a single slice)");
    return static_cast<int>(d);
}

ScalarType typeOf(const NrrdFields& f) {
    try {
        return parseScalarType(f.get("type"));
    } catch (const ArgumentError& e) {
        throw VolumeError(f.file + ": " + e.what());
    }
}

DataEncoding encodingOf(const NrrdFields& f) {
    const std::string e = lower(f.get("encoding"));
    if (e == "raw") return DataEncoding::Raw;
    if (e == "gzip" || e == "gz") return DataEncoding::Deflate;
    if (e == "bzip2" || e == "bz2")
        throw VolumeError(f.file + ": encoding '" + e +
                          "' is not supported: re-save the volume with 'encoding: gzip' or "
                          "'encoding: raw' (for example with teem's 'unu save -e gzip')");
    if (e == "ascii" || e == "text" || e == "txt" || e == "hex")
        throw VolumeError(f.file + ": encoding '" + e +
                          "' (text) is not supported: re-save the volume with 'encoding: raw' "
                          "or 'encoding: gzip'");
    throw VolumeError(f.file + ": unknown encoding '" + quote(e) +
                      "': expected raw or gzip (also gz)");
}

bool bigEndianOf(const NrrdFields& f, ScalarType type) {
    if (!f.has("endian")) {
        if (scalarBytes(type) == 1) return false;
        throw VolumeError(f.file + ": the header has no 'endian:' field, which " +
                          scalarName(type) +
                          " samples need: add 'endian: little' or "
                          "'endian: big'");
    }
    const std::string e = lower(f.get("endian"));
    if (e == "little") return false;
    if (e == "big") return true;
    throw VolumeError(f.file + ": endian is '" + quote(e) + "', expected little or big");
}

// Per axis: a vector in parentheses ("(0.5,0,0)", spaces allowed inside),
// or empty for "none".
std::vector<std::vector<double>> directionVectors(const NrrdFields& f, size_t dim) {
    const std::string& text = f.get("spacedirections");
    std::vector<std::vector<double>> vectors;
    size_t p = 0;
    while (p < text.size()) {
        if (std::isspace(static_cast<unsigned char>(text[p]))) {
            ++p;
        } else if (lower(text.substr(p, 4)) == "none") {
            vectors.emplace_back();
            p += 4;
        } else if (text[p] == '(') {
            const size_t close = text.find(')', p);
            if (close == std::string::npos) break;
            std::vector<double>& v = vectors.emplace_back();
            std::string inner = text.substr(p + 1, close - p - 1);
            for (size_t c = 0; c <= inner.size();) {
                const size_t comma = std::min(inner.find(',', c), inner.size());
                v.push_back(parseDouble(f.file, "space directions", inner.substr(c, comma - c)));
                c = comma + 1;
            }
            p = close + 1;
        } else {
            break;
        }
    }
    if (p < text.size() || vectors.size() != dim)
        throw VolumeError(f.file + ": space directions '" + quote(text) + "': expected " +
                          std::to_string(dim) + " vectors like (1,0,0) or 'none'");
    return vectors;
}

// The spacing of an axis is its direction's length, so rotated axes keep
// their sample distance; NaN for "none".
std::vector<double> directionLengths(const NrrdFields& f, size_t dim) {
    std::vector<double> lengths;
    for (const std::vector<double>& v : directionVectors(f, dim)) {
        double sum = 0;
        for (const double c : v) sum += c * c;
        lengths.push_back(v.empty() ? NAN : std::sqrt(sum));
    }
    return lengths;
}

// The patient space a "space:" field names, as the signs that take its
// vectors to LPS; none for a space of no patient (scanner-xyz,
// 3D-right-handed), whose volumes keep the index-aligned world.
std::optional<glm::dvec3> toLpsSigns(const NrrdFields& f) {
    if (!f.has("space")) return std::nullopt;
    const std::string space = lower(f.get("space"));
    if (space == "left-posterior-superior" || space == "lps") return glm::dvec3(1, 1, 1);
    if (space == "left-anterior-superior" || space == "las") return glm::dvec3(1, -1, 1);
    if (space == "right-anterior-superior" || space == "ras") return glm::dvec3(-1, -1, 1);
    return std::nullopt;
}

// The patient axes of a 3-D volume whose header gives a patient space and
// a direction for every axis; the identity otherwise.
glm::dmat3 axesOf(const NrrdFields& f, size_t dim) {
    const std::optional<glm::dvec3> signs = toLpsSigns(f);
    if (!signs || dim != 3 || !f.has("spacedirections")) return glm::dmat3(1.0);
    const std::vector<std::vector<double>> vectors = directionVectors(f, dim);
    std::array<glm::dvec3, 3> directions;
    for (size_t a = 0; a < 3; ++a) {
        if (vectors[a].size() != 3)
            throw VolumeError(f.file + ": space directions '" + quote(f.get("spacedirections")) +
                              "': a 3-D space (" + f.get("space") +
                              ") needs three vectors of three components");
        directions[a] = glm::dvec3(vectors[a][0], vectors[a][1], vectors[a][2]) * *signs;
    }
    return patientAxes(directions, f.file + ": space directions");
}

// NaN (NRRD's "unknown") and 'none' leave the spacing at 1, as CONVENTIONS.md
// asks where a file gives none.
glm::dvec3 spacingOf(const NrrdFields& f, size_t dim) {
    glm::dvec3 spacing(1.0);
    if (f.has("spacings")) {
        const std::vector<double> s = parseDoubles(f.file, "spacings", f.get("spacings"), dim);
        for (size_t a = 0; a < dim; ++a)
            if (!std::isnan(s[a])) spacing[static_cast<int>(a)] = s[a];
    }
    if (f.has("spacedirections")) {
        const std::vector<double> s = directionLengths(f, dim);
        for (size_t a = 0; a < dim; ++a)
            if (!std::isnan(s[a])) spacing[static_cast<int>(a)] = s[a];
    }
    return spacing;
}

int64_t skipOf(const NrrdFields& f, const std::string& key, int64_t lowest) {
    if (!f.has(key)) return 0;
    const int64_t v = parseInt(f.file, key, f.get(key));
    if (v < lowest)
        throw VolumeError(f.file + ": field '" + key + "' is " + std::to_string(v) +
                          ", expected at least " + std::to_string(lowest));
    return v;
}

// The data files and the number of axes each holds ("subdim" in teem).
struct DataFiles {
    std::vector<std::filesystem::path> paths;
    int64_t subdim = 0;
};

int64_t subdimOf(const NrrdFields& f, const std::vector<std::string>& w, size_t at, int dim) {
    if (w.size() <= at) return dim - 1;
    const int64_t s = parseInt(f.file, "data file", w[at]);
    if (s < 1 || s > dim)
        throw VolumeError(f.file + ": data file sub-dimension " + std::to_string(s) +
                          ", expected 1 to " + std::to_string(dim));
    return s;
}

DataFiles dataFilesOf(const NrrdFields& f, const std::filesystem::path& headerPath, int dim) {
    const std::string& value = f.get("datafile");
    const std::vector<std::string> w = words(value);
    std::vector<std::string> names;
    DataFiles files;
    if (startsList(value)) {
        files.subdim = subdimOf(f, w, 1, dim);
        names = f.listedFiles;
    } else if (w.size() >= 4 && w[0].find('%') != std::string::npos) {
        files.subdim = subdimOf(f, w, 4, dim);
        names = patternNames(f.file, "data file", w);
    } else {
        files.subdim = dim;
        names = {value};
    }
    if (names.empty() || names.front().empty())
        throw VolumeError(f.file + ": 'data file:' names no file");
    for (const std::string& n : names) files.paths.push_back(besideHeader(headerPath, n));
    return files;
}

std::vector<DataSegment> segmentsOf(const NrrdFields& f, const std::filesystem::path& headerPath,
                                    const DataLayout& layout, const std::vector<int64_t>& sizes) {
    const int dim = static_cast<int>(sizes.size());
    const int64_t lineSkip = skipOf(f, "lineskip", 0);
    const int64_t byteSkip = skipOf(f, "byteskip", -1);
    const bool raw = layout.encoding == DataEncoding::Raw;
    if (byteSkip == -1 && !raw)
        throw VolumeError(f.file +
                          ": 'byte skip: -1' (data at the end of the file) needs raw "
                          "encoding; with gzip give the number of bytes to skip");
    DataSegment base;
    base.lineSkip = lineSkip;
    base.fileSkip = raw ? byteSkip : 0;
    base.decodedSkip = raw ? 0 : byteSkip;
    const int64_t sampleBytes = scalarBytes(layout.info.type);
    if (!f.has("datafile")) {
        if (!f.endedByBlankLine)
            throw VolumeError(f.file +
                              ": no 'data file:' field, and no blank line ending the "
                              "header with the data after it");
        base.file = headerPath;
        base.offset = f.dataOffset;
        base.bytes = layout.info.voxelCount() * sampleBytes;
        return {base};
    }
    const DataFiles files = dataFilesOf(f, headerPath, dim);
    const int64_t needed = axisProduct(sizes, static_cast<size_t>(files.subdim), sizes.size());
    if (static_cast<int64_t>(files.paths.size()) != needed)
        throw VolumeError(f.file + ": 'data file:' names " + std::to_string(files.paths.size()) +
                          " files, but the sizes need " + std::to_string(needed) + " files of " +
                          std::to_string(files.subdim) + " axes each");
    std::vector<DataSegment> segments;
    for (const std::filesystem::path& p : files.paths) {
        DataSegment s = base;
        s.file = p;
        s.bytes = axisProduct(sizes, 0, static_cast<size_t>(files.subdim)) * sampleBytes;
        segments.push_back(s);
    }
    return segments;
}

}  // namespace

DataLayout parseNrrdHeader(std::istream& in, const std::filesystem::path& headerPath) {
    const std::string file = headerPath.string();
    checkMagic(in, file);
    const NrrdFields f = readFields(in, file);
    const int dim = dimensionOf(f);
    DataLayout layout;
    layout.info.path = file;
    layout.info.name = volumeName(headerPath);
    layout.info.type = typeOf(f);
    const std::vector<int64_t> sizes = parseInts(file, "sizes", f.get("sizes"), size_t(dim));
    for (int a = 0; a < 3; ++a) layout.info.dims[a] = a < dim ? sizes[size_t(a)] : 1;
    layout.info.spacing = spacingOf(f, size_t(dim));
    layout.info.axes = axesOf(f, size_t(dim));
    checkGeometry(layout.info);
    layout.encoding = encodingOf(f);
    layout.bigEndian = bigEndianOf(f, layout.info.type);
    layout.segments = segmentsOf(f, headerPath, layout, sizes);
    return layout;
}

std::unique_ptr<SlabSource> openNrrd(const std::filesystem::path& path, NegativeSamples negatives) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw VolumeError(path.string() + ": cannot open the file for reading");
    return std::make_unique<StreamVolume>(parseNrrdHeader(in, path), negatives);
}

}  // namespace mcvr
