// The handshake: versions, magics, and a version-mismatch reply that peers of
// any two versions can exchange.

#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "core/cloud/cloud_format.h"
#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

using test::expectProtocolError;

TEST(ProtocolVersion, SpeaksItsOwnRangeOnly) {
    EXPECT_TRUE(isSupportedVersion(kProtocolVersion));
    EXPECT_TRUE(isSupportedVersion(kMinProtocolVersion));
    EXPECT_FALSE(isSupportedVersion(kMinProtocolVersion - 1));
    EXPECT_FALSE(isSupportedVersion(kProtocolVersion + 1));
    EXPECT_EQ(supportedVersionsText(), "1..4");
}

TEST(ProtocolVersion, FrameMagicIsItsBytesReadLittleEndian) {
    ASSERT_EQ(kFrameMagic.size(), 4u);
    EXPECT_EQ(loadLE32(reinterpret_cast<const uint8_t*>(kFrameMagic.data())), kFrameMagicLE);
}

TEST(ProtocolVersion, HelloFromANewerClientParsesWhateverItsOtherFields) {
    // A version-5 hello may carry fields version 4 never heard of; the
    // server must still read its version to answer version_mismatch.
    const std::string text =
        R"({"type":"hello","magic":"mcvr-stream","protocol":5,"client":"future/9",)"
        R"("codecs":["setcode"],"window":{"w":1}})";
    const auto hello = std::get<Hello>(parseClientMessage(text));
    EXPECT_EQ(hello.protocol, 5);
    EXPECT_EQ(hello.client, "future/9");
    EXPECT_FALSE(isSupportedVersion(hello.protocol));
}

TEST(ProtocolVersion, HelloInASupportedVersionIsStrict) {
    const std::string text =
        R"({"type":"hello","magic":"mcvr-stream","protocol":1,"client":"c","codecs":[]})";
    expectProtocolError([&] { parseClientMessage(text); }, "unknown field \"codecs\"");
}

TEST(ProtocolVersion, HelloWithoutTheMagicIsNoMcvrClient) {
    const std::string text = R"({"type":"hello","magic":"tracy","protocol":1,"client":"c"})";
    expectProtocolError([&] { parseClientMessage(text); }, "the peer is no mcvr client");
    expectProtocolError([&] { parseClientMessage(R"({"type":"hello","protocol":1})"); },
                        "required field \"magic\" is missing");
}

TEST(ProtocolVersion, MismatchReplyNamesBothSidesAndWhatToUpgrade) {
    const VersionMismatch newer = VersionMismatch::forClient(5);
    EXPECT_EQ(newer.clientProtocol, 5);
    EXPECT_EQ(newer.minProtocol, kMinProtocolVersion);
    EXPECT_EQ(newer.maxProtocol, kProtocolVersion);
    EXPECT_NE(newer.message.find("protocol 5"), std::string::npos) << newer.message;
    EXPECT_NE(newer.message.find("upgrade the server"), std::string::npos) << newer.message;
    const VersionMismatch older = VersionMismatch::forClient(0);
    EXPECT_NE(older.message.find("upgrade the client"), std::string::npos) << older.message;
}

TEST(ProtocolVersion, MismatchReplyHasItsFrozenShape) {
    // These exact fields must parse in every version; a change here breaks
    // the one message that crosses versions.
    const nlohmann::json j = nlohmann::json::parse(serialize(VersionMismatch::forClient(5)));
    std::vector<std::string> keys;
    for (const auto& [key, value] : j.items()) keys.push_back(key);
    EXPECT_EQ(keys, (std::vector<std::string>{"client_protocol", "magic", "max_protocol", "message",
                                              "min_protocol", "type"}));
    EXPECT_EQ(j["magic"], kHelloMagic);
    const auto back = std::get<VersionMismatch>(parseServerMessage(j.dump()));
    EXPECT_EQ(back, VersionMismatch::forClient(5));
}

TEST(ProtocolVersion, WelcomeInAVersionThisBuildDoesNotSpeakIsRefused) {
    nlohmann::json j = nlohmann::json::parse(serialize(Welcome{1, "s", {}}));
    j["protocol"] = 5;
    expectProtocolError([&] { parseServerMessage(j.dump()); },
                        "the server chose protocol 5, which this build (1..4) does not speak");
}

}  // namespace
}  // namespace mcvr::protocol
