// mcvr-server serve --data DIR: the HTTP server (server/app) until SIGINT
// or SIGTERM, then a graceful shutdown and exit code 0.

#include <pthread.h>
#include <signal.h>

#include <cmath>

#include "core/util/arg_parser.h"
#include "core/util/error.h"
#include "core/util/parse.h"
#include "server/app/http_server.h"
#include "server/commands/commands.h"
#include "server/commands/render_serve_options.h"

namespace mcvr {
namespace {

std::chrono::milliseconds secondsOption(const ArgParser& args, const std::string& name) {
    const double s = parseNumber(args.get(name), "--" + name);
    if (!(s > 0.0) || s > 86400.0)
        throw ArgumentError("--" + name + ": " + args.get(name) +
                            " seconds; expected a time in (0, 86400]");
    return std::chrono::milliseconds(int64_t(std::ceil(s * 1000.0)));
}

void addServeOptions(ArgParser& args) {
    args.options({
        {"data", "DIR", "folder of volumes to serve (NRRD, MetaImage), searched recursively"},
        {"cache", "DIR", "folder of the cloud cache (may be shared by replicas)", "mcvr-cache"},
        {"bind", "ADDR", "address to listen on; 0.0.0.0 or :: to serve other machines",
         "127.0.0.1"},
        {"port", "N", "TCP port (0 picks a free one)", "8080"},
        {"public-url", "URL",
         "the URL clients reach the server by (http[s]://name[/path]): a name requests may use, "
         "and the start of IIIF ids"},
        {"allow-host", "NAME", "another name requests may call the server by (repeatable)"},
        {"allow-origin", "ORIGIN",
         "a site (http[s]://host[:port]) whose pages may open the WebSockets (repeatable)"},
        {"cors-origin", "ORIGIN",
         "a site (http[s]://host[:port]) whose pages may read the image API's answers, or * for "
         "every site (unguarded volumes only) (repeatable)"},
        {"tls-cert", "FILE",
         "certificate chain (PEM): serve HTTPS and WSS instead of HTTP and WS (with --tls-key)"},
        {"tls-key", "FILE", "the certificate's private key (PEM)"},
        {"threads", "N", "network threads", "2"},
        {"build-threads", "N", "cloud jobs run at once (each uses every core)", "1"},
        {"max-connections", "N", "open connections; more are answered 503", "256"},
        {"client-connections", "N",
         "open connections of one client address (0: no share; behind a proxy, let it share)",
         "32"},
        {"client-rate", "R", "requests a second of one client address, on average (0: no share)",
         "50"},
        {"client-burst", "N", "requests one client address may make at once beyond its rate",
         "100"},
        {"reserve-connections", "N",
         "connections beyond the limit and the shares that may ask only /healthz and /metrics",
         "16"},
        {"idle-timeout", "SEC", "keep-alive wait for the next request", "30"},
        {"read-timeout", "SEC", "time for a whole request once it has begun", "10"},
        {"write-timeout", "SEC", "time a response write may make no progress", "30"},
        {"header-limit", "BYTES", "largest request header (431 beyond)", "8192"},
        {"body-limit", "BYTES", "largest request body (413 beyond)", "16384"},
        {"job-queue", "N", "cloud jobs waiting for a worker (503 beyond)", "16"},
        {"max-samples", "N", "largest cloud a request may ask for", "64M"},
        {"cache-max-gb", "G",
         "disk budget of the clouds built in the cache, in GiB (least recently used evicted; "
         "0: none)",
         "20"},
        {"max-clouds-per-volume", "N",
         "clouds clients may have built of one volume besides the server's own (0: no limit)", "8"},
        {"volume-memory-mb", "MB",
         "memory for volumes held for builds, so that a new density mapping of one is\n"
         "sampled without reading its files (0: none)",
         "1024"},
        {"shutdown-timeout", "SEC", "wait for in-flight responses on shutdown", "10"},
        {"web", "DIR",
         "the web viewer's files (default: web/ next to the executable, else "
         "../share/mcvr/web)"},
    });
    args.flag("trust-proxy",
              "IIIF ids from the proxy's Forwarded or X-Forwarded-Proto/-Host, and the client "
              "shares by the client address it reports (Forwarded for=, X-Forwarded-For); behind a "
              "proxy only");
}

// What a request may make the cloud cache build and keep.
void cacheLimits(const ArgParser& args, server::HttpServerLimits& l) {
    l.maxSamples = parseCount(args.get("max-samples"), "--max-samples");
    const double gib = parseNumber(args.get("cache-max-gb"), "--cache-max-gb");
    if (!(gib >= 0.0 && gib <= double(1 << 24)))
        throw ArgumentError("--cache-max-gb " + args.get("cache-max-gb") +
                            ": expected GiB in [0, 16777216], 0 for no budget");
    l.cacheMaxBytes = uint64_t(gib * double(uint64_t(1) << 30));
    l.maxCloudsPerVolume = size_t(
        parseInteger(args.get("max-clouds-per-volume"), "--max-clouds-per-volume", 0, 1 << 20));
    l.volumeMemoryBytes =
        uint64_t(parseInteger(args.get("volume-memory-mb"), "--volume-memory-mb", 0, 1 << 30))
        << 20;
}

void tlsOptions(const ArgParser& args, server::ServerConfig& c) {
    const auto cert = args.find("tls-cert");
    const auto key = args.find("tls-key");
    if (cert.has_value() != key.has_value())
        throw ArgumentError(cert ? "--tls-cert needs --tls-key FILE, the certificate's key"
                                 : "--tls-key needs --tls-cert FILE, the certificate chain");
    if (!cert) return;
    c.tlsCert = *cert;
    c.tlsKey = *key;
}

server::ServerConfig serveConfig(const ArgParser& args) {
    server::ServerConfig c;
    if (!args.has("data")) throw ArgumentError("serve needs --data DIR, the folder of volumes");
    c.dataDir = args.get("data");
    c.cacheDir = args.get("cache");
    c.bind = args.get("bind");
    if (auto url = args.find("public-url")) c.publicUrl = *url;
    c.allowHosts = args.all("allow-host");
    c.allowOrigins = args.all("allow-origin");
    c.corsOrigins = args.all("cors-origin");
    c.trustProxy = args.has("trust-proxy");
    tlsOptions(args, c);
    c.port = uint16_t(parseInteger(args.get("port"), "--port", 0, 65535));
    c.ioThreads = int(parseInteger(args.get("threads"), "--threads", 1, 64));
    c.buildThreads = int(parseInteger(args.get("build-threads"), "--build-threads", 1, 64));
    server::HttpServerLimits& l = c.limits;
    l.maxConnections =
        int(parseInteger(args.get("max-connections"), "--max-connections", 1, 1 << 20));
    l.clientConnections =
        int(parseInteger(args.get("client-connections"), "--client-connections", 0, 1 << 20));
    l.clientRequestRate = parseNumber(args.get("client-rate"), "--client-rate");
    if (!(l.clientRequestRate >= 0.0) || l.clientRequestRate > 1e6)
        throw ArgumentError("--client-rate " + args.get("client-rate") +
                            ": expected requests a second in [0, 1e6], 0 for no share");
    l.clientRequestBurst =
        double(parseInteger(args.get("client-burst"), "--client-burst", 1, 1 << 20));
    l.reserveConnections =
        int(parseInteger(args.get("reserve-connections"), "--reserve-connections", 0, 1 << 16));
    l.idleTimeout = secondsOption(args, "idle-timeout");
    l.readTimeout = secondsOption(args, "read-timeout");
    l.writeTimeout = secondsOption(args, "write-timeout");
    l.headerLimit =
        uint32_t(parseInteger(args.get("header-limit"), "--header-limit", 256, 1 << 20));
    l.bodyLimit = uint64_t(parseInteger(args.get("body-limit"), "--body-limit", 0, 1 << 26));
    l.jobQueueLimit = size_t(parseInteger(args.get("job-queue"), "--job-queue", 1, 1 << 16));
    cacheLimits(args, l);
    l.shutdownTimeout = secondsOption(args, "shutdown-timeout");
    c.render = renderServeOptions(args);
    if (auto web = args.find("web")) {
        c.webDir = *web;
        if (!std::filesystem::is_regular_file(c.webDir / "index.html"))
            throw ArgumentError("--web " + *web +
                                ": no index.html there; give the folder holding the viewer's "
                                "files (server/web in the repository)");
    } else {
        std::error_code ec;
        const auto executable = std::filesystem::read_symlink("/proc/self/exe", ec);
        if (auto found = ec ? std::nullopt : server::WebAssets::find(executable)) c.webDir = *found;
    }
    return c;
}

}  // namespace

int runServe(int argc, char** argv) {
    ArgParser args(
        "mcvr-server serve --data DIR [--cache DIR] [--bind 127.0.0.1] [--port 8080]",
        "Serves every volume under DIR over HTTP (or HTTPS): metadata, clouds preprocessed on\n"
        "first request into the cache (or made ahead with `preprocess`), cloud bytes\n"
        "with Range and ETag support, and Prometheus metrics. One JSON log line per\n"
        "request on standard error. Stops gracefully on SIGINT or SIGTERM.");
    addServeOptions(args);
    addRenderServeOptions(args);
    if (!args.parse(argc, argv)) return 0;
    const server::ServerConfig config = serveConfig(args);

    // The signals are taken by sigwait below; blocking them first makes
    // every server thread inherit the mask, so none is interrupted.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    server::ServerLog log;
    server::HttpServer server(config, log);
    for (const auto& [path, why] : server.catalogue().skipped())
        log.event("volume_skipped", {{"path", path.string()}, {"why", why}});
    server.start();
    log.event("listening",
              {{"address", config.bind},
               {"scheme", server.secure() ? "https" : "http"},
               {"web", config.webDir.empty() ? std::string("none") : config.webDir.string()},
               {"port", server.port()},
               {"data", server.catalogue().root().string()},
               {"cache", config.cacheDir.string()},
               {"volumes", server.catalogue().list().size()}});
    int signal = 0;
    sigwait(&signals, &signal);
    log.event("shutdown", {{"signal", signal == SIGINT ? "SIGINT" : "SIGTERM"}});
    server.stop();
    log.event("stopped", {{"connections_total", server.metrics().http.connectionsTotal.load()}});
    return 0;
}

}  // namespace mcvr
