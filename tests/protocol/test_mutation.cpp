// Randomized mutations of valid frames and messages, the in-process stand-in
// for a fuzz target (run it under -DCMAKE_BUILD_TYPE=Asan): whatever the
// bytes, a decoder returns a valid result or throws its documented error,
// and never crashes, reads out of bounds or allocates by a bogus length.

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/crc32c.h"
#include "tests/protocol/protocol_fixtures.h"

namespace mcvr::protocol {
namespace {

using json = nlohmann::json;

enum class Outcome { Valid, Rejected };

// Runs `decode`; a ProtocolError (or, where allowed, a CloudError) is a
// rejection, anything else escaping is a test failure naming the input.
template <typename F>
Outcome outcomeOf(F&& decode, const std::string& input, bool cloudErrorAllowed = false) {
    try {
        decode();
        return Outcome::Valid;
    } catch (const ProtocolError&) {
        return Outcome::Rejected;
    } catch (const CloudError&) {
        if (cloudErrorAllowed) return Outcome::Rejected;
        ADD_FAILURE() << "CloudError escaped for input " << input.substr(0, 200);
    } catch (const std::exception& e) {
        ADD_FAILURE() << "unexpected " << e.what() << " for input " << input.substr(0, 200);
    }
    return Outcome::Rejected;
}

std::string hexOf(const std::vector<uint8_t>& b) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string s;
    for (size_t i = 0; i < std::min<size_t>(b.size(), 96); ++i) {
        s += kDigits[b[i] >> 4];
        s += kDigits[b[i] & 15];
    }
    return s;
}

// One random edit: overwrite, flip, insert, erase, truncate, or append.
template <typename Bytes>
void mutate(Bytes& b, std::mt19937_64& rng, size_t lo = 0) {
    auto pick = [&rng](size_t n) { return n ? size_t(rng() % n) : 0; };
    const size_t at = lo + pick(b.size() > lo ? b.size() - lo : 0);
    switch (rng() % 6) {
        case 0:
            if (at < b.size()) b[at] = static_cast<typename Bytes::value_type>(rng());
            break;
        case 1:
            if (at < b.size()) b[at] ^= static_cast<typename Bytes::value_type>(1u << (rng() % 8));
            break;
        case 2:
            b.insert(b.begin() + long(std::min(at, b.size())),
                     static_cast<typename Bytes::value_type>(rng()));
            break;
        case 3:
            if (at < b.size()) b.erase(b.begin() + long(at));
            break;
        case 4:
            b.resize(std::min(b.size(), at));
            break;
        default:
            b.resize(b.size() + 1 + pick(16), static_cast<typename Bytes::value_type>(rng()));
    }
}

void reseal(std::vector<uint8_t>& frame) {
    if (frame.size() < kFrameHeaderBytes) return;
    std::span<const uint8_t> all(frame);
    storeLE32(&frame[68], crc32c(all.subspan(kFrameHeaderBytes), crc32c(all.first(68))));
}

// Sets one header field to a value chosen to hit the edges of its range.
void mutateField(std::vector<uint8_t>& frame, std::mt19937_64& rng) {
    static constexpr size_t kFields[] = {4, 6, 24, 32, 40, 48, 52, 56, 57, 58, 59, 60, 64};
    static constexpr uint32_t kValues[] = {
        0, 1, 2, 3, 4, 5, 10, 29, 30, 31, 47, 48, 255, 65535, 65536, 65537, 1u << 31, 0xFFFFFFFFu};
    const size_t at = kFields[rng() % std::size(kFields)];
    const uint32_t v = kValues[rng() % std::size(kValues)];
    if (at >= 56 && at < 60)
        frame[at] = static_cast<uint8_t>(v);
    else if (at == 4 || at == 6)
        frame[at] = static_cast<uint8_t>(v), frame[at + 1] = static_cast<uint8_t>(v >> 8);
    else
        storeLE32(&frame[at], v);
}

TEST(Mutations, FramesDecodeOrFailCleanly) {
    std::mt19937_64 rng(20030101);
    const auto f = test::makeFrame(95, 10, 7, 3, PositionEncoding::UNorm16, {"normal_oct16"});
    const CloudHeader& cloud = f.cloud.header();
    int counts[4] = {0, 0, 0, 0};  // rejected by decodeFrame, frameChunks, decodeChunk; valid
    for (int i = 0; i < 6000; ++i) {
        std::vector<uint8_t> b = f.frame;
        const int edits = 1 + int(rng() % 4);
        // Half the frames are resealed after the edits, so that the field
        // checks and the split are reached, not only the CRC.
        const bool sealed = i % 2 == 1;
        for (int e = 0; e < edits; ++e) {
            if (sealed && b.size() >= kFrameHeaderBytes && rng() % 2)
                mutateField(b, rng);
            else
                mutate(b, rng);
        }
        if (sealed) reseal(b);
        const std::string input = hexOf(b);
        FrameView view;
        if (outcomeOf([&] { view = decodeFrame(b); }, input) == Outcome::Rejected) {
            ++counts[0];
            continue;
        }
        std::vector<FrameChunk> chunks;
        if (outcomeOf([&] { chunks = frameChunks(cloud, view); }, input) == Outcome::Rejected) {
            ++counts[1];
            continue;
        }
        const auto decodeAll = [&] {
            for (const FrameChunk& c : chunks) decodeChunk(cloud, c.bytes, c.index);
        };
        ++counts[outcomeOf(decodeAll, input, true) == Outcome::Rejected ? 2 : 3];
    }
    // Each stage saw some of the inputs: the test is not only a CRC test.
    EXPECT_GT(counts[0], 1000);
    EXPECT_GT(counts[1], 100);
    EXPECT_GT(counts[2], 100);
    ::testing::Test::RecordProperty("rejected_by_frame", counts[0]);
    ::testing::Test::RecordProperty("rejected_by_split", counts[1]);
    ::testing::Test::RecordProperty("rejected_by_chunk", counts[2]);
    ::testing::Test::RecordProperty("valid", counts[3]);
}

TEST(Mutations, RandomBytesAreNeverAFrameOrAMessage) {
    std::mt19937_64 rng(7);
    for (int i = 0; i < 3000; ++i) {
        std::vector<uint8_t> b(rng() % 200);
        for (auto& x : b) x = static_cast<uint8_t>(rng());
        if (i % 3 == 0 && b.size() >= 4) std::copy_n("MCVF", 4, b.begin());
        const std::string text(b.begin(), b.end());
        const std::string input = hexOf(b);
        EXPECT_EQ(outcomeOf([&] { decodeFrame(b); }, input), Outcome::Rejected);
        EXPECT_EQ(outcomeOf([&] { parseClientMessage(text); }, input), Outcome::Rejected);
        EXPECT_EQ(outcomeOf([&] { parseServerMessage(text); }, input), Outcome::Rejected);
    }
}

// A valid result must survive its own round trip unchanged.
void checkIdempotent(const ClientMessage& m) {
    EXPECT_EQ(parseClientMessage(serialize(m)), m);
}
void checkIdempotent(const ServerMessage& m) {
    EXPECT_EQ(serialize(parseServerMessage(serialize(m))), serialize(m));
}

template <typename Message, typename Parse>
void mutateMessages(const std::vector<Message>& valid, Parse parse, uint64_t seed) {
    std::mt19937_64 rng(seed);
    int outcomes[2] = {0, 0};
    for (int i = 0; i < 4000; ++i) {
        std::string text = serialize(valid[rng() % valid.size()]);
        for (int e = 1 + int(rng() % 3); e > 0; --e) mutate(text, rng);
        Message m;
        const Outcome o = outcomeOf([&] { m = parse(text); }, text);
        if (o == Outcome::Valid) checkIdempotent(m);
        ++outcomes[o == Outcome::Valid ? 0 : 1];
    }
    EXPECT_GT(outcomes[1], 2000);
    ::testing::Test::RecordProperty("valid", outcomes[0]);
    ::testing::Test::RecordProperty("rejected", outcomes[1]);
}

TEST(Mutations, ClientMessageBytes) {
    mutateMessages(test::everyClientMessage(), parseClientMessage, 11);
}

TEST(Mutations, ServerMessageBytes) {
    mutateMessages(test::everyServerMessage(), parseServerMessage, 12);
}

// Values that sit on or past the edges of the fields' ranges and types.
std::vector<json> edgeValues() {
    return {nullptr,
            true,
            -1,
            0,
            1,
            9.5,
            10,
            60001,
            -0.5,
            1e308,
            uint64_t(1) << 48,
            (uint64_t(1) << 48) + 1,
            UINT64_MAX,
            INT64_MIN,
            "",
            "mc",
            "tent",
            "x",
            std::string(300, 'y'),
            "../x",
            json::array(),
            json::object(),
            json::array({1, 2}),
            json{{"samples", 1}},
            json{{"target_error", 1}}};
}

// Replaces, removes or adds one member somewhere in the object tree.
void mutateTree(json& j, std::mt19937_64& rng, const std::vector<json>& values) {
    json* node = &j;
    while (node->is_object() && !node->empty() && rng() % 3 == 0) {
        auto it = node->begin();
        std::advance(it, long(rng() % node->size()));
        if (!it->is_object()) break;
        node = &*it;
    }
    if (!node->is_object()) return;
    const int what = int(rng() % 3);
    if (what == 0 || node->empty()) {
        (*node)["unexpected_" + std::to_string(rng() % 3)] = values[rng() % values.size()];
        return;
    }
    auto it = node->begin();
    std::advance(it, long(rng() % node->size()));
    if (what == 1)
        node->erase(it);
    else
        *it = values[rng() % values.size()];
}

template <typename Message, typename Parse>
void mutateFields(const std::vector<Message>& valid, Parse parse, uint64_t seed) {
    std::mt19937_64 rng(seed);
    const std::vector<json> values = edgeValues();
    int outcomes[2] = {0, 0};
    for (int i = 0; i < 4000; ++i) {
        json j = json::parse(serialize(valid[rng() % valid.size()]));
        for (int e = 1 + int(rng() % 2); e > 0; --e) mutateTree(j, rng, values);
        const std::string text = j.dump();
        Message m;
        const Outcome o = outcomeOf([&] { m = parse(text); }, text);
        if (o == Outcome::Valid) checkIdempotent(m);
        ++outcomes[o == Outcome::Valid ? 0 : 1];
    }
    // Some edits keep a message valid (a value still in range, a removed
    // optional field); most must not.
    EXPECT_GT(outcomes[0], 50);
    EXPECT_GT(outcomes[1], 2000);
    ::testing::Test::RecordProperty("valid", outcomes[0]);
    ::testing::Test::RecordProperty("rejected", outcomes[1]);
}

TEST(Mutations, ClientMessageFields) {
    mutateFields(test::everyClientMessage(), parseClientMessage, 21);
}

TEST(Mutations, ServerMessageFields) {
    mutateFields(test::everyServerMessage(), parseServerMessage, 22);
}

}  // namespace
}  // namespace mcvr::protocol
