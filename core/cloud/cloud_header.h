#pragma once
// What a point cloud is: the volume it was drawn from, how it was drawn, and
// how its samples are stored. It is the JSON header of a .mcpc file and the
// description a server sends before streaming chunks.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>

#include "core/cloud/residual_fields.h"
#include "core/sampling/kernel.h"
#include "core/volume/volume_info.h"

namespace mcvr {

enum class SamplingMethod { MonteCarlo, QuasiMonteCarlo, Hybrid };
std::string methodName(SamplingMethod m);  ///< "mc", "qmc", "hybrid"
SamplingMethod parseMethod(const std::string& name);

/// The seed used when none is given, so that default clouds are reproducible.
inline constexpr uint64_t kDefaultSeed = 20030101;
/// The samples a cloud holds when none are asked for: 16M, which keeps a
/// 256^2 X-ray image within about one gray level (Eq. 17).
inline constexpr uint64_t kDefaultCloudSamples = uint64_t(1) << 24;

/// The sample count a method produces for a request: Monte Carlo takes any
/// count; quasi-Monte Carlo and hybrid take M = 2^m - 1 (the base-2 ordering
/// of Sec. 6 needs it), with m the nearest on a log scale.
uint64_t roundedSampleCount(SamplingMethod method, uint64_t requested);

/// How sample positions are stored in a chunk.
enum class PositionEncoding {
    UNorm16,  ///< three uint16 per sample over the frame box (6 bytes)
    Float32,  ///< three float32 voxel-index coordinates (12 bytes)
};
std::string encodingName(PositionEncoding e);  ///< "unorm16", "float32"
PositionEncoding parseEncoding(const std::string& name);
/// Bytes of one stored position (6 or 12).
int positionBytes(PositionEncoding e);

/// How a chunk stores its samples.
enum class ChunkCoding {
    Plain,  ///< positions and attributes as stored, in generation order (version 1 layout)
    Set,    ///< a set on cells of `precision` voxels, sorted along a Morton curve (version 2)
};
std::string codingName(ChunkCoding c);  ///< "plain", "set"
ChunkCoding parseCoding(const std::string& name);

/// Cell edge of set-coded positions, in voxels, when none is asked for.
inline constexpr double kDefaultPrecision = 0.25;

/// The box in voxel-index coordinates (voxel (i,j,k) centred at (i,j,k))
/// over which positions are quantized: the support of the reconstruction,
/// [-r, n - 1 + r] per axis for a kernel of radius r.
struct PositionFrame {
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{1.0};

    static PositionFrame forSupport(const VolumeInfo& volume, KernelType kernel);
    /// Voxel-index coordinate of a stored uint16 value q on each axis.
    glm::dvec3 decode(const glm::dvec3& q) const { return lo + q * ((hi - lo) / 65535.0); }
};

/// Header of a point cloud. Every field is written to and read from the
/// file's JSON header; unknown top-level JSON fields are kept in `extra`, so
/// that a tool rewriting a header does not drop what a newer tool added.
struct CloudHeader {
    /// The newest format version this build reads and writes.
    static constexpr int kFormatVersion = 3;

    /// 1 unless the header needs version 2 or 3 (see requiredFormatVersion).
    int formatVersion = 1;
    /// dims, spacing, name of the source volume; its density mapping
    /// (version 3) and the file's own rescale, which the volume hash covers.
    VolumeInfo volume;
    std::string volumeHash;  ///< content hash of the source samples (hex)
    SamplingMethod method = SamplingMethod::MonteCarlo;
    KernelType kernel = KernelType::Tent;
    uint64_t seed = 0;
    /// Which definition of the method drew the samples (kSamplerRevision in
    /// core/sampling/preprocess.h when preprocess made the cloud); 0 for
    /// clouds from builds that did not record it. Part of the identity, so
    /// that a cache never serves a cloud the samplers no longer draw.
    uint32_t samplerRevision = 0;
    uint64_t sampleCount = 0;  ///< samples in the whole cloud
    double totalMass = 0.0;    ///< sum of voxel densities times voxel volume
    PositionEncoding positions = PositionEncoding::UNorm16;
    PositionFrame frame;
    std::vector<std::string> attributes;  ///< per-sample attributes, none for X-ray
    /// Samples per chunk after the chunkSchedule ones (the last chunk may hold fewer).
    uint32_t chunkSamples = 65536;
    /// Version 2: sizes of the first chunks, each at most chunkSamples, so that
    /// the first image of a stream arrives quickly; empty for equal chunks.
    std::vector<uint32_t> chunkSchedule;
    ChunkCoding chunkCoding = ChunkCoding::Plain;  ///< Set needs version 2
    /// Set coding: the edge of a position cell in voxels, a power of two.
    double precision = kDefaultPrecision;
    /// Version 3: the residual cloud's fields (residual_fields.h); absent
    /// for a plain cloud.
    std::optional<ResidualFields> residual;
    /// Unknown top-level fields: name -> the field's value as JSON text.
    std::map<std::string, std::string> extra;

    /// Identity of the cloud: a hash of the volume hash and every parameter
    /// that changes the samples. Two clouds with equal ids hold equal samples.
    /// 32 lower-case hex digits; the cache key and the cloud id on the wire.
    std::string contentHash() const;
};

/// The lowest format version that holds `h`: 3 with a density mapping or
/// residual samples, 2 with set coding or a chunk schedule, else 1 (which
/// older builds read).
int requiredFormatVersion(const CloudHeader& h);

/// Why the chunk fields of `h` cannot be used, or "" when they can:
/// chunkSamples from 1 to 2^24, at most kMaxScheduleEntries schedule entries
/// from 1 to chunkSamples, and for set coding a precision PositionGrid takes.
std::string chunkLayoutProblem(const CloudHeader& h);

/// The 128-bit hash contentHash() uses, as 32 lower-case hex digits: what
/// names anything derived from a cloud (an image, say) from its description.
/// Not cryptographic.
std::string hash128Hex(std::string_view text);

/// Writes every field, and "contentHash", as a readable JSON object.
void to_json(nlohmann::json& j, const CloudHeader& h);
/// Reads and validates a header: required fields present with the right
/// types, sizes in range, names known, "contentHash" equal to the fields'
/// hash. Throws CloudError naming the field and the value found.
void from_json(const nlohmann::json& j, CloudHeader& h);

}  // namespace mcvr
