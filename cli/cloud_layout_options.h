#pragma once
// The options that say what a cloud is for and how its chunks are stored:
// --format, --precision, --for-size, --max-zoom and --chunk-schedule. The
// image target (--for-size, --max-zoom) is parsed on its own so that other
// needs derived from it (a sample budget) can share it.

#include <optional>
#include <string>

#include "core/cloud/image_target.h"
#include "core/sampling/preprocess.h"
#include "core/util/arg_parser.h"

namespace mcvr {

void addCloudLayoutOptions(ArgParser& args);

/// --for-size WxH [--max-zoom Z], when given.
std::optional<ImageTarget> imageTargetOption(const ArgParser& args);

/// Sets the format, chunk coding, precision and chunk sizes of `options`
/// for `volume`. Throws ArgumentError for contradictory options (a v2
/// option with --format v1, --precision with --for-size, --chunk with
/// --chunk-schedule).
void applyCloudLayoutOptions(const ArgParser& args, const VolumeInfo& volume,
                             PreprocessOptions& options);

/// One line for the preprocess summary: "v1, 16-bit positions, chunks of
/// 64K" or "v2, set-coded at 1/8 voxel (for 512x512 at zoom 1), chunks
/// 4K..64K".
std::string describeCloudLayout(const ArgParser& args, const PreprocessOptions& options);

/// A precision as people write it: "1/8", "1", "4".
std::string precisionText(double precision);

}  // namespace mcvr
