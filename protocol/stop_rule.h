#pragma once
// When a stream may end: after a number of samples, or once an image of a
// given size and brightness needs no more (the paper's Eq. 17, scaled to a
// target RMS error). The client states it in `stream` and may change it
// with `set_stop`; the server stops sending at sampleBudget().

#include <cstdint>
#include <variant>

#include <nlohmann/json_fwd.hpp>

#include "core/cloud/cloud_header.h"

namespace mcvr::protocol {

class ObjectReader;

/// Stop after `samples` samples.
struct SampleCountStop {
    uint64_t samples = 0;
    bool operator==(const SampleCountStop&) const = default;
};

/// Stop when the worst-case RMS error of a `width` x `height` image at
/// brightness B is at most `grayLevels` gray levels (Eq. 17 with the error
/// scaled by 1/sqrt(M)). A client that tracks its own image's error
/// (estimatedRmsGray) may reach the target sooner and send `stop`.
struct TargetErrorStop {
    double grayLevels = 1.0;
    int width = 0;
    int height = 0;
    double brightness = 1.0 / 16.0;
    bool operator==(const TargetErrorStop&) const = default;
};

using StopRule = std::variant<SampleCountStop, TargetErrorStop>;

/// Samples the rule asks for: `samples`, or ceil(Eq. 17 / grayLevels^2),
/// at most kMaxSamples. The stream still ends at the end of the cloud.
uint64_t sampleBudget(const StopRule& rule);

/// The same for the stream of `cloud`: a residual cloud's target error
/// takes (D/F)^2 of the samples (its variance is the residual's), and at
/// least the prefix that holds both signs (samplesForBothSigns), a plain
/// cloud's what sampleBudget(rule) says.
uint64_t sampleBudget(const StopRule& rule, const CloudHeader& cloud);

/// {"samples": N} or {"target_error": E, "width": W, "height": H, "brightness": B}.
void to_json(nlohmann::json& j, const StopRule& rule);
/// Reads either form; a field of the other form, or both forms, is an error.
void from_json(const nlohmann::json& j, StopRule& rule);
/// The same, from the reader of a message's nested "stop" object, so that
/// errors name the message and the field path.
StopRule readStopRule(ObjectReader& reader);

}  // namespace mcvr::protocol
