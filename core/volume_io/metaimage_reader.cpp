#include "core/volume_io/metaimage_reader.h"

#include <fstream>
#include <map>
#include <vector>

#include "core/util/error.h"
#include "core/volume_io/header_fields.h"
#include "core/volume_io/patient_axes.h"
#include "core/volume_io/stream_volume.h"
#include "core/volume_io/volume_name.h"

namespace mcvr {
namespace {

using namespace header;

// Fields by lower-case key. MetaIO itself matches keys exactly; accepting any
// case costs nothing and reads hand-written headers too.
struct MetaFields {
    std::string file;
    std::map<std::string, std::string> values;
    std::vector<std::string> listedFiles;  ///< lines after "ElementDataFile = LIST"
    int64_t dataOffset = 0;                ///< the byte after the ElementDataFile line

    bool has(const std::string& key) const { return values.count(key) != 0; }
    const std::string& get(const std::string& key, const std::string& spelled) const {
        const auto it = values.find(key);
        if (it == values.end())
            throw VolumeError(file + ": the header has no '" + spelled +
                              " = ...' line, which a MetaImage volume needs");
        return it->second;
    }
    bool flag(const std::string& key, const std::string& spelled) const {
        return has(key) && parseBool(file, spelled, get(key, spelled));
    }
};

bool startsList(const std::string& value) {
    const std::vector<std::string> w = words(value);
    return !w.empty() && lower(w[0]) == "list";
}

// ElementDataFile must be the last field: the data (LOCAL) or the list of
// file names starts on the next line.
MetaFields readFields(std::istream& in, const std::string& file) {
    MetaFields f;
    f.file = file;
    std::string line;
    bool found = false;
    while (!found && readLine(in, line, file)) {
        if (trim(line).empty()) continue;
        const size_t eq = line.find('=');
        if (eq == std::string::npos)
            throw VolumeError(file + ": header line '" + quote(line) +
                              "' is not 'Key = Value' (is this a MetaImage file?)");
        const std::string key = lower(trim(std::string_view(line).substr(0, eq)));
        if (!f.values.emplace(key, trim(std::string_view(line).substr(eq + 1))).second)
            throw VolumeError(file + ": key '" + trim(line.substr(0, eq)) +
                              "' appears twice in the header");
        found = key == "elementdatafile";
    }
    if (!found)
        throw VolumeError(file +
                          ": the header has no 'ElementDataFile = ...' line, which must "
                          "end a MetaImage header (LOCAL for data in the same file)");
    in.clear();
    f.dataOffset = static_cast<int64_t>(in.tellg());
    if (startsList(f.values["elementdatafile"]))
        while (readLine(in, line, file))
            if (!trim(line).empty()) f.listedFiles.push_back(trim(line));
    return f;
}

void checkImage(const MetaFields& f) {
    if (f.has("objecttype") && lower(f.get("objecttype", "ObjectType")) != "image")
        throw VolumeError(f.file + ": ObjectType is '" + quote(f.get("objecttype", "")) +
                          "', expected Image");
    if (f.has("elementnumberofchannels")) {
        const int64_t c =
            parseInt(f.file, "ElementNumberOfChannels", f.get("elementnumberofchannels", ""));
        if (c != 1)
            throw VolumeError(f.file + ": ElementNumberOfChannels is " + std::to_string(c) +
                              ", expected 1: only scalar volumes are densities");
    }
    if (f.has("binarydata") && !f.flag("binarydata", "BinaryData"))
        throw VolumeError(f.file +
                          ": BinaryData = False (text samples) is not supported: "
                          "save the volume as binary data");
}

int dimensionOf(const MetaFields& f) {
    const int64_t d = parseInt(f.file, "NDims", f.get("ndims", "NDims"));
    if (d != 2 && d != 3)
        throw VolumeError(f.file + ": NDims = " + std::to_string(d) +
                          ": only 3-D volumes can be read (NDims = 3; NDims = 2 is read as a "
                          "single slice)");
    return static_cast<int>(d);
}

ScalarType typeOf(const MetaFields& f) {
    try {
        return parseScalarType(f.get("elementtype", "ElementType"));
    } catch (const ArgumentError& e) {
        throw VolumeError(f.file + ": " + e.what());
    }
}

glm::dvec3 spacingOf(const MetaFields& f, size_t dim) {
    glm::dvec3 spacing(1.0);
    const bool given = f.has("elementspacing");
    const std::string key = given ? "elementspacing" : "elementsize";
    const std::string spelled = given ? "ElementSpacing" : "ElementSize";
    if (!f.has(key)) return spacing;
    const std::vector<double> s = parseDoubles(f.file, spelled, f.get(key, spelled), dim);
    for (size_t a = 0; a < dim; ++a) spacing[static_cast<int>(a)] = s[a];
    return spacing;
}

// The patient axes of a 3-D image: TransformMatrix (which MetaIO also reads
// as Rotation or Orientation) holds, row by row, the direction of each index
// axis in LPS, the physical space ITK and MetaIO write. AnatomicalOrientation
// only names those axes, so it is not read. The identity without a matrix.
glm::dmat3 axesOf(const MetaFields& f, int dim) {
    for (const char* spelled : {"TransformMatrix", "Rotation", "Orientation"}) {
        const std::string key = lower(spelled);
        if (!f.has(key)) continue;
        if (dim != 3) break;
        const std::vector<double> m = parseDoubles(f.file, spelled, f.get(key, spelled), 9);
        return patientAxes({glm::dvec3(m[0], m[1], m[2]), glm::dvec3(m[3], m[4], m[5]),
                            glm::dvec3(m[6], m[7], m[8])},
                           f.file + ": " + spelled);
    }
    return glm::dmat3(1.0);
}

bool bigEndianOf(const MetaFields& f) {
    return f.flag("elementbyteordermsb", "ElementByteOrderMSB") ||
           f.flag("binarydatabyteordermsb", "BinaryDataByteOrderMSB") ||
           f.flag("byteordermsb", "ByteOrderMSB");
}

int64_t headerSizeOf(const MetaFields& f, DataEncoding encoding) {
    if (!f.has("headersize")) return 0;
    const int64_t h = parseInt(f.file, "HeaderSize", f.get("headersize", ""));
    if (h < -1)
        throw VolumeError(f.file + ": HeaderSize = " + std::to_string(h) +
                          ", expected a byte count or -1 (data at the end of the file)");
    if (h == -1 && encoding == DataEncoding::Deflate)
        throw VolumeError(f.file +
                          ": HeaderSize = -1 cannot be used with CompressedData = "
                          "True: give the header's byte count");
    return h;
}

// "LIST", "LIST 2D": the axes each listed file holds, by default one slice.
int64_t listSubdim(const MetaFields& f, const std::vector<std::string>& w, size_t at, int dim) {
    if (w.size() <= at) return dim - 1;
    std::string t = w[at];
    if (!t.empty() && (t.back() == 'D' || t.back() == 'd')) t.pop_back();
    const int64_t s = parseInt(f.file, "ElementDataFile", t);
    if (s < 1 || s > dim)
        throw VolumeError(f.file + ": ElementDataFile file dimension " + w[at] +
                          ", expected 1 to " + std::to_string(dim));
    return s;
}

std::vector<DataSegment> segmentsOf(const MetaFields& f, const std::filesystem::path& headerPath,
                                    const DataLayout& layout, const std::vector<int64_t>& sizes) {
    const int dim = static_cast<int>(sizes.size());
    const std::string& value = f.get("elementdatafile", "ElementDataFile");
    const std::vector<std::string> w = words(value);
    DataSegment base;
    base.fileSkip = headerSizeOf(f, layout.encoding);
    const int64_t sampleBytes = scalarBytes(layout.info.type);
    if (lower(value) == "local") {
        base.file = headerPath;
        base.offset = f.dataOffset;
        base.bytes = layout.info.voxelCount() * sampleBytes;
        return {base};
    }
    int64_t subdim = dim;
    std::vector<std::string> names = {value};
    if (startsList(value)) {
        subdim = listSubdim(f, w, 1, dim);
        names = f.listedFiles;
    } else if (w.size() >= 4 && w[0].find('%') != std::string::npos) {
        subdim = listSubdim(f, w, 4, dim);
        names = patternNames(f.file, "ElementDataFile", w);
    }
    const int64_t needed = axisProduct(sizes, static_cast<size_t>(subdim), sizes.size());
    if (static_cast<int64_t>(names.size()) != needed || value.empty())
        throw VolumeError(f.file + ": ElementDataFile names " + std::to_string(names.size()) +
                          " files, but DimSize needs " + std::to_string(needed) + " files of " +
                          std::to_string(subdim) + " axes each");
    std::vector<DataSegment> segments;
    for (const std::string& n : names) {
        DataSegment s = base;
        s.file = besideHeader(headerPath, n);
        s.bytes = axisProduct(sizes, 0, static_cast<size_t>(subdim)) * sampleBytes;
        segments.push_back(s);
    }
    return segments;
}

}  // namespace

DataLayout parseMetaImageHeader(std::istream& in, const std::filesystem::path& headerPath) {
    const std::string file = headerPath.string();
    const MetaFields f = readFields(in, file);
    checkImage(f);
    const int dim = dimensionOf(f);
    DataLayout layout;
    layout.info.path = file;
    layout.info.name = volumeName(headerPath);
    layout.info.type = typeOf(f);
    const std::vector<int64_t> sizes =
        parseInts(file, "DimSize", f.get("dimsize", "DimSize"), size_t(dim));
    for (int a = 0; a < 3; ++a) layout.info.dims[a] = a < dim ? sizes[size_t(a)] : 1;
    layout.info.spacing = spacingOf(f, size_t(dim));
    layout.info.axes = axesOf(f, dim);
    checkGeometry(layout.info);
    layout.encoding =
        f.flag("compresseddata", "CompressedData") ? DataEncoding::Deflate : DataEncoding::Raw;
    layout.bigEndian = bigEndianOf(f);
    layout.segments = segmentsOf(f, headerPath, layout, sizes);
    return layout;
}

std::unique_ptr<SlabSource> openMetaImage(const std::filesystem::path& path,
                                          NegativeSamples negatives) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw VolumeError(path.string() + ": cannot open the file for reading");
    return std::make_unique<StreamVolume>(parseMetaImageHeader(in, path), negatives);
}

}  // namespace mcvr
