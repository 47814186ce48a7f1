#include "core/cloud/cloud_header.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string_view>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/position_grid.h"
#include "core/cloud/sample_attribute.h"
#include "core/util/error.h"
#include "core/volume_io/patient_axes.h"

namespace mcvr {

using nlohmann::json;

std::string methodName(SamplingMethod m) {
    switch (m) {
        case SamplingMethod::MonteCarlo:
            return "mc";
        case SamplingMethod::QuasiMonteCarlo:
            return "qmc";
        case SamplingMethod::Hybrid:
            return "hybrid";
    }
    return "unknown";
}

SamplingMethod parseMethod(const std::string& name) {
    if (name == "mc") return SamplingMethod::MonteCarlo;
    if (name == "qmc") return SamplingMethod::QuasiMonteCarlo;
    if (name == "hybrid") return SamplingMethod::Hybrid;
    throw ArgumentError("unknown sampling method '" + name + "': expected mc, qmc or hybrid");
}

uint64_t roundedSampleCount(SamplingMethod method, uint64_t requested) {
    if (method == SamplingMethod::MonteCarlo) return requested;
    if (requested <= 1) return 1;
    const int m = static_cast<int>(std::lround(std::log2(double(requested) + 1.0)));
    return (uint64_t(1) << std::clamp(m, 1, 62)) - 1;
}

std::string encodingName(PositionEncoding e) {
    switch (e) {
        case PositionEncoding::UNorm16:
            return "unorm16";
        case PositionEncoding::Float32:
            return "float32";
    }
    return "unknown";
}

PositionEncoding parseEncoding(const std::string& name) {
    if (name == "unorm16") return PositionEncoding::UNorm16;
    if (name == "float32") return PositionEncoding::Float32;
    throw ArgumentError("unknown position encoding '" + name + "': expected unorm16 or float32");
}

std::string codingName(ChunkCoding c) {
    return c == ChunkCoding::Set ? "set" : "plain";
}

ChunkCoding parseCoding(const std::string& name) {
    if (name == "plain") return ChunkCoding::Plain;
    if (name == "set") return ChunkCoding::Set;
    throw ArgumentError("unknown chunk coding '" + name + "': expected plain or set");
}

int requiredFormatVersion(const CloudHeader& h) {
    if (!h.volume.density.isIdentity() || h.residual || !isIndexAligned(h.volume.axes)) return 3;
    return h.chunkCoding == ChunkCoding::Set || !h.chunkSchedule.empty() ? 2 : 1;
}

std::string chunkLayoutProblem(const CloudHeader& h) {
    if (h.chunkSamples < 1 || h.chunkSamples > (1u << 24))
        return "chunks of " + std::to_string(h.chunkSamples) +
               " samples: a chunk holds from 1 to 2^24 samples";
    if (h.chunkSchedule.size() > kMaxScheduleEntries)
        return "a chunk schedule of " + std::to_string(h.chunkSchedule.size()) +
               " sizes: at most " + std::to_string(kMaxScheduleEntries) + " are allowed";
    for (const uint32_t n : h.chunkSchedule)
        if (n < 1 || n > h.chunkSamples)
            return "a scheduled chunk of " + std::to_string(n) +
                   " samples: scheduled chunks hold from 1 to chunkSamples (" +
                   std::to_string(h.chunkSamples) + ")";
    return h.chunkCoding == ChunkCoding::Set ? PositionGrid::problem(h) : std::string();
}

int positionBytes(PositionEncoding e) {
    return e == PositionEncoding::UNorm16 ? 6 : 12;
}

PositionFrame PositionFrame::forSupport(const VolumeInfo& volume, KernelType kernel) {
    const auto& n = volume.dims;
    if (n[0] < 1 || n[1] < 1 || n[2] < 1)
        throw ArgumentError("volume '" + volume.name + "' has dims " + std::to_string(n[0]) + "x" +
                            std::to_string(n[1]) + "x" + std::to_string(n[2]) +
                            ": every axis needs at least one sample");
    const double r = kernelRadius(kernel);
    PositionFrame f;
    f.lo = glm::dvec3(-r);
    f.hi = glm::dvec3(double(n[0] - 1), double(n[1] - 1), double(n[2] - 1)) + r;
    return f;
}

namespace {

json vec3Json(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

json frameJson(const PositionFrame& f) {
    return {{"lo", vec3Json(f.lo)}, {"hi", vec3Json(f.hi)}};
}

uint64_t fmix64(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    return k ^ (k >> 33);
}

}  // namespace

// Two 64-bit lanes over the same bytes: FNV-1a, and a rotate-multiply lane
// with a different start, each finished by MurmurHash3's fmix64. Not a
// cryptographic hash: it only has to keep distinct clouds apart in a cache.
std::string hash128Hex(std::string_view text) {
    uint64_t a = 0xcbf29ce484222325ull;
    uint64_t b = 0x6a09e667f3bcc909ull;
    for (unsigned char c : text) {
        a = (a ^ c) * 0x100000001b3ull;
        b = std::rotl((b ^ c) * 0x9e3779b97f4a7c15ull, 23);
    }
    a ^= text.size();
    b ^= text.size();
    const uint64_t lanes[2] = {fmix64(a ^ std::rotl(b, 32)), fmix64(b + a)};
    char hex[33];
    std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(lanes[0]),
                  static_cast<unsigned long long>(lanes[1]));
    return hex;
}

namespace {

// ---- Validation of a header read from outside -----------------------------

std::string shown(const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    return s.size() <= 80 ? s : s.substr(0, 77) + "...";
}

[[noreturn]] void badField(const std::string& path, const json& v, const std::string& expected) {
    throw CloudError("cloud header: field \"" + path + "\" is " + shown(v) + "; expected " +
                     expected);
}

const json& require(const json& object, const std::string& key, const std::string& path) {
    auto it = object.find(key);
    if (it == object.end())
        throw CloudError("cloud header: required field \"" + path + "\" is missing");
    return *it;
}

const json& requireObject(const json& object, const std::string& key) {
    const json& v = require(object, key, key);
    if (!v.is_object()) badField(key, v, "a JSON object");
    return v;
}

// JSON integers parse as unsigned when non-negative; headers built in code
// may hold signed ones.
std::optional<uint64_t> asUnsigned(const json& v) {
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_integer() && v.get<int64_t>() >= 0) return uint64_t(v.get<int64_t>());
    return std::nullopt;
}

uint64_t readUnsigned(const json& v, const std::string& path, uint64_t lo, uint64_t hi,
                      const std::string& expected) {
    const std::optional<uint64_t> x = asUnsigned(v);
    if (!x || *x < lo || *x > hi) badField(path, v, expected);
    return *x;
}

double readFinite(const json& v, const std::string& path) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) badField(path, v, "a finite number");
    return v.get<double>();
}

std::string readString(const json& v, const std::string& path) {
    if (!v.is_string()) badField(path, v, "a string");
    return v.get<std::string>();
}

glm::dvec3 readVec3(const json& v, const std::string& path) {
    if (!v.is_array() || v.size() != 3) badField(path, v, "an array of three numbers");
    glm::dvec3 r;
    for (int a = 0; a < 3; ++a) r[a] = readFinite(v[a], path + "[" + std::to_string(a) + "]");
    return r;
}

// A name field parsed by one of the parse* functions above, which throw
// ArgumentError; the header reports it as a CloudError naming the field.
template <typename Parse>
auto readName(const json& object, const std::string& key, Parse parse,
              const std::string& expected) {
    const json& v = require(object, key, key);
    try {
        return parse(readString(v, key));
    } catch (const ArgumentError&) {
        badField(key, v, expected);
    }
}

Rescale readRescale(const json& r) {
    const std::string expected = "[SLOPE, INTERCEPT], both finite, the slope not 0";
    if (!r.is_array() || r.size() != 2) badField("volume.rescale", r, expected);
    const Rescale rescale{readFinite(r[0], "volume.rescale"), readFinite(r[1], "volume.rescale")};
    if (rescale.slope == 0.0) badField("volume.rescale", r, expected);
    return rescale;
}

// The columns of the axes: the LPS directions of i, j and k.
json axesJson(const glm::dmat3& axes) {
    return json::array({vec3Json(axes[0]), vec3Json(axes[1]), vec3Json(axes[2])});
}

// Kept as written, so that the content hash of a header read back is the
// one it was written with; patientAxes only checks them.
glm::dmat3 readAxes(const json& v) {
    const std::string expected = "three perpendicular unit vectors, the LPS directions of i, j, k";
    if (!v.is_array() || v.size() != 3) badField("volume.axes", v, expected);
    std::array<glm::dvec3, 3> columns;
    for (size_t a = 0; a < 3; ++a) columns[a] = readVec3(v[a], "volume.axes");
    try {
        patientAxes(columns, "cloud header");
    } catch (const VolumeError&) {
        badField("volume.axes", v, expected);
    }
    for (const glm::dvec3& c : columns)
        if (std::abs(glm::length(c) - 1.0) > 1e-9) badField("volume.axes", v, expected);
    return glm::dmat3(columns[0], columns[1], columns[2]);
}

VolumeInfo readVolume(const json& j) {
    const json& v = requireObject(j, "volume");
    const std::string dimsText = "three positive integers with at most 2^48 voxels in all";
    const json& dims = require(v, "dims", "volume.dims");
    if (!dims.is_array() || dims.size() != 3) badField("volume.dims", dims, dimsText);
    VolumeInfo info;
    uint64_t voxels = 1;
    for (int a = 0; a < 3; ++a) {
        const std::optional<uint64_t> n = asUnsigned(dims[a]);
        if (!n || *n == 0 || __builtin_mul_overflow(voxels, *n, &voxels) ||
            voxels > (uint64_t(1) << 48))
            badField("volume.dims", dims, dimsText);
        info.dims[a] = static_cast<int64_t>(*n);
    }
    info.spacing = readVec3(require(v, "spacing", "volume.spacing"), "volume.spacing");
    if (info.spacing.x <= 0 || info.spacing.y <= 0 || info.spacing.z <= 0)
        badField("volume.spacing", v["spacing"], "three positive numbers (millimetres per voxel)");
    const json& type = require(v, "type", "volume.type");
    try {
        info.type = parseScalarType(readString(type, "volume.type"));
    } catch (const ArgumentError&) {
        badField("volume.type", type, "a sample type such as \"uint8\", \"uint16\" or \"float\"");
    }
    info.name = readString(require(v, "name", "volume.name"), "volume.name");
    if (v.contains("rescale")) info.rescale = readRescale(v["rescale"]);
    if (v.contains("axes")) info.axes = readAxes(v["axes"]);
    return info;
}

// Version 3 field: absent before version 3, required in it.
void readDensity(const json& j, CloudHeader& h) {
    if (h.formatVersion < 3) {
        if (j.contains("density"))
            badField("density", j["density"], "no such field before format version 3");
        return;
    }
    try {
        h.volume.density = densityFromJson(require(j, "density", "density"), "density");
    } catch (const ArgumentError& e) {
        throw CloudError(std::string("cloud header: field ") + e.what());
    }
}

PositionFrame readFrame(const json& j) {
    const json& v = requireObject(j, "frame");
    PositionFrame f;
    f.lo = readVec3(require(v, "lo", "frame.lo"), "frame.lo");
    f.hi = readVec3(require(v, "hi", "frame.hi"), "frame.hi");
    if (!(f.lo.x < f.hi.x && f.lo.y < f.hi.y && f.lo.z < f.hi.z))
        badField("frame", v, "\"lo\" below \"hi\" on every axis");
    return f;
}

std::vector<std::string> readAttributes(const json& j) {
    const json& v = require(j, "attributes", "attributes");
    if (!v.is_array()) badField("attributes", v, "an array of attribute names");
    std::vector<std::string> names;
    std::set<std::string> seen;
    for (const json& a : v) {
        std::string list;
        for (const auto& known : knownAttributes()) list += (list.empty() ? "" : ", ") + known;
        if (!a.is_string() || !isKnownAttribute(a.get<std::string>()))
            badField("attributes", a, "one of the known attributes (" + list + ")");
        if (!seen.insert(a.get<std::string>()).second)
            badField("attributes", a, "each attribute at most once");
        names.push_back(a.get<std::string>());
    }
    return names;
}

std::vector<uint32_t> readSchedule(const json& j, uint32_t chunkSamples) {
    const json& v = require(j, "chunkSchedule", "chunkSchedule");
    const std::string expected = "an array of at most " + std::to_string(kMaxScheduleEntries) +
                                 " chunk sizes from 1 to chunkSamples (" +
                                 std::to_string(chunkSamples) + ")";
    if (!v.is_array() || v.size() > kMaxScheduleEntries) badField("chunkSchedule", v, expected);
    std::vector<uint32_t> sizes;
    for (const json& n : v)
        sizes.push_back(uint32_t(readUnsigned(n, "chunkSchedule", 1, chunkSamples, expected)));
    return sizes;
}

// Version 2 fields: absent from version 1, required in version 2.
void readChunkLayout(const json& j, CloudHeader& h) {
    if (h.formatVersion < 2) {
        for (const char* key : {"chunkSchedule", "chunkCoding", "precision"})
            if (j.contains(key))
                badField(key, j[key], "no such field in format version 1 (it needs version 2)");
        return;
    }
    h.chunkSchedule = readSchedule(j, h.chunkSamples);
    h.chunkCoding = readName(j, "chunkCoding", parseCoding, "\"plain\" or \"set\"");
    if (h.chunkCoding == ChunkCoding::Plain) {
        if (j.contains("precision"))
            badField("precision", j["precision"], "no precision for plain chunks");
        return;
    }
    h.precision = readFinite(require(j, "precision", "precision"), "precision");
    if (const std::string why = PositionGrid::problem(h); !why.empty())
        badField("precision", j["precision"], "a usable precision: " + why);
}

constexpr std::string_view kKnownFields[] = {
    "formatVersion", "volume",          "volumeHash",  "method",        "kernel",
    "seed",          "sampleCount",     "totalMass",   "positions",     "frame",
    "attributes",    "chunkSamples",    "contentHash", "chunkSchedule", "chunkCoding",
    "precision",     "samplerRevision", "density",     "residual"};

bool isKnownField(std::string_view key) {
    for (std::string_view known : kKnownFields)
        if (key == known) return true;
    return false;
}

}  // namespace

std::string CloudHeader::contentHash() const {
    // nlohmann::json objects keep their keys sorted, so dump() is canonical.
    // Dims and spacing are included although the frame and the volume hash
    // imply most of them: a cache must never serve a cloud drawn for another
    // geometry.
    json identity = {
        {"formatVersion", formatVersion},
        {"volumeHash", volumeHash},
        {"volumeDims", volume.dims},
        {"volumeSpacing", vec3Json(volume.spacing)},
        {"method", methodName(method)},
        {"kernel", kernelName(kernel)},
        {"seed", seed},
        {"sampleCount", sampleCount},
        {"positions", encodingName(positions)},
        {"frame", frameJson(frame)},
        {"attributes", attributes},
        {"chunkSamples", chunkSamples},
    };
    // Clouds from before revisions were recorded keep their ids.
    if (samplerRevision > 0) identity["samplerRevision"] = samplerRevision;
    // Version-1 identities stay as they were, so version-1 ids do not change.
    if (formatVersion >= 2) {
        identity["chunkSchedule"] = chunkSchedule;
        identity["chunkCoding"] = codingName(chunkCoding);
        if (chunkCoding == ChunkCoding::Set) identity["precision"] = precision;
    }
    // The mapping's label names where it came from, not what it does.
    if (formatVersion >= 3) toJson(identity["density"], volume.density, false);
    // The axes turn every image; index-aligned ones keep the ids they had.
    if (!isIndexAligned(volume.axes)) identity["volumeAxes"] = axesJson(volume.axes);
    if (residual) identity["residual"] = residualJson(*residual);
    // Invalid UTF-8 (a volume hash from a careless caller) hashes as U+FFFD
    // rather than throwing.
    return hash128Hex(identity.dump(-1, ' ', false, json::error_handler_t::replace));
}

void to_json(json& j, const CloudHeader& h) {
    if (h.formatVersion < requiredFormatVersion(h))
        throw CloudError("cloud header: format version " + std::to_string(h.formatVersion) +
                         " cannot hold " +
                         (!h.volume.density.isIdentity()      ? "a density mapping"
                          : !isIndexAligned(h.volume.axes)    ? "patient axes"
                          : h.chunkCoding == ChunkCoding::Set ? "set-coded chunks"
                                                              : "a chunk schedule") +
                         "; set formatVersion to requiredFormatVersion(header) = " +
                         std::to_string(requiredFormatVersion(h)));
    j = json::object();
    for (const auto& [key, text] : h.extra) {
        if (isKnownField(key)) continue;  // the typed fields below are the truth
        try {
            j[key] = json::parse(text);
        } catch (const json::exception&) {
            throw ArgumentError("cloud header extra field '" + key +
                                "' does not hold valid JSON text: " + text);
        }
    }
    j["formatVersion"] = h.formatVersion;
    j["volume"] = {{"dims", h.volume.dims},
                   {"spacing", vec3Json(h.volume.spacing)},
                   {"type", scalarName(h.volume.type)},
                   {"name", h.volume.name}};
    if (!h.volume.rescale.isIdentity())
        j["volume"]["rescale"] = {h.volume.rescale.slope, h.volume.rescale.intercept};
    if (!isIndexAligned(h.volume.axes)) j["volume"]["axes"] = axesJson(h.volume.axes);
    j["volumeHash"] = h.volumeHash;
    j["method"] = methodName(h.method);
    j["kernel"] = kernelName(h.kernel);
    j["seed"] = h.seed;
    if (h.samplerRevision > 0) j["samplerRevision"] = h.samplerRevision;
    j["sampleCount"] = h.sampleCount;
    j["totalMass"] = h.totalMass;
    j["positions"] = encodingName(h.positions);
    j["frame"] = frameJson(h.frame);
    j["attributes"] = h.attributes;
    j["chunkSamples"] = h.chunkSamples;
    if (h.formatVersion >= 2) {
        j["chunkSchedule"] = h.chunkSchedule;
        j["chunkCoding"] = codingName(h.chunkCoding);
        if (h.chunkCoding == ChunkCoding::Set) j["precision"] = h.precision;
    }
    if (h.formatVersion >= 3) toJson(j["density"], h.volume.density, true);
    if (h.residual) j["residual"] = residualJson(*h.residual);
    j["contentHash"] = h.contentHash();
}

void from_json(const json& j, CloudHeader& h) {
    if (!j.is_object()) throw CloudError("cloud header: expected a JSON object, found " + shown(j));
    CloudHeader r;
    const std::string versionText =
        "a format version in 1.." + std::to_string(CloudHeader::kFormatVersion);
    r.formatVersion = static_cast<int>(readUnsigned(
        require(j, "formatVersion", "formatVersion"), "formatVersion", 1,
        CloudHeader::kFormatVersion, versionText + " (a newer one needs a newer mcvr)"));
    r.volume = readVolume(j);
    if (r.formatVersion < 3 && !isIndexAligned(r.volume.axes))
        badField("volume.axes", j["volume"]["axes"], "no such field before format version 3");
    r.volumeHash = readString(require(j, "volumeHash", "volumeHash"), "volumeHash");
    r.method = readName(j, "method", parseMethod, "\"mc\", \"qmc\" or \"hybrid\"");
    r.kernel = readName(j, "kernel", parseKernel, "\"box\", \"tent\" or \"bspline\"");
    r.seed =
        readUnsigned(require(j, "seed", "seed"), "seed", 0, UINT64_MAX, "a non-negative integer");
    if (j.contains("samplerRevision"))
        r.samplerRevision = static_cast<uint32_t>(readUnsigned(
            j["samplerRevision"], "samplerRevision", 1, UINT32_MAX, "a positive integer"));
    // 2^48 samples (1.7 PB of unorm16 positions) keeps every byte count in range.
    r.sampleCount = readUnsigned(require(j, "sampleCount", "sampleCount"), "sampleCount", 0,
                                 uint64_t(1) << 48, "an integer in [0, 2^48]");
    r.totalMass = readFinite(require(j, "totalMass", "totalMass"), "totalMass");
    if (r.totalMass < 0) badField("totalMass", j["totalMass"], "a non-negative number");
    r.positions = readName(j, "positions", parseEncoding, "\"unorm16\" or \"float32\"");
    r.frame = readFrame(j);
    r.attributes = readAttributes(j);
    r.chunkSamples = static_cast<uint32_t>(readUnsigned(require(j, "chunkSamples", "chunkSamples"),
                                                        "chunkSamples", 1, uint64_t(1) << 24,
                                                        "an integer in [1, 2^24 = 16777216]"));
    readChunkLayout(j, r);
    readDensity(j, r);
    if (j.contains("residual") && r.formatVersion < 3)
        badField("residual", j["residual"], "no such field before format version 3");
    if (j.contains("residual")) r.residual = readResidualFields(j["residual"]);
    for (const auto& [key, value] : j.items())
        if (!isKnownField(key)) r.extra[key] = value.dump();

    const std::string stored = readString(require(j, "contentHash", "contentHash"), "contentHash");
    const std::string computed = r.contentHash();
    if (stored != computed)
        throw CloudError("cloud header: field \"contentHash\" is \"" + stored +
                         "\" but the header's fields hash to \"" + computed +
                         "\": the header was edited or corrupted; regenerate the cloud");
    h = std::move(r);
}

}  // namespace mcvr
