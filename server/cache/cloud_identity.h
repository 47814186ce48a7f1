#pragma once
// What the cache makes of a cloud's parameters: the options of
// preprocess() that draw it, and the identity of the cloud they describe,
// the header preprocess() would write, whose content hash is the cache key,
// known before a single sample is drawn.

#include <string>
#include <vector>

#include "core/cloud/cloud_header.h"
#include "core/sampling/preprocess.h"
#include "core/volume_io/open_volume.h"
#include "protocol/cloud_params.h"

namespace mcvr::server {

/// The options of `mcvr-server preprocess` that make the cloud `params`
/// names of `volume` (for the defaults: `--format v2 --chunk-schedule
/// 4K..16K`, whose precision is the same), so that clouds made ahead match
/// requests.
PreprocessOptions preprocessOptions(const protocol::CloudParams& params, const VolumeInfo& volume);

/// How the cache opens the volume for a cloud of `params`: through the
/// request's density mapping, so that every pass (the hash, the masses,
/// the samples, the normals) reads the densities the cloud is drawn from.
VolumeOpenOptions openOptions(const protocol::CloudParams& params);

/// The volume as a cloud of `params` describes it: `volume` with the
/// request's density mapping, as the source openOptions() opens reports it.
VolumeInfo mappedInfo(const VolumeInfo& volume, const protocol::CloudParams& params);

/// The header preprocess() writes for this volume and these options, then
/// the normal pass when `attributes` names it, less the total mass (which
/// the content hash does not cover).
CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes = {});

}  // namespace mcvr::server
