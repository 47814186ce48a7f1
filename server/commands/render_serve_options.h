#pragma once
// serve's options for the image endpoints (server/render/render_limits.h):
// declared apart from the other serve options so that each group documents
// the part of the server it sets.

#include "core/util/arg_parser.h"
#include "server/render/render_limits.h"

namespace mcvr {

/// --render-max-pixels, --render-cloud-samples, --render-concurrency,
/// --render-queue, --render-deadline, --render-frame-interval, --image-cache,
/// --tokens.
void addRenderServeOptions(ArgParser& args);
/// Throws ArgumentError naming the option for a value out of range.
server::RenderLimits renderServeOptions(const ArgParser& args);

}  // namespace mcvr
