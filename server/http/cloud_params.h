#pragma once
// The preprocessing parameters a cloud request names (samples, method,
// kernel, seed), checked and put in canonical form, and the identity of the
// cloud they describe: the header preprocess() would write, whose content
// hash is the cache key, known before a single sample is drawn.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/sampling/preprocess.h"

namespace mcvr::http {

/// What a request asks preprocessing for; the sample count is already
/// rounded for the method, so equal clouds have equal parameters.
struct CloudParams {
    SamplingMethod method = SamplingMethod::MonteCarlo;
    KernelType kernel = KernelType::Tent;
    uint64_t samples = uint64_t(1) << 24;
    uint64_t seed = kDefaultSeed;
    bool normals = false;  ///< with the normal attribute, as `preprocess --normals` makes it

    /// The per-sample attributes the cloud carries ({} or {"normal_oct16"}).
    std::vector<std::string> attributes() const;

    /// "method=mc&kernel=tent&samples=16777216&seed=20030101", then
    /// "&normals=1" for a cloud with normals.
    std::string canonical() const;
    /// The options of `mcvr-server preprocess` with the same defaults (64K
    /// chunks, unorm16 positions), so clouds made ahead match requests.
    PreprocessOptions preprocessOptions() const;
};

/// The parameters of a query: samples (default 16M; K, M, G suffixes), method
/// (mc), kernel (tent), seed, normals (0 or 1). Throws HttpError 400 "bad_parameter" naming the
/// parameter for a bad value, a sample count above `maxSamples`, or a
/// parameter it does not know. `ignored` names parameters other routes
/// share (such as "build") that are accepted without being parameters.
CloudParams parseCloudParams(const std::map<std::string, std::string>& query, uint64_t maxSamples,
                             const std::string& ignored = "build");

/// The header preprocess() writes for this volume and these options, then
/// the normal pass when `attributes` names it, less the total mass (which
/// the content hash does not cover).
CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes = {});

}  // namespace mcvr::http
