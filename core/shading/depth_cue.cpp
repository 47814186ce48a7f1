#include "core/shading/depth_cue.h"

#include <algorithm>
#include <cmath>

#include "core/util/error.h"

namespace mcvr {

std::string depthCueName(DepthCueKind kind) {
    switch (kind) {
        case DepthCueKind::Off:
            return "off";
        case DepthCueKind::Linear:
            return "linear";
        case DepthCueKind::Exponential:
            return "exp";
    }
    return "unknown";
}

DepthCueKind parseDepthCueKind(const std::string& name) {
    if (name == "off") return DepthCueKind::Off;
    if (name == "linear") return DepthCueKind::Linear;
    if (name == "exp") return DepthCueKind::Exponential;
    throw ArgumentError("unknown depth cue '" + name + "': expected linear, exp or off");
}

double depthCueFactor(const DepthCue& cue, double t) {
    switch (cue.kind) {
        case DepthCueKind::Off:
            return 1.0;
        case DepthCueKind::Linear:
            return std::clamp(0.5 * (1.0 - t), 0.0, 1.0);
        case DepthCueKind::Exponential:
            return std::exp(-cue.strength * (t + 1.0));
    }
    return 1.0;
}

void validateDepthCue(const DepthCue& cue) {
    if (!(cue.strength >= 0.0) || !std::isfinite(cue.strength))
        throw ArgumentError("depth-cue strength " + std::to_string(cue.strength) +
                            ": expected a finite number >= 0 (k in d = exp(-k (t + 1)))");
}

}  // namespace mcvr
