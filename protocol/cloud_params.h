#pragma once
// The one description of a cloud that the wire names: a volume, its
// preprocessing parameters (samples, method, kernel, seed, normals) and the
// cloud's chunk layout (chunk sizes, coding, and a precision or the images
// it is for), with one set of defaults and one check, shared by the
// stream's `stream` message, the /cloud route and the image routes. With
// the volume's content hash it is the key of the server's cloud cache:
// equal parameters name equal clouds.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/image_target.h"
#include "core/volume/density_mapping.h"

namespace mcvr::protocol {

/// Chunk sizes of the clouds the server builds when a request names none:
/// 4K samples first, doubling up to 16K. A stream sends whole chunks, so a
/// chunk is the finest step its frames can take: the first frame is one
/// chunk (a first image within a frame interval even at 1 Mbit/s), and a
/// 16K-sample chunk (about 31 KB set-coded) is what 1 Mbit/s carries in the
/// default 250 ms interval. Larger chunks code more compactly but make every
/// frame on such a link longer: finer frames on slow links cost some bytes
/// on every link (docs/cloud-format.md).
inline constexpr const char* kDefaultChunkSizes = "4K..16K";
/// Smallest chunk a request may ask for: smaller ones would make a chunk
/// index (8 bytes a chunk) larger than the samples it indexes are worth.
inline constexpr uint32_t kMinRequestChunkSamples = 256;

struct CloudParams {
    /// The volume's name in the server's catalogue. The stream names it
    /// here; the HTTP routes take it from their path.
    std::string volume;
    uint64_t samples = kDefaultCloudSamples;
    SamplingMethod method = SamplingMethod::MonteCarlo;
    KernelType kernel = KernelType::Tent;
    uint64_t seed = kDefaultSeed;
    /// With the normal attribute, which shaded images are drawn from
    /// (stream protocol version 2).
    bool normals = false;
    /// The largest image the cloud is for, from which the server derives
    /// the set-coding precision (precisionForImages); absent, `precision`
    /// holds (stream protocol version 2).
    std::optional<ImageTarget> image = std::nullopt;
    ChunkSizes chunks = ChunkSizes::parse(kDefaultChunkSizes, "chunks");
    ChunkCoding coding = ChunkCoding::Set;
    /// Set coding: the cell edge in voxels, unless `image` is given.
    double precision = kDefaultPrecision;
    /// How the volume's values become densities (stream protocol version 3);
    /// the identity leaves them as they are.
    DensityMapping density = {};

    /// K of a residual cloud (2, 4 or 8: a coarse grid of every K-th voxel
    /// and samples of the signed residuals, core/sampling/residual_preprocess.h),
    /// 0 for a plain one, kAutoResidual for whichever of them the server
    /// measures to need the fewest bytes (core/sampling/residual_choice.h)
    /// (stream protocol version 3).
    int residual = 0;
    static constexpr int kAutoResidual = -1;

    /// Whether the parameters use a field stream protocol version 1 lacks.
    bool needsVersion2() const { return normals || image.has_value(); }
    /// Whether they use a field stream protocol version 2 lacks.
    bool needsVersion3() const { return !density.isIdentity() || residual != 0; }
    /// The per-sample attributes the cloud carries ({} or {"normal_oct16"}).
    std::vector<std::string> attributes() const;
    /// "method=mc&kernel=tent&samples=16777216&seed=20030101", then
    /// "&normals=1" for a cloud with normals, "&residual=K" (or
    /// "&residual=auto") for a residual one, then the chunk layout
    /// ("&chunks=4K..16K&coding=set&precision=0.25", or
    /// "&size=512x512&max_zoom=1" in place of the precision), then
    /// "&density=" and the mapping's identity text when it is not the
    /// identity. The volume is not part of it.
    std::string canonical() const;
    bool operator==(const CloudParams&) const = default;
};

/// Why `params` cannot name a residual cloud, or "" when they can (or name
/// a plain one): K of 2, 4 or 8 or auto, the tent kernel, no normals.
std::string residualParamsProblem(const CloudParams& params);

/// "auto" or the factor, as the query and the stream spell `residual`.
std::string residualText(int residual);
/// K from "2", "4", "8", or kAutoResidual from "auto"; throws ArgumentError
/// naming `what` otherwise.
int parseResidual(const std::string& text, const std::string& what);
/// The same with "0" for the plain cloud, as the image routes take it
/// (their default may be a residual cloud, so plain must be nameable).
int parseResidualOrPlain(const std::string& text, const std::string& what);

/// The parameters with the sample count rounded for the method
/// (roundedSampleCount), so that equal clouds have equal parameters.
CloudParams rounded(CloudParams params);

/// Why `params`' chunk layout cannot be used, or "" when it can: chunks of
/// at least kMinRequestChunkSamples, a schedule chunkLayoutProblem accepts
/// and, for set coding, a precision PositionGrid takes.
std::string chunkParamsProblem(const CloudParams& params);

}  // namespace mcvr::protocol
