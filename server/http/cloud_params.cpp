#include "server/http/cloud_params.h"

#include "core/util/parse.h"
#include "server/http/json_error.h"

namespace mcvr::http {
namespace {

[[noreturn]] void badParameter(const std::string& name, const std::string& message) {
    throw HttpError(beast_http::status::bad_request, "bad_parameter",
                    "parameter '" + name + "': " + message);
}

// Core parsers name the option in their messages; wrap the others so that
// every message names the query parameter.
template <typename F>
auto parsed(const std::string& name, F&& f) {
    try {
        return f();
    } catch (const HttpError&) {
        throw;
    } catch (const Error& e) {
        badParameter(name, e.what());
    }
}

}  // namespace

std::string CloudParams::canonical() const {
    return "method=" + methodName(method) + "&kernel=" + kernelName(kernel) +
           "&samples=" + std::to_string(samples) + "&seed=" + std::to_string(seed);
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
            p.method = parsed(key, [&] { return parseMethod(value); });
        } else if (key == "kernel") {
            p.kernel = parsed(key, [&] { return parseKernel(value); });
        } else if (key == "seed") {
            p.seed =
                parsed(key, [&] { return uint64_t(parseInteger(value, "seed", 0, INT64_MAX)); });
        } else if (key == "samples") {
            p.samples = parsed(key, [&] { return parseCount(value, "samples"); });
            if (p.samples > maxSamples)
                badParameter(key, value + " samples is more than this server's limit of " +
                                      formatCount(maxSamples) + " (--max-samples)");
        } else if (key != ignored) {
            badParameter(key, "unknown; expected samples, method, kernel, seed");
        }
    }
    p.samples = roundedSampleCount(p.method, p.samples);
    return p;
}

CloudHeader cloudIdentity(const VolumeInfo& volume, const std::string& volumeHash,
                          const PreprocessOptions& options) {
    CloudHeader h = cloudHeaderFor(volume, options);
    h.volumeHash = volumeHash;
    return h;
}

}  // namespace mcvr::http
