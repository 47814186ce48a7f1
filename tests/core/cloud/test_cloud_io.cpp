// Whole clouds through in-memory streams: round trips, prefix reads, a cut
// at every byte, corrupted bytes and failing outputs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <new>
#include <random>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

const std::vector<std::string> kAttributes = {"normal_oct32", "gradmag_f16"};

PointCloud prefixOf(const PointCloud& cloud, uint64_t n) {
    PointCloud p = cloud;
    p.resize(n);
    return p;
}

/// A readable stream that cannot seek or tell, like a pipe.
class ForwardOnlyBuf final : public std::streambuf {
  public:
    explicit ForwardOnlyBuf(std::string data) : data_(std::move(data)) {
        setg(data_.data(), data_.data(), data_.data() + data_.size());
    }

  private:
    std::string data_;
};

/// An output that accepts `limit` bytes and then fails, as a full disk does.
class FailingBuf final : public std::streambuf {
  public:
    explicit FailingBuf(std::streamsize limit) : limit_(limit) {}

  protected:
    int_type overflow(int_type ch) override {
        if (written_ >= limit_ || traits_type::eq_int_type(ch, traits_type::eof()))
            return traits_type::eof();
        ++written_;
        return ch;
    }
    std::streamsize xsputn(const char*, std::streamsize n) override {
        const std::streamsize take = std::min(n, limit_ - written_);
        written_ += take;
        return take;
    }

  private:
    std::streamsize limit_;
    std::streamsize written_ = 0;
};

std::string readMessage(const std::string& bytes, uint64_t prefix = kAllSamples) {
    std::istringstream in(bytes);
    try {
        CloudReader reader(in, "mem.mcpc");
        (void)readCloud(reader, prefix);
    } catch (const CloudError& e) {
        return e.what();
    } catch (const std::bad_alloc&) {
        return "(bad_alloc)";
    }
    return "(no CloudError)";
}

void expectMentions(const std::string& message, const std::vector<std::string>& parts) {
    for (const auto& part : parts)
        EXPECT_NE(message.find(part), std::string::npos) << "\"" << message << "\" lacks " << part;
}

/// `file` with its header JSON replaced by `json` (CRC and length fixed up).
std::string withHeaderJson(const std::string& file, const std::string& json) {
    std::string out = file.substr(0, kFileHeaderPrefixBytes);
    test::putLE32(out, 12, uint32_t(json.size()));
    out += json;
    out.resize(out.size() + 4);
    const auto* p = reinterpret_cast<const uint8_t*>(json.data());
    test::putLE32(out, out.size() - 4, crc32c({p, json.size()}));
    return out + file.substr(test::fileHeaderBytes(file));
}

std::string headerJsonOf(const std::string& file) {
    return file.substr(kFileHeaderPrefixBytes, test::fileHeaderBytes(file) - 20);
}

class CloudFile : public ::testing::Test {
  protected:
    PointCloud cloud = test::makeCloud(25, 10, PositionEncoding::UNorm16, kAttributes);
    std::string bytes = test::cloudBytes(cloud);
    size_t headerBytes = test::fileHeaderBytes(bytes);
    size_t chunk = chunkBytes(cloud.header(), 10);  ///< bytes of a full chunk

    size_t chunkStart(uint64_t index) const { return headerBytes + index * chunk; }
};

TEST(CloudIo, WholeCloudRoundTripIsBitExact) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
        for (const auto& attributes : {std::vector<std::string>{}, kAttributes}) {
            for (uint64_t samples : {0ull, 1ull, 10ull, 25ull, 1000ull}) {
                const PointCloud cloud = test::makeCloud(samples, 10, e, attributes, samples);
                const std::string bytes = test::cloudBytes(cloud);
                size_t expectedSize = test::fileHeaderBytes(bytes);
                for (uint64_t c = 0; c < chunkCount(cloud.header()); ++c)
                    expectedSize += chunkBytes(cloud.header(), chunkSampleCount(cloud.header(), c));
                EXPECT_EQ(bytes.size(), expectedSize);

                std::istringstream in(bytes);
                const PointCloud read = readCloud(in);
                EXPECT_TRUE(test::sameSamples(read, cloud)) << samples << " samples";
                EXPECT_EQ(read.header().contentHash(), cloud.header().contentHash());
                EXPECT_EQ(read.header().totalMass, cloud.header().totalMass);
                EXPECT_EQ(read.header().volume.name, "phantom");
            }
        }
    }
}

TEST(CloudIo, ANameThatIsNotUtf8IsWrittenWithReplacementCharacters) {
    PointCloud cloud = test::makeCloud(3);
    cloud.header().volume.name = "scan\xff\xfe";
    std::istringstream in(test::cloudBytes(cloud));
    const PointCloud read = readCloud(in);
    EXPECT_EQ(read.header().volume.name, "scan\xef\xbf\xbd\xef\xbf\xbd");
    EXPECT_EQ(read.header().contentHash(), cloud.header().contentHash());
}

TEST(CloudIo, ExtraHeaderFieldsSurviveAFile) {
    PointCloud cloud = test::makeCloud(3);
    cloud.header().extra["generator"] = R"({"tool":"mcvr","version":[0,1]})";
    std::istringstream in(test::cloudBytes(cloud));
    EXPECT_EQ(readCloud(in).header().extra, cloud.header().extra);
}

TEST_F(CloudFile, ReaderWalksTheChunksInOrder) {
    std::istringstream in(bytes);
    CloudReader reader(in, "mem.mcpc");
    EXPECT_EQ(reader.header().contentHash(), cloud.header().contentHash());
    const uint32_t counts[] = {10, 10, 5};
    for (uint32_t count : counts) {
        const std::optional<DecodedChunk> c = reader.next();
        ASSERT_TRUE(c.has_value());
        EXPECT_EQ(c->count, count);
    }
    EXPECT_EQ(reader.samplesRead(), 25u);
    EXPECT_EQ(reader.chunksRead(), 3u);
    EXPECT_FALSE(reader.next().has_value());
    EXPECT_FALSE(reader.next().has_value());
    EXPECT_FALSE(reader.truncated());
    EXPECT_EQ(reader.warning(), "");
}

TEST_F(CloudFile, PrefixReadsCutTheLastChunk) {
    for (uint64_t prefix : {uint64_t(0), uint64_t(3), uint64_t(10), uint64_t(17), uint64_t(20),
                            uint64_t(24), uint64_t(25), uint64_t(26), kAllSamples}) {
        std::istringstream in(bytes);
        std::string warning = "stale";
        const PointCloud read = readCloud(in, prefix, &warning);
        const uint64_t n = std::min<uint64_t>(prefix, 25);
        EXPECT_EQ(read.size(), n) << prefix;
        EXPECT_EQ(read.header().sampleCount, n);
        EXPECT_TRUE(test::sameSamples(read, prefixOf(cloud, n))) << prefix;
        EXPECT_EQ(warning, "") << prefix;
    }
}

TEST_F(CloudFile, PrefixReadsFromAStreamThatCannotSeek) {
    ForwardOnlyBuf buffer(bytes);
    std::istream in(&buffer);
    CloudReader reader(in, "pipe");
    EXPECT_FALSE(reader.bytesRemaining().has_value());
    EXPECT_TRUE(test::sameSamples(readCloud(reader, 17), prefixOf(cloud, 17)));
}

TEST_F(CloudFile, TruncationAtEveryByte) {
    for (size_t cut = 0; cut < bytes.size(); ++cut) {
        std::istringstream in(bytes.substr(0, cut));
        if (cut < headerBytes) {
            const std::string message = readMessage(bytes.substr(0, cut));
            expectMentions(message,
                           {"mem.mcpc", cut == 0 ? "empty" : "truncated inside its header"});
            continue;
        }
        CloudReader reader(in, "cut.mcpc");
        std::string warning;
        const PointCloud read = readCloud(reader, kAllSamples, &warning);
        const uint64_t wholeChunks = (cut - headerBytes) / chunk;
        const uint64_t readable = std::min<uint64_t>(10 * wholeChunks, 25);
        ASSERT_EQ(read.size(), readable) << "cut at " << cut;
        EXPECT_TRUE(test::sameSamples(read, prefixOf(cloud, readable)));
        EXPECT_TRUE(reader.truncated());
        EXPECT_EQ(warning,
                  "cut.mcpc is truncated: " + std::to_string(readable) + " of 25 samples readable");
        EXPECT_EQ(reader.warning(), warning);
    }
}

TEST_F(CloudFile, PrefixBeforeATruncationHasNoWarning) {
    std::istringstream in(bytes.substr(0, chunkStart(2) + 20));
    std::string warning = "stale";
    const PointCloud read = readCloud(in, 15, &warning);
    EXPECT_EQ(read.size(), 15u);
    EXPECT_EQ(warning, "");
}

TEST_F(CloudFile, FlippedPayloadByteIsACrcErrorNamingTheChunk) {
    std::string bad = bytes;
    bad[chunkStart(2) + kChunkPrefixBytes + 3] ^= 0x01;
    expectMentions(readMessage(bad), {"mem.mcpc: chunk 2:", "CRC32C mismatch"});
    // The chunks before the damage still read.
    std::istringstream in(bad);
    CloudReader reader(in, "mem.mcpc");
    EXPECT_TRUE(reader.next().has_value());
    EXPECT_TRUE(reader.next().has_value());
    EXPECT_THROW(reader.next(), CloudError);
}

TEST_F(CloudFile, BadChunkMagic) {
    std::string bad = bytes;
    bad[chunkStart(1) + 2] = 'X';
    expectMentions(readMessage(bad), {"mem.mcpc: chunk 1:", "magic", "CHXK"});
}

TEST_F(CloudFile, ImpossiblePayloadLengthDoesNotAllocate) {
    for (uint32_t length : {1u << 31, 0xFFFFFFFFu, 7u}) {
        std::string bad = bytes;
        test::putLE32(bad, chunkStart(0) + 8, length);
        expectMentions(readMessage(bad),
                       {"mem.mcpc: chunk 0:", "payload length " + std::to_string(length)});
    }
}

TEST_F(CloudFile, ChunkCountOtherThanTheHeaderImpliesIsAnError) {
    std::string bad = bytes;
    test::putLE32(bad, chunkStart(1) + 4, 5);
    test::putLE32(bad, chunkStart(1) + 8, uint32_t(chunkPayloadBytes(cloud.header(), 5)));
    expectMentions(readMessage(bad), {"mem.mcpc: chunk 1:", "holds 5 samples; expected 10"});
}

TEST_F(CloudFile, DataAfterTheLastChunkIsAnError) {
    expectMentions(readMessage(bytes + "x"), {"mem.mcpc has data after its last chunk"});
    expectMentions(readMessage(test::cloudBytes(test::makeCloud(0)) + "CHNK"),
                   {"mem.mcpc has data after its last chunk"});
    // A prefix read stops before the end and never sees it.
    EXPECT_EQ(readMessage(bytes + "x", 20), "(no CloudError)");
}

TEST_F(CloudFile, WrongFileMagic) {
    std::string bad = bytes;
    bad.replace(0, 6, "GIF89a");
    expectMentions(readMessage(bad), {"mem.mcpc is not an mcvr point cloud (magic \"GIF89aUD\""});
    expectMentions(readMessage("PK\x03\x04"), {"mem.mcpc is not an mcvr point cloud"});
}

TEST_F(CloudFile, FutureAndZeroFormatVersions) {
    std::string bad = bytes;
    test::putLE32(bad, 8, 4);
    EXPECT_EQ(readMessage(bad),
              "mem.mcpc has format version 4; this build reads versions 1..3: upgrade mcvr");
    test::putLE32(bad, 8, 0);
    expectMentions(readMessage(bad), {"mem.mcpc has format version 0", "corrupted"});
}

TEST_F(CloudFile, HeaderJsonLengthIsCappedBeforeAllocating) {
    std::string bad = bytes;
    test::putLE32(bad, 12, 1u << 31);
    expectMentions(readMessage(bad), {"mem.mcpc", "2147483648", "exceeds the limit"});
    test::putLE32(bad, 12, kMaxHeaderJsonBytes);  // allowed, but the file is shorter
    expectMentions(readMessage(bad), {"mem.mcpc is truncated inside its header"});
}

TEST_F(CloudFile, HeaderJsonCorruption) {
    std::string bad = bytes;
    bad[kFileHeaderPrefixBytes + 5] ^= 0x20;
    expectMentions(readMessage(bad), {"mem.mcpc: header CRC32C mismatch"});
    expectMentions(readMessage(withHeaderJson(bytes, "{\"volume\": [1, 2")),
                   {"mem.mcpc: header JSON is malformed"});
    expectMentions(readMessage(withHeaderJson(bytes, "{\"name\": \"\xff\xfe\"}")),
                   {"mem.mcpc: header JSON is malformed"});
}

TEST_F(CloudFile, HeaderJsonMissingAField) {
    nlohmann::json j = nlohmann::json::parse(headerJsonOf(bytes));
    ASSERT_EQ(j.at("kernel"), "tent");
    j.erase("kernel");
    EXPECT_EQ(readMessage(withHeaderJson(bytes, j.dump())),
              "mem.mcpc: cloud header: required field \"kernel\" is missing");
    // The file header itself is sound: the unchanged JSON reads.
    EXPECT_EQ(readMessage(withHeaderJson(bytes, headerJsonOf(bytes))), "(no CloudError)");
}

// Every byte of a file is covered by a magic, a version check, a length
// check or a CRC, so any change to the bytes is a CloudError: never a crash,
// a bad_alloc or a silently different cloud.
TEST_F(CloudFile, EveryRandomMutationIsACloudError) {
    std::mt19937_64 rng(17);
    for (int trial = 0; trial < 3000; ++trial) {
        std::string bad = bytes;
        const int edits = 1 + int(rng() % 3);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % bad.size();
            if (rng() % 2 == 0 && at + 4 <= bad.size())
                test::putLE32(bad, at, static_cast<uint32_t>(rng()));
            else
                bad[at] = static_cast<char>(bad[at] ^ (1 + rng() % 255));
        }
        if (bad == bytes) continue;
        const std::string message = readMessage(bad);
        ASSERT_EQ(message.rfind("mem.mcpc", 0), 0u) << "trial " << trial << ": " << message;
    }
}

TEST_F(CloudFile, ReadCloudNeedsAFreshReader) {
    std::istringstream in(bytes);
    CloudReader reader(in);
    ASSERT_TRUE(reader.next().has_value());
    EXPECT_THROW(readCloud(reader), ArgumentError);
}

TEST(CloudIo, ClaimedSampleCountDoesNotDriveAllocation) {
    // A header that claims 2^40 samples, followed by a single chunk.
    const PointCloud small = test::makeCloud(10);
    CloudHeader claimed = small.header();
    claimed.sampleCount = uint64_t(1) << 40;
    const std::vector<uint8_t> head = encodeFileHeader(claimed);
    const std::vector<uint8_t> chunk = encodeChunk(claimed, small, 0, 10);
    std::string bytes(head.begin(), head.end());
    bytes.append(chunk.begin(), chunk.end());

    std::istringstream seekable(bytes);
    std::string warning;
    EXPECT_EQ(readCloud(seekable, kAllSamples, &warning).size(), 10u);
    EXPECT_EQ(warning, "point cloud stream is truncated: 10 of 1099511627776 samples readable");
    ForwardOnlyBuf buffer(bytes);
    std::istream pipe(&buffer);
    EXPECT_EQ(readCloud(pipe).size(), 10u);
}

TEST(CloudIo, WriteFailureAtEveryByteIsACloudError) {
    const PointCloud cloud = test::makeCloud(25, 10, PositionEncoding::Float32, kAttributes);
    const std::string bytes = test::cloudBytes(cloud);
    for (size_t limit = 0; limit < bytes.size(); ++limit) {
        FailingBuf buffer{std::streamsize(limit)};
        std::ostream out(&buffer);
        EXPECT_THROW(writeCloud(out, cloud), CloudError) << "failing after " << limit << " bytes";
    }
    FailingBuf enough{std::streamsize(bytes.size())};
    std::ostream out(&enough);
    EXPECT_NO_THROW(writeCloud(out, cloud));
}

TEST(CloudIo, ProgressReportsEveryChunk) {
    std::vector<std::pair<uint64_t, uint64_t>> calls;
    std::ostringstream out;
    writeCloud(out, test::makeCloud(25),
               [&](uint64_t done, uint64_t total) { calls.emplace_back(done, total); });
    const std::vector<std::pair<uint64_t, uint64_t>> expected = {{10, 25}, {20, 25}, {25, 25}};
    EXPECT_EQ(calls, expected);
}

TEST(CloudIo, AnInvalidHeaderIsNeverWritten) {
    PointCloud cloud = test::makeCloud(5);
    cloud.header().totalMass = std::nan("");
    std::ostringstream out;
    try {
        writeCloud(out, cloud);
        FAIL() << "expected a CloudError";
    } catch (const CloudError& e) {
        expectMentions(e.what(), {"invalid header", "\"totalMass\""});
    }
    EXPECT_TRUE(out.str().empty());
}

}  // namespace
}  // namespace mcvr
