#pragma once
// The preprocessing parameters a cloud request names (samples, method,
// kernel, seed, normals, chunk sizes, chunk coding and its precision),
// checked and put in canonical form, and the identity of the cloud they
// describe: the header preprocess() would write, whose content hash is the
// cache key, known before a single sample is drawn.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_header.h"
#include "core/cloud/image_target.h"
#include "core/sampling/preprocess.h"

namespace mcvr::server {

/// Chunk sizes of the clouds the server builds when a request names none:
/// 4K samples first, doubling up to 16K. A stream sends whole chunks, so a
/// chunk is the finest step its frames can take: the first frame is one
/// chunk (a first image within a frame interval even at 1 Mbit/s), and a
/// 16K-sample chunk (about 31 KB set-coded) is what 1 Mbit/s carries in the
/// default 250 ms interval. Larger chunks code more compactly (a 64K cap
/// makes engine's 16M cloud for 256² 27.6 MB where this one is 32.5 MB,
/// 1.64 bytes a sample against 1.94) but made every frame on such a link
/// 0.86 s: finer frames on slow links cost 18 % more bytes on every link.
inline constexpr const char* kDefaultChunkSizes = "4K..16K";
/// Smallest chunk a request may ask for: smaller ones would make a chunk
/// index (8 bytes a chunk) larger than the samples it indexes are worth.
inline constexpr uint32_t kMinRequestChunkSamples = 256;

/// What a request asks preprocessing for; the sample count is already
/// rounded for the method, so equal clouds have equal parameters.
struct CloudParams {
    SamplingMethod method = SamplingMethod::MonteCarlo;
    KernelType kernel = KernelType::Tent;
    uint64_t samples = uint64_t(1) << 24;
    uint64_t seed = kDefaultSeed;
    bool normals = false;  ///< with the normal attribute, as `preprocess --normals` makes it
    ChunkSizes chunks = ChunkSizes::parse(kDefaultChunkSizes, "chunks");
    ChunkCoding coding = ChunkCoding::Set;
    /// Set coding: the cell edge in voxels, unless `image` is given, from
    /// which the precision follows (precisionForImages) for the volume.
    double precision = kDefaultPrecision;
    std::optional<ImageTarget> image;

    /// The per-sample attributes the cloud carries ({} or {"normal_oct16"}).
    std::vector<std::string> attributes() const;

    /// "method=mc&kernel=tent&samples=16777216&seed=20030101", then
    /// "&normals=1" for a cloud with normals, then the chunk layout
    /// ("&chunks=4K..16K&coding=set&precision=0.25", or "&size=512x512&max_zoom=1"
    /// in place of the precision).
    std::string canonical() const;
    /// The options of `mcvr-server preprocess` that make this cloud of
    /// `volume` (for the defaults: `--format v2 --chunk-schedule 4K..16K`,
    /// whose precision is the same), so that clouds made ahead match requests.
    PreprocessOptions preprocessOptions(const VolumeInfo& volume) const;
};

/// The parameters of a query: samples (default 16M; K, M, G suffixes), method
/// (mc), kernel (tent), seed, normals (0 or 1), chunks (4K..16K, the forms of
/// `preprocess --chunk-schedule`), coding (set or plain), precision (a power
/// of two, 1/4 by default) or size (WxH) with max_zoom (1). Throws HttpError
/// 400 "bad_parameter" naming the parameter for a bad value, a sample count
/// above `maxSamples`, or a parameter it does not know. `ignored` names
/// parameters other routes share (such as "build") that are accepted without
/// being parameters.
CloudParams parseCloudParams(const std::map<std::string, std::string>& query, uint64_t maxSamples,
                             const std::string& ignored = "build");

/// Why `params`' chunk layout cannot be used, or "" when it can: chunks of
/// at least kMinRequestChunkSamples, a schedule chunkLayoutProblem accepts
/// and, for set coding, a precision PositionGrid takes.
std::string chunkParamsProblem(const CloudParams& params);

/// The header preprocess() writes for this volume and these options, then
/// the normal pass when `attributes` names it, less the total mass (which
/// the content hash does not cover).
CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes = {});

}  // namespace mcvr::server
