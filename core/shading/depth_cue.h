#pragma once
// Depth cueing of CONVENTIONS.md: a weight d(x) that fades samples with
// their distance along the view direction, so that near structures stand
// out. t is the signed distance from the origin along the view direction in
// units of the window radius R, so t = -1 is the near side of the bounding
// sphere and t = +1 the far side.

#include <string>

namespace mcvr {

enum class DepthCueKind {
    Off,          ///< d = 1
    Linear,       ///< d = (1 - t) / 2, clamped to [0, 1]
    Exponential,  ///< d = exp(-k (t + 1))
};

/// "off", "linear", "exp".
std::string depthCueName(DepthCueKind kind);
/// Parses "off", "linear" or "exp"; throws ArgumentError naming them.
DepthCueKind parseDepthCueKind(const std::string& name);

struct DepthCue {
    DepthCueKind kind = DepthCueKind::Off;
    double strength = 1.0;  ///< k of the exponential cue (>= 0)
};

/// d(t) for the cue.
double depthCueFactor(const DepthCue& cue, double t);

/// Throws ArgumentError for a negative or non-finite strength.
void validateDepthCue(const DepthCue& cue);

}  // namespace mcvr
