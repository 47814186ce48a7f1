#include "server/http/cloud_params.h"

#include "core/shading/normal_pass.h"
#include "core/util/parse.h"
#include "server/http/query_parameter.h"

namespace mcvr::http {

std::string CloudParams::canonical() const {
    return "method=" + methodName(method) + "&kernel=" + kernelName(kernel) +
           "&samples=" + std::to_string(samples) + "&seed=" + std::to_string(seed) +
           (normals ? "&normals=1" : "");
}

std::vector<std::string> CloudParams::attributes() const {
    if (normals) return {kNormalAttribute};
    return {};
}

PreprocessOptions CloudParams::preprocessOptions() const {
    PreprocessOptions o;
    o.method = method;
    o.kernel = kernel;
    o.samples = samples;
    o.seed = seed;
    return o;
}

CloudParams parseCloudParams(const std::map<std::string, std::string>& query, uint64_t maxSamples,
                             const std::string& ignored) {
    CloudParams p;
    for (const auto& [key, value] : query) {
        if (key == "method") {
            p.method = parsedParameter(key, [&] { return parseMethod(value); });
        } else if (key == "kernel") {
            p.kernel = parsedParameter(key, [&] { return parseKernel(value); });
        } else if (key == "seed") {
            p.seed =
                parsedParameter(key, [&] { return uint64_t(parseInteger(value, "seed", 0, INT64_MAX)); });
        } else if (key == "samples") {
            p.samples = parsedParameter(key, [&] { return parseCount(value, "samples"); });
            if (p.samples > maxSamples)
                badParameter(key, value + " samples is more than this server's limit of " +
                                      formatCount(maxSamples) + " (--max-samples)");
        } else if (key == "normals") {
            if (value != "0" && value != "1") badParameter(key, "'" + value + "'; expected 0 or 1");
            p.normals = value == "1";
        } else if (key != ignored) {
            badParameter(key, "unknown; expected samples, method, kernel, seed, normals");
        }
    }
    p.samples = roundedSampleCount(p.method, p.samples);
    return p;
}

CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options,
                          const std::vector<std::string>& attributes) {
    CloudHeader h = cloudHeaderFor(volume, options);
    h.volumeHash = volumeHash;
    h.attributes = attributes;
    return h;
}

}  // namespace mcvr::http
