#include "core/shading/render_mode.h"

#include "core/util/error.h"

namespace mcvr {

std::string renderModeName(RenderMode mode) {
    switch (mode) {
        case RenderMode::XRay:
            return "xray";
        case RenderMode::Shaded:
            return "shaded";
        case RenderMode::Depth:
            return "depth";
    }
    return "unknown";
}

RenderMode parseRenderMode(const std::string& name) {
    if (name == "xray") return RenderMode::XRay;
    if (name == "shaded") return RenderMode::Shaded;
    if (name == "depth") return RenderMode::Depth;
    throw ArgumentError("unknown render mode '" + name + "': expected xray, shaded or depth");
}

}  // namespace mcvr
