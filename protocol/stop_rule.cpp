#include "protocol/stop_rule.h"

#include <algorithm>
#include <cmath>

#include "core/cloud/residual_fields.h"
#include "core/image/image_quantization.h"
#include "protocol/json_fields.h"
#include "protocol/limits.h"

namespace mcvr::protocol {

namespace {

uint64_t budgetOf(const StopRule& rule, double varianceShare) {
    if (const auto* count = std::get_if<SampleCountStop>(&rule))
        return std::min(count->samples, kMaxSamples);
    const auto& target = std::get<TargetErrorStop>(rule);
    // The RMS error falls as 1/sqrt(M), so e gray levels take 1/e^2 times
    // the one-gray-level budget.
    const double oneLevel =
        double(samplesForOneGrayLevel({target.width, target.height}, target.brightness));
    const double budget =
        std::ceil(oneLevel * varianceShare / (target.grayLevels * target.grayLevels));
    return budget >= double(kMaxSamples) ? kMaxSamples : uint64_t(budget);
}

}  // namespace

uint64_t sampleBudget(const StopRule& rule) {
    return budgetOf(rule, 1.0);
}

uint64_t sampleBudget(const StopRule& rule, const CloudHeader& cloud) {
    if (!cloud.residual || !(cloud.residual->densityMass > 0.0)) return budgetOf(rule, 1.0);
    const double share = cloud.residual->residualMass() / cloud.residual->densityMass;
    const uint64_t budget = budgetOf(rule, share * share);
    // An error is only estimated, and the image only unbiased, once both
    // signs' chunks are in: a target is never met before.
    if (std::holds_alternative<TargetErrorStop>(rule))
        return std::max(budget, samplesForBothSigns(cloud));
    return budget;
}

void to_json(json& j, const StopRule& rule) {
    if (const auto* count = std::get_if<SampleCountStop>(&rule)) {
        j = {{"samples", count->samples}};
        return;
    }
    const auto& t = std::get<TargetErrorStop>(rule);
    j = {{"target_error", t.grayLevels},
         {"width", t.width},
         {"height", t.height},
         {"brightness", t.brightness}};
}

StopRule readStopRule(ObjectReader& r) {
    const json& j = r.value();
    const bool byCount = j.contains("samples");
    if (byCount == j.contains("target_error"))
        r.fail(
            "a stopping rule is either {\"samples\": N} or {\"target_error\": E, "
            "\"width\": W, \"height\": H, \"brightness\": B}; found " +
            shownJson(j));
    StopRule rule;
    if (byCount) {
        rule = SampleCountStop{r.count("samples", 1, kMaxSamples)};
    } else {
        TargetErrorStop t;
        t.grayLevels = r.number("target_error", kMinTargetErrorGray, kMaxTargetErrorGray);
        t.width = int(r.count("width", 1, kMaxStopImageSide));
        t.height = int(r.count("height", 1, kMaxStopImageSide));
        t.brightness = r.number("brightness", kMinBrightness, kMaxBrightness);
        rule = t;
    }
    r.finish();
    return rule;
}

void from_json(const json& j, StopRule& rule) {
    ObjectReader r(j, "stopping rule");
    rule = readStopRule(r);
}

}  // namespace mcvr::protocol
