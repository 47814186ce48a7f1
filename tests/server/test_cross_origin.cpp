// Pages of other sites and the image API: CorsPolicy's headers and
// preflights on their own, a proxy's Forwarded and X-Forwarded- headers, the
// escaping of IIIF identifiers, then a real server on loopback whose render,
// progressive stream and IIIF answers carry the CORS headers each request
// earns, whose OPTIONS preflights pass the Host check and the shares and
// render nothing, and whose IIIF ids follow a trusted proxy.

#include "server/net/policy/cors_policy.h"

#include "core/util/error.h"
#include "server/net/json_error.h"
#include "server/net/policy/forwarded.h"
#include "server/net/policy/host_policy.h"
#include "server/net/request_target.h"
#include "tests/server/render_fixture.h"

namespace mcvr::test {
namespace {

using server::CorsPolicy;
using Audience = CorsPolicy::Audience;
using Fallback = CorsPolicy::Fallback;

constexpr const char* kPage = "http://page.example:8000";
constexpr const char* kExposed = "X-Samples, X-Estimated-RMSE, ETag, Retry-After";

CorsPolicy::Rule rule(Audience audience, Fallback fallback = Fallback::None) {
    return {audience, fallback, kExposed};
}

std::string field(const server::beast_http::fields& f, server::beast_http::field name) {
    const auto it = f.find(name);
    return it == f.end() ? "-" : std::string(it->value());
}

std::string allowOrigin(const CorsPolicy& p, const std::string& origin, const CorsPolicy::Rule& r) {
    return field(p.headers(origin, r), server::beast_http::field::access_control_allow_origin);
}

std::string vary(const CorsPolicy& p, const std::string& origin, const CorsPolicy::Rule& r) {
    return field(p.headers(origin, r), server::beast_http::field::vary);
}

TEST(CorsPolicy, NamedOriginsReadWhatTheyNameAndOthersNothing) {
    const CorsPolicy p({"HTTP://Page.Example:8000", "https://other.example"});
    for (const Audience a : {Audience::Public, Audience::Guarded}) {
        EXPECT_EQ(allowOrigin(p, kPage, rule(a)), kPage);
        EXPECT_EQ(allowOrigin(p, "https://other.example", rule(a)), "https://other.example");
        for (const char* origin : {"http://evil.example", "http://page.example", "null", "",
                                   "http://page.example:8000/x", "https://page.example:8000"})
            EXPECT_EQ(allowOrigin(p, origin, rule(a)), "-") << origin;
        // The answer differs by origin, with or without one in the request.
        EXPECT_EQ(vary(p, kPage, rule(a)), "Origin");
        EXPECT_EQ(vary(p, "", rule(a)), "Origin");
    }
    const auto h = p.headers(kPage, rule(Audience::Public));
    EXPECT_EQ(field(h, server::beast_http::field::access_control_expose_headers), kExposed);
    EXPECT_EQ(field(p.headers("http://evil.example", rule(Audience::Public)),
                    server::beast_http::field::access_control_expose_headers),
              "-");
}

TEST(CorsPolicy, StarSharesPublicAnswersOnlyAndNeverNamesAGuardedOnesOrigin) {
    const CorsPolicy star({"*"});
    EXPECT_EQ(allowOrigin(star, kPage, rule(Audience::Public)), "*");
    EXPECT_EQ(allowOrigin(star, "", rule(Audience::Public)), "*");
    EXPECT_EQ(vary(star, kPage, rule(Audience::Public)), "-") << "the same answer for everyone";
    EXPECT_EQ(allowOrigin(star, kPage, rule(Audience::Guarded)), "-");
    const CorsPolicy both({"*", kPage});
    EXPECT_EQ(allowOrigin(both, "http://evil.example", rule(Audience::Public)), "*");
    EXPECT_EQ(allowOrigin(both, kPage, rule(Audience::Guarded)), kPage);
    EXPECT_EQ(allowOrigin(both, "http://evil.example", rule(Audience::Guarded)), "-");
    EXPECT_EQ(vary(both, "http://evil.example", rule(Audience::Guarded)), "Origin");
}

TEST(CorsPolicy, TheAnyOriginFallbackHoldsOnlyWithoutConfiguredOrigins) {
    const CorsPolicy none;
    EXPECT_EQ(allowOrigin(none, kPage, rule(Audience::Public, Fallback::AnyOrigin)), "*");
    EXPECT_EQ(allowOrigin(none, "", rule(Audience::Public, Fallback::AnyOrigin)), "*");
    EXPECT_EQ(allowOrigin(none, kPage, rule(Audience::Guarded, Fallback::AnyOrigin)), "-");
    EXPECT_EQ(allowOrigin(none, kPage, rule(Audience::Public)), "-");
    EXPECT_EQ(vary(none, kPage, rule(Audience::Public)), "-");
    const CorsPolicy named({kPage});
    EXPECT_EQ(
        allowOrigin(named, "http://evil.example", rule(Audience::Public, Fallback::AnyOrigin)),
        "-");
    EXPECT_EQ(allowOrigin(named, kPage, rule(Audience::Public, Fallback::AnyOrigin)), kPage);
}

server::Request preflightOf(const std::string& origin, const std::string& method = "GET") {
    server::Request r{server::beast_http::verb::options, "/x", 11};
    if (!origin.empty()) r.set(server::beast_http::field::origin, origin);
    if (!method.empty()) r.set(server::beast_http::field::access_control_request_method, method);
    r.set(server::beast_http::field::access_control_request_headers, "authorization");
    return r;
}

int statusOf(const server::Response& r) {
    return int(server::responseStatus(r));
}

std::string header(const server::Response& r, server::beast_http::field name) {
    return std::visit(
        [&](const auto& m) {
            const auto it = m.find(name);
            return it == m.end() ? std::string("-") : std::string(it->value());
        },
        r);
}

TEST(CorsPolicy, PreflightsAre204ForOriginsThatMayReadAnd403WithoutCorsHeadersElse) {
    namespace f = server::beast_http;
    const CorsPolicy p({kPage, "*"});
    const server::Response ok = p.preflight(preflightOf(kPage), rule(Audience::Guarded));
    EXPECT_EQ(statusOf(ok), 204);
    EXPECT_EQ(header(ok, f::field::access_control_allow_origin), kPage);
    EXPECT_EQ(header(ok, f::field::access_control_allow_methods), "GET, HEAD");
    EXPECT_NE(header(ok, f::field::access_control_allow_headers).find("Authorization"),
              std::string::npos);
    EXPECT_EQ(header(ok, f::field::access_control_max_age), "600");
    EXPECT_EQ(header(ok, f::field::vary), "Origin");
    EXPECT_EQ(header(ok, f::field::content_length), "-") << "a 204 has no body to measure";

    const server::Response refused =
        p.preflight(preflightOf("http://evil.example"), rule(Audience::Guarded));
    EXPECT_EQ(statusOf(refused), 403);
    EXPECT_EQ(header(refused, f::field::access_control_allow_origin), "-");
    const auto body = std::get<server::StringResponse>(refused).body();
    EXPECT_NE(body.find("forbidden_origin"), std::string::npos);
    EXPECT_NE(body.find("--cors-origin *"), std::string::npos) << body;

    EXPECT_EQ(header(p.preflight(preflightOf("http://evil.example"), rule(Audience::Public)),
                     f::field::access_control_allow_origin),
              "*");
    const server::Response put = p.preflight(preflightOf(kPage, "PUT"), rule(Audience::Public));
    EXPECT_EQ(statusOf(put), 405);
    EXPECT_EQ(header(put, f::field::access_control_allow_origin), "-");
    const server::Response plain = p.preflight(preflightOf("", ""), rule(Audience::Public));
    EXPECT_EQ(statusOf(plain), 204);
    EXPECT_EQ(header(plain, f::field::allow), "GET, HEAD, OPTIONS");
}

TEST(CorsPolicy, BadOriginsNameTheOption) {
    for (const char* origin : {"page.example", "ftp://a.example", "http://a.example/page", "**"}) {
        try {
            CorsPolicy p({origin});
            ADD_FAILURE() << origin << " was taken";
        } catch (const ArgumentError& e) {
            EXPECT_NE(std::string(e.what()).find("--cors-origin " + std::string(origin)),
                      std::string::npos);
        }
    }
}

// ---- proxies and ids ----------------------------------------------------------

server::Request withHeaders(const HeaderList& headers) {
    server::Request r{server::beast_http::verb::get, "/", 11};
    for (const auto& [k, v] : headers) r.insert(k, v);
    return r;
}

TEST(Forwarded, TheLastProxysWordCounts) {
    auto o = server::forwardedOrigin(withHeaders(
        {{"Forwarded", "for=1.2.3.4;proto=http;host=spoofed.example"},
         {"Forwarded", "for=10.0.0.1;Proto=HTTPS;Host=\"images.example:8443\", for=\"[::1]\""},
         {"X-Forwarded-Proto", "http"}}));
    // The last element names neither: the fields come from the X- headers.
    EXPECT_EQ(o.proto, "http");
    EXPECT_EQ(o.host, "");
    o = server::forwardedOrigin(
        withHeaders({{"Forwarded", "for=1.2.3.4;proto=http;host=spoofed.example"},
                     {"Forwarded", "for=10.0.0.1;Proto=HTTPS;Host=\"images.example:8443\""}}));
    EXPECT_EQ(o.proto, "HTTPS");
    EXPECT_EQ(o.host, "images.example:8443");
    EXPECT_STREQ(o.hostHeader, "Forwarded");
    o = server::forwardedOrigin(
        withHeaders({{"X-Forwarded-Proto", "http, https"},
                     {"X-Forwarded-Host", "spoofed.example, images.example"}}));
    EXPECT_EQ(o.proto, "https");
    EXPECT_EQ(o.host, "images.example");
    o = server::forwardedOrigin(withHeaders({}));
    EXPECT_EQ(o.proto + o.host, "");
}

std::string baseOf(const server::HostPolicy& p, const HeaderList& headers, bool secure = false) {
    try {
        return p.baseUrl(withHeaders(headers), secure);
    } catch (const server::HttpError& e) {
        return std::to_string(int(e.status()));
    }
}

TEST(HostPolicy, ATrustedProxyNamesTheBaseUrlWithinTheHostRules) {
    server::HostPolicy::Options o;
    o.allowHosts = {"images.example"};
    o.trustProxy = true;
    const server::HostPolicy p(o);
    EXPECT_EQ(baseOf(p, {{"Host", "mcvr:8080"},
                         {"X-Forwarded-Proto", "https"},
                         {"X-Forwarded-Host", "images.example"}}),
              "https://images.example");
    EXPECT_EQ(baseOf(p, {{"Host", "127.0.0.1:8080"}, {"Forwarded", "proto=https"}}),
              "https://127.0.0.1:8080");
    EXPECT_EQ(baseOf(p, {{"Host", "127.0.0.1"}, {"X-Forwarded-Host", "evil.example"}}), "421");
    EXPECT_EQ(baseOf(p, {{"Host", "127.0.0.1"}, {"X-Forwarded-Host", "a\"b<c>"}}), "400");
    EXPECT_EQ(baseOf(p, {{"Host", "127.0.0.1"}, {"X-Forwarded-Proto", "javascript"}}), "400");
    EXPECT_EQ(baseOf(p, {{"Host", "127.0.0.1"}}, true), "https://127.0.0.1");
    // Without --trust-proxy a client's X-Forwarded- headers are nobody's word.
    const server::HostPolicy untrusting;
    EXPECT_EQ(baseOf(untrusting, {{"Host", "127.0.0.1:9"},
                                  {"X-Forwarded-Proto", "https"},
                                  {"X-Forwarded-Host", "evil.example"}}),
              "http://127.0.0.1:9");
    EXPECT_EQ(baseOf(untrusting, {}), "http://localhost");
}

TEST(PercentEncodeSegment, EveryNameReadsBackAsItselfFromAValidUrl) {
    const std::vector<std::string> names = {
        "engine,30,20",  "head ct,0,0",          "100%,1,2",
        "a#b?c,0,0",     "t\xc3\xaate,0,0",      "x@y:z,1e1,-5",
        "tab\there,0,0", "quote\"<>{}|^`[],0,0", std::string("\x01\x7f\xff", 3)};
    for (const std::string& name : names) {
        const std::string segment = server::percentEncodeSegment(name);
        for (const char c : segment) {
            const bool plain = std::isalnum(static_cast<unsigned char>(c)) ||
                               std::string_view("-._~!$&'()*+,;=:%").find(c) != std::string::npos;
            EXPECT_TRUE(plain) << "'" << c << "' in " << segment;
        }
        const auto target = server::parseTarget("/iiif/3/" + segment + "/info.json");
        ASSERT_EQ(target.segments.size(), 4u) << segment;
        EXPECT_EQ(target.segments[2], name) << segment;
    }
    EXPECT_EQ(server::percentEncodeSegment("engine,30,20"), "engine,30,20");
    EXPECT_EQ(server::percentEncodeSegment("a b#%"), "a%20b%23%25");
}

// ---- on loopback ----------------------------------------------------------------

class CrossOrigin : public RenderFixture {
  protected:
    void SetUp() override {
        RenderFixture::SetUp();
        useTokens(R"({"volumes": {"blob": ["s3cret"]}})");
    }
    HeaderList from(const std::string& origin, bool token = false) {
        HeaderList h{{"Origin", origin}};
        if (token) h.push_back({"Authorization", "Bearer s3cret"});
        return h;
    }
    HttpReply options(const std::string& target, const HeaderList& headers) {
        return httpRequest(port, target, headers, bhttp::verb::options);
    }
    // A preflight for a GET, with a token (Authorization) or without.
    HeaderList preflight(const std::string& origin, bool token = true) {
        HeaderList h{{"Origin", origin}, {"Access-Control-Request-Method", "GET"}};
        h.push_back({"Access-Control-Request-Headers",
                     token ? "accept, Authorization" : "accept, if-none-match"});
        return h;
    }
};

TEST_F(CrossOrigin, RenderAnswersCarryTheOriginTheyEarnErrorsIncluded) {
    corsOrigins = {kPage};
    startServer();
    const HttpReply open = render("width=16&height=16", from(kPage), "cube");
    ASSERT_EQ(open.status, 200) << open.body;
    EXPECT_EQ(open.header("access-control-allow-origin"), kPage);
    EXPECT_EQ(open.header("access-control-expose-headers"), kExposed);
    EXPECT_EQ(open.header("vary"), "Accept, Origin");
    EXPECT_FALSE(open.header("x-estimated-rmse").empty());
    const HttpReply other = render("width=16&height=16", from("http://evil.example"), "cube");
    EXPECT_EQ(other.status, 200) << "CORS decides what a page reads, not what is served";
    EXPECT_EQ(other.header("access-control-allow-origin"), "");
    EXPECT_EQ(other.header("vary"), "Accept, Origin");

    const HttpReply guarded = render("width=16&height=16", from(kPage, true));
    ASSERT_EQ(guarded.status, 200) << guarded.body;
    EXPECT_EQ(guarded.header("access-control-allow-origin"), kPage);
    const HttpReply refused = render("width=16&height=16", from(kPage));
    EXPECT_EQ(refused.status, 401);
    EXPECT_EQ(refused.header("access-control-allow-origin"), kPage) << "the page reads why";

    const std::string stream = "/api/v1/volumes/cube/render/stream?width=16&height=16&samples=64K";
    const HttpReply head = httpRequest(port, stream, from(kPage), bhttp::verb::head);
    EXPECT_EQ(head.status, 200);
    EXPECT_EQ(head.header("access-control-allow-origin"), kPage);
    RawConnection c(port);
    c.send("GET " + stream + " HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: " + kPage + "\r\n\r\n");
    const std::string bytes = c.readUntilClosed(std::chrono::seconds(30));
    const std::string streamHeader = bytes.substr(0, bytes.find("\r\n\r\n"));
    EXPECT_NE(streamHeader.find("HTTP/1.1 200 OK"), std::string::npos) << streamHeader;
    EXPECT_NE(streamHeader.find(std::string("Access-Control-Allow-Origin: ") + kPage),
              std::string::npos)
        << streamHeader;
    EXPECT_NE(streamHeader.find("Access-Control-Expose-Headers: X-Samples"), std::string::npos);
    EXPECT_NE(bytes.find("X-Estimated-RMSE: "), std::string::npos);
}

TEST_F(CrossOrigin, StarSharesUnguardedVolumesOnly) {
    corsOrigins = {"*"};
    startServer();
    const HttpReply open = render("width=16&height=16", from(kPage), "cube");
    ASSERT_EQ(open.status, 200) << open.body;
    EXPECT_EQ(open.header("access-control-allow-origin"), "*");
    EXPECT_EQ(open.header("vary"), "Accept");
    const HttpReply guarded = render("width=16&height=16", from(kPage, true));
    ASSERT_EQ(guarded.status, 200) << guarded.body;
    EXPECT_EQ(guarded.header("access-control-allow-origin"), "");
    // A preflight for a request with a token takes a site named in full,
    // whichever the volume; one without is any site's.
    for (const char* volume : {"blob", "cube"}) {
        const std::string target = std::string("/api/v1/volumes/") + volume + "/render";
        const HttpReply pre = options(target, preflight(kPage));
        EXPECT_EQ(pre.status, 403) << volume;
        EXPECT_EQ(pre.header("access-control-allow-origin"), "") << volume;
        EXPECT_NE(pre.body.find("bearer token"), std::string::npos) << pre.body;
        EXPECT_EQ(options(target, preflight(kPage, false)).header("access-control-allow-origin"),
                  "*")
            << volume;
    }
}

// A signed URL shows the guarded volume as its token does: under '*' no
// site reads it, a named site does; a forged ticket is the absent answer.
TEST_F(CrossOrigin, ASignedImageUrlIsGuardedLikeItsToken) {
    for (const std::string& allowed : {std::string("*"), std::string(kPage)}) {
        SCOPED_TRACE(allowed);
        corsOrigins = {allowed};
        startServer();
        const HttpReply issued = get("/api/v1/volumes/blob/ticket", from(kPage, true));
        ASSERT_EQ(issued.status, 200) << issued.body;
        const std::string ticket = nlohmann::json::parse(issued.body)["ticket"];
        const HttpReply signedRender = render("width=16&height=16&ticket=" + ticket, from(kPage));
        ASSERT_EQ(signedRender.status, 200) << signedRender.body;
        EXPECT_EQ(signedRender.header("access-control-allow-origin"), allowed == "*" ? "" : kPage);
        const HttpReply forged = render("width=16&height=16&ticket=1.2.3", from(kPage));
        const HttpReply absent = render("width=16&height=16&ticket=1.2.3", from(kPage), "nothere");
        EXPECT_EQ(forged.status, absent.status);
        EXPECT_EQ(forged.header("access-control-allow-origin"),
                  absent.header("access-control-allow-origin"));
        server->stop();
        server.reset();
    }
}

// Nothing a page of another site may read tells a guarded name from an
// absent one: the preflights, and the refusals' status, body and CORS
// headers, are the same for both.
TEST_F(CrossOrigin, NoAnswerAPageMayReadTellsAGuardedNameFromAnAbsentOne) {
    for (const std::vector<std::string>& origins :
         {std::vector<std::string>{"*"}, std::vector<std::string>{kPage}}) {
        SCOPED_TRACE(origins[0]);
        corsOrigins = origins;
        startServer();
        const auto same = [&](const HttpReply& guarded, const HttpReply& absent) {
            EXPECT_EQ(guarded.status, absent.status);
            EXPECT_EQ(guarded.header("access-control-allow-origin"),
                      absent.header("access-control-allow-origin"));
            EXPECT_EQ(guarded.header("vary"), absent.header("vary"));
        };
        for (const bool token : {false, true})
            for (const std::string& origin :
                 {std::string(kPage), std::string("http://evil.example")})
                same(options("/api/v1/volumes/blob/render", preflight(origin, token)),
                     options("/api/v1/volumes/nothere/render", preflight(origin, token)));
        const HttpReply guarded = render("width=16&height=16", from(kPage));
        const HttpReply absent = render("width=16&height=16", from(kPage), "nothere");
        same(guarded, absent);
        EXPECT_EQ(guarded.status, 401);
        std::string named = guarded.body;  // the answer names the volume asked for
        named.replace(named.find("'blob'"), 6, "'nothere'");
        EXPECT_EQ(named, absent.body);
        server->stop();
        server.reset();
    }
}

TEST_F(CrossOrigin, PreflightsPassTheHostCheckAndRenderNothing) {
    corsOrigins = {kPage};
    startServer();
    for (const char* volume : {"blob", "cube"}) {
        const std::string target = std::string("/api/v1/volumes/") + volume + "/render?width=16";
        const HttpReply ok = options(target, preflight(kPage));
        EXPECT_EQ(ok.status, 204) << volume << ": " << ok.body;
        EXPECT_EQ(ok.header("access-control-allow-origin"), kPage);
        EXPECT_EQ(ok.header("access-control-allow-methods"), "GET, HEAD");
        EXPECT_EQ(ok.header("access-control-allow-headers"),
                  "Authorization, Accept, If-None-Match");
        EXPECT_EQ(ok.header("access-control-max-age"), "600");
        const HttpReply refused = options(target, preflight("http://evil.example"));
        EXPECT_EQ(refused.status, 403);
        EXPECT_EQ(refused.header("access-control-allow-origin"), "");
        EXPECT_NE(refused.body.find("--cors-origin"), std::string::npos);
    }
    for (const char* target : {"/api/v1/volumes/blob/render/stream", "/iiif/3/blob,0,0/info.json",
                               "/iiif/3/blob,0,0/full/max/0/default.png", "/iiif/3/blob,0,0"})
        EXPECT_EQ(options(target, preflight(kPage)).status, 204) << target;
    EXPECT_EQ(options("/api/v1/volumes/cube/render", {}).header("allow"), "GET, HEAD, OPTIONS");
    HeaderList rebound = preflight(kPage);
    rebound.push_back({"Host", "rebound.example"});
    EXPECT_EQ(options("/api/v1/volumes/cube/render", rebound).status, 421);
    // Routes that share nothing with other sites refuse OPTIONS as before.
    const HttpReply list = options("/api/v1/volumes", preflight(kPage));
    EXPECT_EQ(list.status, 405);
    EXPECT_EQ(list.header("allow"), "GET, HEAD");
    EXPECT_EQ(options("/api/v1/volumes/blob/render/ws", preflight(kPage)).status, 405);
    EXPECT_EQ(metric("mcvr_renders_total{outcome=\"rendered\"}"), 0);
    EXPECT_EQ(metric("mcvr_renders{state=\"queued\"}"), 0);
    EXPECT_EQ(
        metric("mcvr_http_requests_total{route=\"/api/v1/volumes/{name}/render\",status=\"204\"}"),
        3);
}

TEST_F(CrossOrigin, PreflightsCountAgainstTheClientsRequestRate) {
    corsOrigins = {kPage};
    server::HttpServerLimits limits = testLimits();
    limits.clientRequestRate = 0.01;
    limits.clientRequestBurst = 2;
    startServer(limits);
    const std::string target = "/api/v1/volumes/cube/render";
    EXPECT_EQ(options(target, preflight(kPage)).status, 204);
    EXPECT_EQ(options(target, preflight(kPage)).status, 204);
    const HttpReply third = options(target, preflight(kPage));
    EXPECT_EQ(third.status, 429);
    EXPECT_FALSE(third.header("retry-after").empty());
}

TEST_F(CrossOrigin, IiifSharesPublicViewsWithEverySiteByDefaultAndGuardedOnesWithNone) {
    startServer();
    const HttpReply open = get("/iiif/3/cube,30,10/info.json");
    ASSERT_EQ(open.status, 200) << open.body;
    EXPECT_EQ(open.header("access-control-allow-origin"), "*");
    EXPECT_EQ(open.header("vary"), "");
    EXPECT_EQ(get("/iiif/3/cube,30,10").header("access-control-allow-origin"), "*");
    const HttpReply guarded = get("/iiif/3/blob,30,10/info.json",
                                  {{"Authorization", "Bearer s3cret"}, {"Origin", kPage}});
    ASSERT_EQ(guarded.status, 200) << guarded.body;
    EXPECT_EQ(guarded.header("access-control-allow-origin"), "");
    EXPECT_EQ(options("/iiif/3/blob,30,10/info.json", preflight(kPage)).status, 403);
}

TEST_F(CrossOrigin, IiifIdsFollowATrustedProxyAndReadBackToTheSameView) {
    trustProxy = true;
    allowHosts = {"images.example"};
    writeNrrdVolume(dataDir, "ct_head-2.v1", 8);
    startServer();
    const HeaderList proxied = {{"X-Forwarded-Proto", "https"},
                                {"X-Forwarded-Host", "images.example"}};
    const HttpReply r = get("/iiif/3/ct_head-2.v1,3%30,1e1/info.json", proxied);
    ASSERT_EQ(r.status, 200) << r.body;
    const std::string id = nlohmann::json::parse(r.body)["id"];
    EXPECT_EQ(id, "https://images.example/iiif/3/ct_head-2.v1,30,1e1");
    const HttpReply again = get(id.substr(id.find("/iiif/")) + "/info.json", proxied);
    ASSERT_EQ(again.status, 200) << again.body;
    EXPECT_EQ(nlohmann::json::parse(again.body)["id"], id);
    EXPECT_EQ(get("/iiif/3/cube,0,0", proxied).header("location"),
              "https://images.example/iiif/3/cube,0,0/info.json");
    const HttpReply spoofed = get("/iiif/3/cube,0,0", {{"X-Forwarded-Host", "evil.example"}});
    EXPECT_EQ(spoofed.status, 421);
    EXPECT_EQ(spoofed.header("location"), "");
    EXPECT_EQ(get("/iiif/3/cube,0,0", {{"Forwarded", "proto=https;host=images.example"}})
                  .header("location"),
              "https://images.example/iiif/3/cube,0,0/info.json");
}

}  // namespace
}  // namespace mcvr::test
