// Server messages: every one round-trips, the cloud description is checked
// against the header it carries, and broken messages are refused.

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

using json = nlohmann::json;
using test::expectProtocolError;

TEST(ServerMessages, EveryMessageRoundTrips) {
    for (const ServerMessage& m : test::everyServerMessage())
        test::expectRoundTrip(m, parseServerMessage, [&m](const ServerMessage& back) {
            std::visit(
                [&back](const auto& sent) {
                    using M = std::decay_t<decltype(sent)>;
                    // A description is compared by its text: headers have no ==.
                    if constexpr (!std::is_same_v<M, CloudDescription>) {
                        EXPECT_TRUE(std::get<M>(back) == sent);
                    }
                },
                m);
        });
}

TEST(ServerMessages, CloudDescriptionCarriesTheHeaderAndItsLayout) {
    const CloudDescription sent = test::makeDescription(95, 10);
    const json j = json::parse(serialize(sent));
    EXPECT_EQ(j["id"], sent.header.contentHash());
    EXPECT_EQ(j["total_samples"], 95);
    EXPECT_EQ(j["chunks"], json({{"count", 10}, {"samples", 10}}));
    // The header is exactly what core/cloud writes into a file.
    EXPECT_EQ(j["header"], json(sent.header));
    const auto back = std::get<CloudDescription>(parseServerMessage(j.dump()));
    EXPECT_EQ(back.header.contentHash(), sent.header.contentHash());
    EXPECT_EQ(back.header.totalMass, sent.header.totalMass);
    EXPECT_EQ(back.firstSample, 20u);
    EXPECT_EQ(back.endSample, 95u);
}

std::string cloudWith(const std::string& pointer, const json& value) {
    return test::withField(serialize(test::makeDescription(95, 10)), pointer, value);
}

using test::BadMessage;

std::vector<BadMessage> badMessages() {
    const std::string welcome = serialize(test::everyServerMessage()[0]);
    auto welcomeWith = [&welcome](const std::string& pointer, const json& value) {
        return test::withField(welcome, pointer, value);
    };
    return {
        {"nope", "server message is not valid JSON"},
        {R"({"type":"hello"})",
         "unknown message type \"hello\"; protocol 1..4 knows welcome, "
         "version_mismatch, cloud, progress, done, error"},
        // welcome
        {welcomeWith("/magic", "MCVR"),
         "welcome message: field \"magic\" is \"MCVR\"; expected "
         "\"mcvr-stream\": the peer is no mcvr server"},
        {welcomeWith("/server", "a\x7f"), "field \"server\" is \"a\\u007f\"; expected a name"},
        {welcomeWith("/limits", 3), "field \"limits\" is 3; expected a JSON object"},
        {welcomeWith("/limits/max_frame_bytes", 10), "field \"limits.max_frame_bytes\" is 10"},
        {welcomeWith("/limits/max_unacked_frames", 0), "field \"limits.max_unacked_frames\" is 0"},
        {welcomeWith("/limits/max_interval_ms", 15),
         "field \"limits.max_interval_ms\" is 15; expected a number in [20, 60000]"},
        {welcomeWith("/limits/burst", 1), "welcome message: unknown field \"limits.burst\""},
        {welcomeWith("/extra", 1), "welcome message: unknown field \"extra\""},
        // version_mismatch
        {R"({"type":"version_mismatch","magic":"mcvr-stream","client_protocol":2,)"
         R"("min_protocol":3,"max_protocol":1,"message":"m"})",
         "field \"max_protocol\" is 1; expected an integer in [3, 65535]"},
        // cloud
        {cloudWith("/id", "0123456789abcdef0123456789abcdef"),
         "cloud message: field \"id\" is \"0123456789abcdef0123456789abcdef\"; expected \""},
        {cloudWith("/total_samples", 96),
         "field \"total_samples\" is 96 but the header implies 95"},
        {cloudWith("/chunks/count", 9), "field \"chunks.count\" is 9 but the header implies 10"},
        {cloudWith("/chunks/samples", 11), "field \"chunks.samples\" is 11"},
        {cloudWith("/chunks/first", 0), "unknown field \"chunks.first\""},
        {cloudWith("/first_sample", 25),
         "field \"first_sample\" is 25, which is not a chunk boundary"},
        {cloudWith("/first_sample", 96),
         "field \"first_sample\" is 96; expected an integer in [0, "
         "95]"},
        {cloudWith("/end_sample", 10),
         "field \"end_sample\" is 10; expected an integer in [20, "
         "95]"},
        {cloudWith("/end_sample", 91), "field \"end_sample\" is 91, which is not a chunk boundary"},
        {cloudWith("/header/sampleCount", 94),
         "field \"header\" is not a valid cloud header: "
         "cloud header: field \"contentHash\""},
        {cloudWith("/header/method", nullptr),
         "field \"header\" is not a valid cloud header: "
         "cloud header: required field \"method\" is missing"},
        {cloudWith("/header", "x"), "field \"header\" is not a valid cloud header"},
        {cloudWith("/budget", 5), "cloud message: unknown field \"budget\""},
        // progress, done, error
        {R"({"type":"progress","phase":"scan","fraction":1.5})",
         "progress message: field \"fraction\" is 1.5; expected a number in [0, 1]"},
        {R"({"type":"progress","phase":"think","fraction":0.5})",
         "field \"phase\" is \"think\"; expected \"queued\", \"scan\", \"sample\", \"write\""},
        {R"({"type":"done","reason":"bored","samples":1})",
         "field \"reason\" is \"bored\"; expected \"stop_rule\", \"end_of_cloud\", \"stopped\""},
        {R"({"type":"done","reason":"stopped"})", "required field \"samples\" is missing"},
        {R"({"type":"error","code":"oops","message":"m"})",
         "error message: field \"code\" is \"oops\"; expected one of \"bad_message\""},
        {R"({"type":"error","code":"busy","message":7})", "field \"message\" is 7"},
        {R"({"type":"error","code":"busy","message":"m","retry":1})", "unknown field \"retry\""},
    };
}

TEST(ServerMessages, EveryBrokenMessageIsRefusedNamingWhatIsWrong) {
    for (const BadMessage& bad : badMessages()) {
        SCOPED_TRACE(bad.text.substr(0, 300));
        expectProtocolError([&] { parseServerMessage(bad.text); }, bad.expected);
    }
}

TEST(ServerMessages, LongErrorTextsAreCutAtACharacterBoundary) {
    std::string text;
    while (text.size() <= kMaxMessageTextBytes) text += "\xe2\x82\xac";  // three-byte euro signs
    const std::string wire = serialize(ErrorMessage{ErrorCode::Internal, text});
    const auto back = std::get<ErrorMessage>(parseServerMessage(wire));
    EXPECT_LE(back.message.size(), kMaxMessageTextBytes);
    EXPECT_GT(back.message.size(), kMaxMessageTextBytes - 3);
    EXPECT_EQ(back.message.size() % 3, 0u);
    EXPECT_EQ(text.compare(0, back.message.size(), back.message), 0);
}

TEST(ServerMessages, InvalidUtf8InAnErrorTextStillSerializes) {
    const std::string wire = serialize(ErrorMessage{ErrorCode::Internal, "bad \xff byte"});
    const auto back = std::get<ErrorMessage>(parseServerMessage(wire));
    EXPECT_EQ(back.message, "bad \xef\xbf\xbd byte");  // U+FFFD
}

TEST(ServerMessages, OversizedMessagesAreLimitErrors) {
    CloudDescription d = test::makeDescription();
    d.header.extra["padding"] = json(std::string(kMaxServerMessageBytes, 'p')).dump();
    EXPECT_EQ(expectProtocolError([&] { parseServerMessage(serialize(d)); }, "server message of "),
              ErrorCode::LimitExceeded);
    const std::string longText = R"({"type":"error","code":"busy","message":")" +
                                 std::string(kMaxMessageTextBytes + 1, 'm') + "\"}";
    EXPECT_EQ(expectProtocolError([&] { parseServerMessage(longText); },
                                  "field \"message\" holds 4097 bytes; the limit is 4096"),
              ErrorCode::LimitExceeded);
}

TEST(ServerMessages, ErrorCodesHaveStableNames) {
    // The wire names of protocol/README.md, in the enumeration's order.
    const std::string names =
        "bad_message bad_request not_found limit_exceeded busy timeout preprocess_failed "
        "shutting_down internal";
    std::istringstream in(names);
    int code = 0;
    for (std::string name; in >> name; ++code) {
        EXPECT_EQ(errorCodeName(ErrorCode(code)), name);
        EXPECT_EQ(parseErrorCode(name), ErrorCode(code));
    }
    EXPECT_EQ(code, int(ErrorCode::Internal) + 1);
    EXPECT_THROW(parseErrorCode("Busy"), ProtocolError);
}

}  // namespace
}  // namespace mcvr::protocol
