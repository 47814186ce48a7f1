// The cloud header: names, the support frame, the JSON round trip, every
// validation error, and the content hash used as cache key and cloud id.

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/cloud/cloud_header.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

using nlohmann::json;

TEST(CloudHeader, MethodAndEncodingNamesRoundTrip) {
    for (SamplingMethod m :
         {SamplingMethod::MonteCarlo, SamplingMethod::QuasiMonteCarlo, SamplingMethod::Hybrid})
        EXPECT_EQ(parseMethod(methodName(m)), m);
    EXPECT_EQ(methodName(SamplingMethod::QuasiMonteCarlo), "qmc");
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
        EXPECT_EQ(parseEncoding(encodingName(e)), e);
    EXPECT_EQ(encodingName(PositionEncoding::Float32), "float32");
    EXPECT_EQ(positionBytes(PositionEncoding::UNorm16), 6);
    EXPECT_EQ(positionBytes(PositionEncoding::Float32), 12);
    EXPECT_THROW(parseMethod("sobol"), ArgumentError);
    EXPECT_THROW(parseEncoding("unorm8"), ArgumentError);
}

TEST(PositionFrame, ForSupportSpansTheKernelSupport) {
    VolumeInfo v;
    v.dims = {7, 5, 1};
    const PositionFrame tent = PositionFrame::forSupport(v, KernelType::Tent);
    EXPECT_EQ(tent.lo, glm::dvec3(-1.0));
    EXPECT_EQ(tent.hi, glm::dvec3(7.0, 5.0, 1.0));
    const PositionFrame box = PositionFrame::forSupport(v, KernelType::Box);
    EXPECT_EQ(box.lo, glm::dvec3(-0.5));
    EXPECT_EQ(box.hi, glm::dvec3(6.5, 4.5, 0.5));
    const PositionFrame bspline = PositionFrame::forSupport(v, KernelType::BSpline);
    EXPECT_EQ(bspline.lo, glm::dvec3(-2.0));
    EXPECT_EQ(bspline.hi, glm::dvec3(8.0, 6.0, 2.0));
    // The stored extremes decode to the ends of the frame.
    EXPECT_EQ(tent.decode(glm::dvec3(0.0)), tent.lo);
    EXPECT_EQ(tent.decode(glm::dvec3(65535.0)), tent.hi);

    v.dims = {7, 0, 3};
    EXPECT_THROW(PositionFrame::forSupport(v, KernelType::Tent), ArgumentError);
}

TEST(CloudHeader, JsonRoundTripKeepsEveryField) {
    CloudHeader h =
        test::makeHeader(12345, 1000, PositionEncoding::Float32, {"normal_oct16", "gradmag_f16"});
    h.extra["generator"] = "\"mcvr test\"";
    h.extra["options"] = R"({"clamp":true})";
    const json j = h;
    const CloudHeader r = json::parse(j.dump(2)).get<CloudHeader>();

    EXPECT_EQ(r.formatVersion, 1);
    EXPECT_EQ(r.volume.dims, h.volume.dims);
    EXPECT_EQ(r.volume.spacing, h.volume.spacing);
    EXPECT_EQ(r.volume.type, h.volume.type);
    EXPECT_EQ(r.volume.name, h.volume.name);
    EXPECT_EQ(r.volumeHash, h.volumeHash);
    EXPECT_EQ(r.method, h.method);
    EXPECT_EQ(r.kernel, h.kernel);
    EXPECT_EQ(r.seed, h.seed);
    EXPECT_EQ(r.sampleCount, h.sampleCount);
    EXPECT_EQ(r.totalMass, h.totalMass);
    EXPECT_EQ(r.positions, h.positions);
    EXPECT_EQ(r.frame.lo, h.frame.lo);
    EXPECT_EQ(r.frame.hi, h.frame.hi);
    EXPECT_EQ(r.attributes, h.attributes);
    EXPECT_EQ(r.chunkSamples, h.chunkSamples);
    EXPECT_EQ(r.extra, h.extra);
    EXPECT_EQ(r.contentHash(), h.contentHash());
}

TEST(CloudHeader, JsonIsReadable) {
    const json j = test::makeHeader(100);
    EXPECT_EQ(j["volume"]["dims"], json::array({7, 5, 3}));
    EXPECT_EQ(j["volume"]["spacing"], json::array({1.0, 0.5, 2.25}));
    EXPECT_EQ(j["volume"]["type"], "uint16");
    EXPECT_EQ(j["volume"]["name"], "phantom");
    EXPECT_EQ(j["method"], "hybrid");
    EXPECT_EQ(j["kernel"], "tent");
    EXPECT_EQ(j["positions"], "unorm16");
    EXPECT_EQ(j["frame"]["lo"], json::array({-1.0, -1.0, -1.0}));
    EXPECT_EQ(j["frame"]["hi"], json::array({7.0, 5.0, 3.0}));
    EXPECT_EQ(j["attributes"], json::array());
    EXPECT_EQ(j["seed"], 0x123456789abcdef0ull);
    EXPECT_EQ(j["contentHash"], test::makeHeader(100).contentHash());
}

TEST(CloudHeader, ContentHashFollowsTheIdentityFields) {
    const CloudHeader base = test::makeHeader(1000);
    const std::string id = base.contentHash();
    ASSERT_EQ(id.size(), 32u);
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
    // A fixed value: clouds cached or streamed by an older build keep their ids.
    EXPECT_EQ(id, "5e884c268e8637f9f513d390d1f96768");

    const std::vector<std::pair<const char*, std::function<void(CloudHeader&)>>> changes = {
        {"volumeHash", [](CloudHeader& h) { h.volumeHash[0] = '1'; }},
        {"dims", [](CloudHeader& h) { h.volume.dims[2] = 4; }},
        {"spacing", [](CloudHeader& h) { h.volume.spacing.y = 0.75; }},
        {"method", [](CloudHeader& h) { h.method = SamplingMethod::MonteCarlo; }},
        {"kernel", [](CloudHeader& h) { h.kernel = KernelType::Box; }},
        {"seed", [](CloudHeader& h) { h.seed ^= 1; }},
        {"sampleCount", [](CloudHeader& h) { h.sampleCount = 999; }},
        {"positions", [](CloudHeader& h) { h.positions = PositionEncoding::Float32; }},
        {"frame", [](CloudHeader& h) { h.frame.hi.x += 1e-9; }},
        {"attributes", [](CloudHeader& h) { h.attributes = {"normal_oct16"}; }},
        {"chunkSamples", [](CloudHeader& h) { h.chunkSamples = 11; }},
        {"formatVersion", [](CloudHeader& h) { h.formatVersion = 2; }},
    };
    for (const auto& [field, change] : changes) {
        CloudHeader h = base;
        change(h);
        EXPECT_NE(h.contentHash(), id) << field;
    }
    // Descriptive fields do not change which samples the cloud holds.
    CloudHeader h = base;
    h.volume.name = "renamed";
    h.volume.path = "/elsewhere/phantom.nhdr";
    h.totalMass = 1.0;
    h.extra["note"] = "1";
    EXPECT_EQ(h.contentHash(), id);
}

TEST(CloudHeader, SamplerRevisionIsPartOfTheIdentity) {
    const CloudHeader unrecorded = test::makeHeader(1000);
    ASSERT_EQ(unrecorded.samplerRevision, 0u);
    EXPECT_FALSE(json(unrecorded).contains("samplerRevision"));
    CloudHeader h = unrecorded;
    h.samplerRevision = 1;
    EXPECT_NE(h.contentHash(), unrecorded.contentHash());
    CloudHeader next = h;
    next.samplerRevision = 2;
    EXPECT_NE(next.contentHash(), h.contentHash());

    const json j = h;
    EXPECT_EQ(j["samplerRevision"], 1);
    const CloudHeader r = json::parse(j.dump()).get<CloudHeader>();
    EXPECT_EQ(r.samplerRevision, 1u);
    EXPECT_EQ(r.contentHash(), h.contentHash());
    // A header from a build that did not record it reads as revision 0, id unchanged.
    const CloudHeader old = json(unrecorded).get<CloudHeader>();
    EXPECT_EQ(old.samplerRevision, 0u);
    EXPECT_EQ(old.contentHash(), "5e884c268e8637f9f513d390d1f96768");
}

TEST(CloudHeader, AcceptsTheChunkSizeBounds) {
    for (uint32_t chunk : {1u, 1u << 24}) {
        const json j = test::makeHeader(5, chunk);
        EXPECT_EQ(j.get<CloudHeader>().chunkSamples, chunk);
    }
    CloudHeader h = test::makeHeader(0);
    h.volume.dims = {1, 1, 1};
    h.frame = PositionFrame::forSupport(h.volume, h.kernel);
    EXPECT_NO_THROW(json(h).get<CloudHeader>());
}

TEST(CloudHeader, ContentHashMismatchIsAnError) {
    json j = test::makeHeader(100);
    j["seed"] = 43;  // an edit that leaves the stored hash behind
    try {
        (void)j.get<CloudHeader>();
        FAIL() << "expected a CloudError";
    } catch (const CloudError& e) {
        EXPECT_NE(std::string(e.what()).find("contentHash"), std::string::npos) << e.what();
    }
}

struct BadHeader {
    const char* what;
    std::function<void(json&)> edit;
    std::vector<std::string> mentions;  ///< substrings the message must hold
};

std::vector<BadHeader> badHeaders() {
    auto drop = [](const char* key) { return [key](json& j) { j.erase(key); }; };
    return {
        {"not an object",
         [](json& j) {
             j = json::array({1, 2});
         },
         {"JSON object", "[1,2]"}},
        {"no formatVersion", drop("formatVersion"), {"\"formatVersion\"", "missing"}},
        {"no volume", drop("volume"), {"\"volume\"", "missing"}},
        {"no volumeHash", drop("volumeHash"), {"\"volumeHash\"", "missing"}},
        {"no method", drop("method"), {"\"method\"", "missing"}},
        {"no kernel", drop("kernel"), {"\"kernel\"", "missing"}},
        {"no seed", drop("seed"), {"\"seed\"", "missing"}},
        {"no sampleCount", drop("sampleCount"), {"\"sampleCount\"", "missing"}},
        {"no totalMass", drop("totalMass"), {"\"totalMass\"", "missing"}},
        {"no positions", drop("positions"), {"\"positions\"", "missing"}},
        {"no frame", drop("frame"), {"\"frame\"", "missing"}},
        {"no attributes", drop("attributes"), {"\"attributes\"", "missing"}},
        {"no chunkSamples", drop("chunkSamples"), {"\"chunkSamples\"", "missing"}},
        {"no contentHash", drop("contentHash"), {"\"contentHash\"", "missing"}},
        {"no dims", [](json& j) { j["volume"].erase("dims"); }, {"\"volume.dims\"", "missing"}},
        {"no spacing", [](json& j) { j["volume"].erase("spacing"); }, {"\"volume.spacing\""}},
        {"no type", [](json& j) { j["volume"].erase("type"); }, {"\"volume.type\"", "missing"}},
        {"no name", [](json& j) { j["volume"].erase("name"); }, {"\"volume.name\"", "missing"}},
        {"no frame.lo", [](json& j) { j["frame"].erase("lo"); }, {"\"frame.lo\"", "missing"}},
        {"no frame.hi", [](json& j) { j["frame"].erase("hi"); }, {"\"frame.hi\"", "missing"}},
        {"future version", [](json& j) { j["formatVersion"] = 4; }, {"\"formatVersion\"", "4"}},
        {"version 0", [](json& j) { j["formatVersion"] = 0; }, {"\"formatVersion\"", "0"}},
        {"volume not object", [](json& j) { j["volume"] = "engine"; }, {"\"volume\"", "engine"}},
        {"zero dim",
         [](json& j) {
             j["volume"]["dims"] = {7, 0, 3};
         },
         {"volume.dims", "[7,0,3]"}},
        {"two dims",
         [](json& j) {
             j["volume"]["dims"] = {7, 5};
         },
         {"volume.dims", "[7,5]"}},
        {"text dim",
         [](json& j) {
             j["volume"]["dims"] = {7, "5", 3};
         },
         {"volume.dims", "\"5\""}},
        {"negative dim",
         [](json& j) {
             j["volume"]["dims"] = {7, -5, 3};
         },
         {"volume.dims", "-5"}},
        {"huge volume",
         [](json& j) {
             j["volume"]["dims"] = {1 << 20, 1 << 20, 1 << 20};
         },
         {"volume.dims", "1048576"}},
        {"zero spacing",
         [](json& j) {
             j["volume"]["spacing"] = {1, 0, 1};
         },
         {"volume.spacing"}},
        {"text spacing",
         [](json& j) {
             j["volume"]["spacing"] = {1, "x", 1};
         },
         {"volume.spacing[1]", "\"x\""}},
        {"bad type", [](json& j) { j["volume"]["type"] = "complex"; }, {"volume.type", "complex"}},
        {"numeric type", [](json& j) { j["volume"]["type"] = 8; }, {"volume.type", "8"}},
        {"numeric name", [](json& j) { j["volume"]["name"] = 3; }, {"volume.name", "3"}},
        {"numeric hash", [](json& j) { j["volumeHash"] = 17; }, {"\"volumeHash\"", "17"}},
        {"bad method", [](json& j) { j["method"] = "sobol"; }, {"\"method\"", "sobol"}},
        {"numeric method", [](json& j) { j["method"] = 3; }, {"\"method\"", "3"}},
        {"bad kernel", [](json& j) { j["kernel"] = "gauss"; }, {"\"kernel\"", "gauss"}},
        {"text seed", [](json& j) { j["seed"] = "42"; }, {"\"seed\"", "\"42\""}},
        {"negative seed", [](json& j) { j["seed"] = -1; }, {"\"seed\"", "-1"}},
        {"zero samplerRevision",
         [](json& j) { j["samplerRevision"] = 0; },
         {"\"samplerRevision\"", "positive"}},
        {"text samplerRevision",
         [](json& j) { j["samplerRevision"] = "1"; },
         {"\"samplerRevision\"", "\"1\""}},
        {"negative count", [](json& j) { j["sampleCount"] = -5; }, {"\"sampleCount\"", "-5"}},
        {"fractional count", [](json& j) { j["sampleCount"] = 1.5; }, {"\"sampleCount\"", "1.5"}},
        {"huge count",
         [](json& j) { j["sampleCount"] = (uint64_t(1) << 48) + 1; },
         {"\"sampleCount\"", "281474976710657"}},
        {"null mass", [](json& j) { j["totalMass"] = nullptr; }, {"\"totalMass\"", "null"}},
        {"negative mass", [](json& j) { j["totalMass"] = -2.5; }, {"\"totalMass\"", "-2.5"}},
        {"bad encoding", [](json& j) { j["positions"] = "int8"; }, {"\"positions\"", "int8"}},
        {"frame not object",
         [](json& j) {
             j["frame"] = {0, 1};
         },
         {"\"frame\"", "[0,1]"}},
        {"short frame",
         [](json& j) {
             j["frame"]["lo"] = {0, 0};
         },
         {"\"frame.lo\"", "[0,0]"}},
        {"empty frame",
         [](json& j) { j["frame"]["hi"] = j["frame"]["lo"]; },
         {"\"frame\"", "below"}},
        {"attributes not array",
         [](json& j) { j["attributes"] = "normal_oct16"; },
         {"\"attributes\"", "normal_oct16"}},
        {"unknown attribute",
         [](json& j) { j["attributes"] = {"curvature"}; },
         {"\"attributes\"", "curvature", "normal_oct16"}},
        {"repeated attribute",
         [](json& j) {
             j["attributes"] = {"normal_oct16", "normal_oct16"};
         },
         {"\"attributes\"", "at most once"}},
        {"numeric attribute", [](json& j) { j["attributes"] = {2}; }, {"\"attributes\"", "2"}},
        {"zero chunk", [](json& j) { j["chunkSamples"] = 0; }, {"\"chunkSamples\"", "0"}},
        {"huge chunk",
         [](json& j) { j["chunkSamples"] = (1 << 24) + 1; },
         {"\"chunkSamples\"", "16777217"}},
        {"numeric contentHash", [](json& j) { j["contentHash"] = 5; }, {"\"contentHash\"", "5"}},
    };
}

TEST(CloudHeader, EveryValidationErrorNamesTheFieldAndValue) {
    for (const BadHeader& bad : badHeaders()) {
        json j = test::makeHeader(100);
        bad.edit(j);
        try {
            (void)j.get<CloudHeader>();
            ADD_FAILURE() << bad.what << ": accepted";
        } catch (const CloudError& e) {
            const std::string message = e.what();
            for (const std::string& part : bad.mentions)
                EXPECT_NE(message.find(part), std::string::npos)
                    << bad.what << ": \"" << message << "\" does not mention " << part;
        }
    }
}

}  // namespace
}  // namespace mcvr

namespace mcvr {
namespace {

TEST(CloudHeader, VersionTwoKeepsTheChunkLayout) {
    const CloudHeader h = test::makeSetHeader(12345, {100, 200, 400}, 1000, 0.125,
                                              PositionEncoding::UNorm16, {"normal_oct16"});
    EXPECT_EQ(requiredFormatVersion(h), 2);
    const json j = h;
    EXPECT_EQ(j["formatVersion"], 2);
    EXPECT_EQ(j["chunkSchedule"], json::array({100, 200, 400}));
    EXPECT_EQ(j["chunkCoding"], "set");
    EXPECT_EQ(j["precision"], 0.125);
    const CloudHeader r = json::parse(j.dump(2)).get<CloudHeader>();
    EXPECT_EQ(r.formatVersion, 2);
    EXPECT_EQ(r.chunkSchedule, h.chunkSchedule);
    EXPECT_EQ(r.chunkCoding, ChunkCoding::Set);
    EXPECT_EQ(r.precision, 0.125);
    EXPECT_EQ(r.frame.hi, h.frame.hi);
    EXPECT_EQ(r.contentHash(), h.contentHash());
    // A version-2 header may also hold plain chunks on a schedule.
    CloudHeader plain = test::makeHeader(50);
    plain.chunkSchedule = {5};
    plain.formatVersion = requiredFormatVersion(plain);
    EXPECT_EQ(plain.formatVersion, 2);
    const json jp = plain;
    EXPECT_EQ(jp["chunkCoding"], "plain");
    EXPECT_FALSE(jp.contains("precision"));
    EXPECT_EQ(jp.get<CloudHeader>().chunkSchedule, plain.chunkSchedule);
    // Version 1 headers are written as before.
    const json j1 = test::makeHeader(100);
    for (const char* key : {"chunkSchedule", "chunkCoding", "precision"})
        EXPECT_FALSE(j1.contains(key)) << key;
}

TEST(CloudHeader, ALayoutVersionOneCannotHoldIsNeverWritten) {
    CloudHeader h = test::makeSetHeader(10);
    h.formatVersion = 1;
    try {
        (void)json(h);
        FAIL() << "a version-1 header with set coding was written";
    } catch (const CloudError& e) {
        EXPECT_NE(std::string(e.what()).find("format version 1 cannot hold set-coded chunks"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_EQ(chunkLayoutProblem(test::makeSetHeader(10)), "");
    CloudHeader wrong = test::makeSetHeader(10, {11});
    EXPECT_NE(chunkLayoutProblem(wrong).find("scheduled chunk of 11"), std::string::npos);
    wrong = test::makeSetHeader(10, {}, 10, 0.3);
    EXPECT_NE(chunkLayoutProblem(wrong).find("power of two"), std::string::npos);
}

TEST(CloudHeader, ContentHashFollowsTheChunkLayout) {
    const CloudHeader base = test::makeSetHeader(1000, {100}, 400, 0.25);
    const std::vector<std::pair<const char*, std::function<void(CloudHeader&)>>> changes = {
        {"chunkSchedule", [](CloudHeader& h) { h.chunkSchedule = {200}; }},
        {"chunkCoding", [](CloudHeader& h) { h.chunkCoding = ChunkCoding::Plain; }},
        {"precision", [](CloudHeader& h) { h.precision = 0.125; }},
    };
    for (const auto& [field, change] : changes) {
        CloudHeader h = base;
        change(h);
        EXPECT_NE(h.contentHash(), base.contentHash()) << field;
    }
    // Version 1 ids stay what they were: the layout fields are not in them.
    CloudHeader v1 = test::makeHeader(1000);
    const std::string id = v1.contentHash();
    v1.precision = 0.5;
    EXPECT_EQ(v1.contentHash(), id);
}

TEST(CloudHeader, EveryVersionTwoValidationErrorNamesTheField) {
    const std::vector<BadHeader> bad = {
        {"no chunkSchedule",
         [](json& j) { j.erase("chunkSchedule"); },
         {"\"chunkSchedule\"", "missing"}},
        {"schedule not array", [](json& j) { j["chunkSchedule"] = 5; }, {"\"chunkSchedule\"", "5"}},
        {"zero scheduled chunk",
         [](json& j) { j["chunkSchedule"] = {0}; },
         {"\"chunkSchedule\"", "0"}},
        {"scheduled chunk past the cap",
         [](json& j) { j["chunkSchedule"] = {11}; },
         {"\"chunkSchedule\"", "11", "chunkSamples (10)"}},
        {"long schedule",
         [](json& j) { j["chunkSchedule"] = std::vector<int>(65, 1); },
         {"\"chunkSchedule\"", "at most 64"}},
        {"no chunkCoding", [](json& j) { j.erase("chunkCoding"); }, {"\"chunkCoding\"", "missing"}},
        {"bad chunkCoding", [](json& j) { j["chunkCoding"] = "zip"; }, {"\"chunkCoding\"", "zip"}},
        {"no precision", [](json& j) { j.erase("precision"); }, {"\"precision\"", "missing"}},
        {"bad precision",
         [](json& j) { j["precision"] = 0.3; },
         {"\"precision\"", "0.3", "power of two"}},
        {"text precision", [](json& j) { j["precision"] = "1/4"; }, {"\"precision\"", "\"1/4\""}},
        {"precision for plain chunks",
         [](json& j) { j["chunkCoding"] = "plain"; },
         {"\"precision\"", "no precision for plain chunks"}},
        {"support frame for unorm16 cells",
         [](json& j) {
             j["frame"]["hi"] = {7.0, 5.0, 3.0};
         },
         {"\"precision\"", "cellFrame"}},
        {"layout in version 1",
         [](json& j) { j["formatVersion"] = 1; },
         {"\"chunkSchedule\"", "version 2"}},
    };
    for (const BadHeader& b : bad) {
        json j = test::makeSetHeader(100);
        b.edit(j);
        try {
            (void)j.get<CloudHeader>();
            ADD_FAILURE() << b.what << ": accepted";
        } catch (const CloudError& e) {
            const std::string message = e.what();
            for (const std::string& part : b.mentions)
                EXPECT_NE(message.find(part), std::string::npos)
                    << b.what << ": \"" << message << "\" does not mention " << part;
        }
    }
}

}  // namespace
}  // namespace mcvr
