#pragma once
// What a rendered image shows. X-ray counts samples (one channel); depth is
// the depth-cued X-ray image, weights d(x) in one channel; shaded weights
// each sample by s_c(x) d(x) in three channels (R, G, B).

#include <string>

namespace mcvr {

enum class RenderMode { XRay, Shaded, Depth };

/// "xray", "shaded", "depth".
std::string renderModeName(RenderMode mode);
/// Parses one of those names; throws ArgumentError listing them.
RenderMode parseRenderMode(const std::string& name);
/// Channels of the mode's image: 3 for shaded, else 1.
inline int renderModeChannels(RenderMode mode) {
    return mode == RenderMode::Shaded ? 3 : 1;
}

}  // namespace mcvr
