// throttle-proxy --upstream PORT [--rate 10M] [--latency-ms 10] [--port P]:
// a slow link on loopback in front of a local server (throttle_proxy.h),
// until interrupted.

#include <csignal>
#include <cstdio>

#include "bench/throttle_proxy.h"
#include "core/util/arg_parser.h"
#include "core/util/error.h"
#include "core/util/parse.h"

namespace {

/// "10M", "1.5G", "64k" or "1000000": bits per second, suffixes in powers of ten.
double parseRate(const std::string& text) {
    const char last = text.empty() ? '\0' : text.back();
    const double scale = last == 'k' || last == 'K' ? 1e3
                         : last == 'M'              ? 1e6
                         : last == 'G'              ? 1e9
                                                    : 1;
    const std::string digits = scale == 1 ? text : text.substr(0, text.size() - 1);
    const double rate = mcvr::parseNumber(digits, "--rate") * scale;
    if (!(rate > 0)) throw mcvr::ArgumentError("--rate must be positive, not " + text);
    return rate;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace mcvr;
    try {
        ArgParser args(
            "throttle-proxy --upstream PORT [options]",
            "Forwards 127.0.0.1:--port to 127.0.0.1:--upstream through a token bucket of "
            "--rate bits per second\nand a one-way latency, each direction.");
        args.option("upstream", "PORT", "the server's port on 127.0.0.1");
        args.option("port", "PORT", "the port to listen on (0: any free one)", "0");
        args.option("rate", "BITS", "bits per second, each direction (K, M, G are powers of ten)",
                    "10M");
        args.option("latency-ms", "MS", "one-way latency in milliseconds", "10");
        if (!args.parse(argc, argv)) return 0;
        if (!args.has("upstream")) throw ArgumentError("--upstream PORT is required");
        bench::LinkShape shape;
        shape.bitsPerSecond = parseRate(args.get("rate"));
        shape.latency = std::chrono::microseconds(
            int64_t(1000.0 * parseNumber(args.get("latency-ms"), "--latency-ms")));
        // Blocked before the proxy's threads start, so that sigwait gets them.
        sigset_t signals;
        sigemptyset(&signals);
        sigaddset(&signals, SIGINT);
        sigaddset(&signals, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &signals, nullptr);
        bench::ThrottleProxy proxy(
            uint16_t(parseInteger(args.get("upstream"), "--upstream", 1, 65535)), shape,
            uint16_t(parseInteger(args.get("port"), "--port", 0, 65535)));
        std::printf("{\"event\":\"listening\",\"port\":%u}\n", proxy.port());
        std::fflush(stdout);
        int signal = 0;
        sigwait(&signals, &signal);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "throttle-proxy: %s\n", e.what());
        return 2;
    }
}
