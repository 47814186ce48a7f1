#include "core/cloud/residual_fields.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_header.h"
#include "core/util/error.h"

namespace mcvr {

using nlohmann::json;

json residualJson(const ResidualFields& r) {
    return {{"factor", r.factor},
            {"fit", r.fit},
            {"densityMass", r.densityMass},
            {"positiveMass", r.positiveMass},
            {"negativeMass", r.negativeMass}};
}

namespace {

[[noreturn]] void badResidual(const std::string& key, const json& v, const std::string& expected) {
    throw CloudError("cloud header: field \"residual." + key + "\" is " + v.dump() + ", expected " +
                     expected);
}

double readMass(const json& j, const char* key) {
    if (!j.contains(key))
        throw CloudError(std::string("cloud header: missing \"residual.") + key + "\"");
    const json& v = j[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0.0)
        badResidual(key, v, "a finite non-negative number");
    return v.get<double>();
}

}  // namespace

ResidualFields readResidualFields(const json& j) {
    if (!j.is_object()) badResidual("", j, "an object");
    ResidualFields r;
    const json factor = j.value("factor", json());
    if (!factor.is_number_integer() || (factor != 2 && factor != 4 && factor != 8))
        badResidual("factor", factor, "2, 4 or 8");
    r.factor = factor.get<int>();
    const json fit = j.value("fit", json());
    if (!fit.is_string() || (fit != "tent" && fit != "block"))
        badResidual("fit", fit, "\"tent\" or \"block\"");
    r.fit = fit.get<std::string>();
    r.densityMass = readMass(j, "densityMass");
    r.positiveMass = readMass(j, "positiveMass");
    r.negativeMass = readMass(j, "negativeMass");
    return r;
}

std::vector<int> residualChunkSigns(const CloudHeader& header) {
    if (!header.residual) return {};
    const ResidualFields& r = *header.residual;
    const uint64_t chunks = chunkCount(header);
    std::vector<int> signs(chunks, r.positiveMass > 0.0 ? 1 : -1);
    if (r.positiveMass <= 0.0 || r.negativeMass <= 0.0) return signs;
    const double share = r.positiveMass / r.residualMass();
    double positive = 0.0, total = 0.0;
    for (uint64_t c = 0; c < chunks; ++c) {
        const double n = chunkSampleCount(header, c);
        const double target = share * (total + n);
        const bool plus =
            c == 0 || (c > 1 && std::abs(positive + n - target) <= std::abs(positive - target));
        signs[c] = plus ? 1 : -1;
        if (plus) positive += n;
        total += n;
    }
    return signs;
}

SignedCounts residualPrefixCounts(const CloudHeader& header, uint64_t samples) {
    SignedCounts counts;
    const std::vector<int> signs = residualChunkSigns(header);
    for (uint64_t c = 0; c < signs.size(); ++c) {
        const uint64_t first = firstSampleOfChunk(header, c);
        if (first >= samples) break;
        const uint64_t n = std::min<uint64_t>(samples, firstSampleOfChunk(header, c + 1)) - first;
        (signs[c] > 0 ? counts.positive : counts.negative) += n;
    }
    return counts;
}

uint64_t samplesForBothSigns(const CloudHeader& header) {
    if (!header.residual) return 0;
    const std::vector<int> signs = residualChunkSigns(header);
    for (size_t c = 1; c < signs.size(); ++c)
        if (signs[c] != signs[0]) return firstSampleOfChunk(header, c) + 1;
    return 0;
}

}  // namespace mcvr
