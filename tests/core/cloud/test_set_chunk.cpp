// Set-coded chunks: the round trip is exact at the stated precision for
// random sets, empty and one-sample chunks, duplicates and the corners of
// the frame; attributes travel with their samples; damaged chunks are
// errors that name the chunk.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <tuple>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/gap_coder.h"
#include "core/cloud/set_chunk.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

const std::vector<std::string> kAttributes = {"normal_oct16", "gradmag_f16"};

// One sample as a set element: its cell and its attribute bytes.
using Element = std::pair<uint64_t, std::vector<uint8_t>>;

template <typename Positions>
std::vector<Element> elements(const CloudHeader& h, const Positions& positions,
                              const std::vector<std::vector<uint8_t>>& attributes, size_t first,
                              size_t count) {
    const PositionGrid grid(h);
    std::vector<Element> set;
    for (size_t i = first; i < first + count; ++i) {
        Element e{grid.codeOf(&positions[3 * i]), {}};
        for (size_t a = 0; a < attributes.size(); ++a) {
            const size_t stride = attributes[a].size() / std::max<size_t>(positions.size() / 3, 1);
            e.second.insert(e.second.end(), attributes[a].begin() + long(i * stride),
                            attributes[a].begin() + long((i + 1) * stride));
        }
        set.push_back(std::move(e));
    }
    std::sort(set.begin(), set.end());
    return set;
}

std::vector<Element> cloudElements(const PointCloud& c, size_t first, size_t count) {
    std::vector<std::vector<uint8_t>> attributes;
    for (size_t a = 0; a < c.attributeCount(); ++a)
        attributes.emplace_back(c.attribute(a).begin(), c.attribute(a).end());
    if (c.header().positions == PositionEncoding::UNorm16)
        return elements(c.header(), c.unorm16(), attributes, first, count);
    return elements(c.header(), c.float32(), attributes, first, count);
}

std::vector<Element> chunkElements(const CloudHeader& h, const DecodedChunk& d) {
    if (d.encoding == PositionEncoding::UNorm16)
        return elements(h, d.unorm16, d.attributes, 0, d.count);
    return elements(h, d.float32, d.attributes, 0, d.count);
}

// The decoded chunk as a cloud of its own, to encode it again.
PointCloud asCloud(CloudHeader h, const DecodedChunk& d) {
    h.sampleCount = d.count;
    PointCloud c(h);
    std::copy(d.unorm16.begin(), d.unorm16.end(), c.unorm16().begin());
    std::copy(d.float32.begin(), d.float32.end(), c.float32().begin());
    for (size_t a = 0; a < d.attributes.size(); ++a)
        std::copy(d.attributes[a].begin(), d.attributes[a].end(), c.attribute(a).begin());
    return c;
}

void expectExactRoundTrip(const PointCloud& cloud, uint64_t first, uint32_t count) {
    const CloudHeader& h = cloud.header();
    const std::vector<uint8_t> bytes = encodeChunk(h, cloud, first, count);
    const DecodedChunk d = decodeChunk(h, bytes, 0);
    ASSERT_EQ(d.count, count);
    EXPECT_EQ(chunkElements(h, d), cloudElements(cloud, first, count));
    // Curve order, and the stream is canonical: decoded samples encode to the same bytes.
    const PositionGrid grid(h);
    const PositionBlock b = d.positions();
    for (uint32_t i = 1; i < count; ++i)
        ASSERT_LE(
            b.unorm16 ? grid.codeOf(b.unorm16 + 3 * (i - 1)) : grid.codeOf(b.float32 + 3 * (i - 1)),
            b.unorm16 ? grid.codeOf(b.unorm16 + 3 * i) : grid.codeOf(b.float32 + 3 * i));
    EXPECT_EQ(encodeChunk(h, asCloud(h, d), 0, count), bytes);
}

TEST(SetChunk, RoundTripIsExactAtThePrecisionForRandomSets) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
        for (double p : {0.0625, 0.25, 1.0, 4.0})
            for (bool withAttributes : {false, true}) {
                SCOPED_TRACE(encodingName(e) + " precision " + std::to_string(p) +
                             (withAttributes ? " with attributes" : ""));
                const CloudHeader h =
                    test::makeSetHeader(3000, {}, 4096, p, e,
                                        withAttributes ? kAttributes : std::vector<std::string>{});
                const PointCloud cloud = test::makeCloudFor(h, uint64_t(p * 100));
                expectExactRoundTrip(cloud, 0, 3000);
                expectExactRoundTrip(cloud, 1234, 7);
            }
}

// fill() hashes eight counters at a time where the processor can; it must
// give at()'s bits for every start (odd ones too) and length.
TEST(SetChunk, JitterFillGivesTheBitsOfAt) {
    for (const uint64_t seed : {uint64_t(0), uint64_t(12345), ~uint64_t(0)}) {
        const CellJitter jitter(seed);
        for (const uint64_t first :
             {uint64_t(0), uint64_t(1), uint64_t(4096), uint64_t(77777), (uint64_t(1) << 40) + 2})
            for (const int n : {1, 2, 15, 16, 17, 32, 100}) {
                std::vector<uint32_t> filled(static_cast<size_t>(n)), scalar(filled.size());
                jitter.fill(first, n, filled.data());
                jitter.fillScalar(first, n, scalar.data());
                for (int i = 0; i < n; ++i) {
                    ASSERT_EQ(filled[size_t(i)], jitter.at(first + uint64_t(i)))
                        << "seed " << seed << " slot " << first + uint64_t(i);
                    ASSERT_EQ(scalar[size_t(i)], jitter.at(first + uint64_t(i)));
                }
            }
    }
}

// Every decoding loop the processor can run gives the portable loop's
// positions, over grids from one to sixteen bits an axis (shifts above and
// below 8) and reads of every length.
TEST(SetChunk, EveryDecodeFormGivesThePortablePositions) {
    for (double p : {0.0625, 0.25, 1.0, 4.0, 16.0}) {
        SCOPED_TRACE("precision " + std::to_string(p));
        const CloudHeader h = test::makeSetHeader(5000, {}, 8192, p, PositionEncoding::UNorm16);
        const PointCloud cloud = test::makeCloudFor(h, uint64_t(p * 16) + 3);
        const std::vector<uint8_t> bytes = encodeChunk(h, cloud, 0, 5000);
        const PositionGrid grid(h);
        const auto payload = std::span<const uint8_t>(bytes).subspan(
            kChunkPrefixBytes, bytes.size() - kChunkPrefixBytes - 4);
        std::vector<uint16_t> portable;
        for (SetDecodeForm form : {SetDecodeForm::Portable, SetDecodeForm::Pext,
                                   SetDecodeForm::Avx512, SetDecodeForm::Avx512Vbmi}) {
            SetPositionReader reader(h, grid, payload, 5000, 0);
            reader.useForm(form);
            std::vector<uint16_t> q(3 * 5000 + 3, 7);
            // Reads of growing lengths (whole gap blocks), then the rest.
            uint32_t done = 0;
            for (uint32_t n = 32; done < 5000; n += 32)
                done += reader.read(q.data() + 3 * done, std::min<uint32_t>(n, 5000 - done));
            reader.finish();
            ASSERT_EQ(q.back(), 7) << "wrote past the end";
            q.pop_back();
            if (portable.empty()) portable = q;
            const auto diff = std::mismatch(q.begin(), q.end(), portable.begin());
            ASSERT_TRUE(diff.first == q.end())
                << "form " << int(form) << " word " << (diff.first - q.begin()) << ": "
                << *diff.first << " against " << *diff.second;
        }
    }
}

TEST(SetChunk, EmptyAndOneSampleChunks) {
    const PointCloud cloud = test::makeCloudFor(
        test::makeSetHeader(5, {}, 10, 0.25, PositionEncoding::UNorm16, kAttributes));
    expectExactRoundTrip(cloud, 0, 0);
    expectExactRoundTrip(cloud, 5, 0);
    for (uint64_t k = 0; k < 5; ++k) expectExactRoundTrip(cloud, k, 1);
    const std::vector<uint8_t> empty = encodeChunk(cloud.header(), cloud, 0, 0);
    EXPECT_EQ(empty.size(), kChunkPrefixBytes + 4 + kCrcBytes);  // the stream length alone
}

TEST(SetChunk, DuplicatesAndTheCornersOfTheFrame) {
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32}) {
        CloudHeader h = test::makeSetHeader(200, {}, 256, 0.25, e, kAttributes);
        PointCloud cloud = test::makeCloudFor(h);
        const PositionFrame& f = h.frame;
        for (uint64_t k = 0; k < 200; ++k) {
            // Eight corners, each 20 times, then 40 copies of one inner point.
            const int corner = int(k % 8);
            const glm::dvec3 c(corner & 1 ? f.hi.x : f.lo.x, corner & 2 ? f.hi.y : f.lo.y,
                               corner & 4 ? f.hi.z : f.lo.z);
            cloud.set(k, k < 160 ? c : glm::dvec3(1.3, 2.2, 0.4));
        }
        expectExactRoundTrip(cloud, 0, 200);
        const DecodedChunk d = decodeChunk(h, encodeChunk(h, cloud, 0, 200), 0);
        // Duplicates decode at distinct jitters: no two samples at one point.
        std::vector<std::tuple<double, double, double>> points;
        for (uint32_t i = 0; i < d.count; ++i) {
            const glm::dvec3 u =
                e == PositionEncoding::UNorm16
                    ? f.decode(
                          glm::dvec3(d.unorm16[3 * i], d.unorm16[3 * i + 1], d.unorm16[3 * i + 2]))
                    : glm::dvec3(d.float32[3 * i], d.float32[3 * i + 1], d.float32[3 * i + 2]);
            for (int a = 0; a < 3; ++a) {
                EXPECT_GE(u[a], f.lo[a]);
                EXPECT_LE(u[a], f.hi[a]);
            }
            points.emplace_back(u.x, u.y, u.z);
        }
        std::sort(points.begin(), points.end());
        EXPECT_EQ(std::unique(points.begin(), points.end()) - points.begin(), 200);
    }
}

TEST(SetChunk, SnappedCloudsAreStoredWithoutLoss) {
    // Precisions whose unorm16 cells take more, exactly and fewer than 8
    // of the 16 bits on some axis, so that every form of jitter slice the
    // decoders compute is compared with PositionGrid::place.
    for (PositionEncoding e : {PositionEncoding::UNorm16, PositionEncoding::Float32})
        for (double precision : {0.125, 1.0 / 32, 1.0 / 1024}) {
            SCOPED_TRACE(encodingName(e) + " precision " + std::to_string(precision));
            PointCloud cloud = test::makeCloudFor(
                test::makeSetHeader(5000, {100, 900}, 2000, precision, e, kAttributes));
            snapToCells(cloud);
            const PointCloud once = cloud;
            snapToCells(cloud);
            EXPECT_TRUE(test::sameSamples(cloud, once)) << "snapping twice moves samples";
            // Every chunk decodes to exactly the snapped samples, as a set.
            const CloudHeader& h = cloud.header();
            for (uint64_t c = 0; c < chunkCount(h); ++c) {
                const uint64_t first = firstSampleOfChunk(h, c);
                const uint32_t n = chunkSampleCount(h, c);
                const DecodedChunk d = decodeChunk(h, encodeChunk(h, cloud, first, n), c);
                const PointCloud decoded = asCloud(h, d);
                auto bytesOf = [](const PointCloud& p, uint64_t from, uint32_t count) {
                    const size_t stride =
                        p.header().positions == PositionEncoding::UNorm16 ? 6 : 12;
                    const auto* raw = p.header().positions == PositionEncoding::UNorm16
                                          ? reinterpret_cast<const uint8_t*>(p.unorm16().data())
                                          : reinterpret_cast<const uint8_t*>(p.float32().data());
                    std::vector<std::string> samples;
                    for (uint64_t k = from; k < from + count; ++k) {
                        std::string s(reinterpret_cast<const char*>(raw + k * stride), stride);
                        for (size_t a = 0; a < p.attributeCount(); ++a) {
                            const size_t w = size_t(p.attributeStride(a));
                            s.append(reinterpret_cast<const char*>(p.attribute(a).data() + k * w),
                                     w);
                        }
                        samples.push_back(std::move(s));
                    }
                    std::sort(samples.begin(), samples.end());
                    return samples;
                };
                ASSERT_EQ(bytesOf(decoded, 0, n), bytesOf(cloud, first, n)) << "chunk " << c;
            }
        }
    EXPECT_THROW(snapToCells(*std::make_unique<PointCloud>(test::makeHeader(5))), CloudError);
}

TEST(SetChunk, ShuffleTakesTheDocumentedSubset) {
    const CloudHeader h =
        test::makeSetHeader(1000, {}, 1000, 0.25, PositionEncoding::UNorm16, kAttributes);
    const PointCloud cloud = test::makeCloudFor(h);
    const std::vector<uint8_t> bytes = encodeChunk(h, cloud, 0, 1000);
    DecodedChunk whole = decodeChunk(h, bytes, 0), part = whole;
    shuffleChunk(h, 0, whole, 1000);
    shuffleChunk(h, 0, part, 300);
    // The same first 300 either way, still a permutation of the chunk.
    EXPECT_EQ(std::vector<uint16_t>(whole.unorm16.begin(), whole.unorm16.begin() + 900),
              std::vector<uint16_t>(part.unorm16.begin(), part.unorm16.begin() + 900));
    EXPECT_EQ(chunkElements(h, whole), chunkElements(h, decodeChunk(h, bytes, 0)));
    EXPECT_NE(whole.unorm16, decodeChunk(h, bytes, 0).unorm16);
    // Another seed draws another subset.
    CloudHeader other = h;
    other.seed ^= 1;
    DecodedChunk reseeded = decodeChunk(h, bytes, 0);
    shuffleChunk(other, 0, reseeded, 300);
    EXPECT_NE(std::vector<uint16_t>(reseeded.unorm16.begin(), reseeded.unorm16.begin() + 900),
              std::vector<uint16_t>(part.unorm16.begin(), part.unorm16.begin() + 900));
    EXPECT_THROW(shuffleChunk(h, 0, part, 1001), ArgumentError);
}

class SetChunkErrors : public ::testing::Test {
  protected:
    CloudHeader header =
        test::makeSetHeader(2000, {}, 4096, 0.25, PositionEncoding::UNorm16, kAttributes);
    PointCloud cloud = test::makeCloudFor(header);
    std::vector<uint8_t> bytes = encodeChunk(header, cloud, 0, 2000);

    std::string message(std::vector<uint8_t> bad, bool fixCrc) const {
        if (fixCrc) {
            const size_t payload = loadLE32(&bad[8]);
            if (kChunkPrefixBytes + payload + kCrcBytes == bad.size())
                storeLE32(&bad[kChunkPrefixBytes + payload],
                          crc32c(std::span(bad).subspan(4, 8 + payload)));
        }
        try {
            (void)decodeChunk(header, bad, 7);
        } catch (const CloudError& e) {
            return e.what();
        }
        return "(no CloudError)";
    }
};

TEST_F(SetChunkErrors, FlippedByteIsACrcErrorNamingTheChunk) {
    std::vector<uint8_t> bad = bytes;
    bad[kChunkPrefixBytes + 20] ^= 0x10;
    const std::string m = message(bad, false);
    EXPECT_EQ(m.rfind("chunk 7: CRC32C mismatch", 0), 0u) << m;
}

TEST_F(SetChunkErrors, ImpossibleLengthsFailBeforeAllocating) {
    for (uint32_t length : {0u, 3u, 0xFFFFFFFFu}) {
        std::vector<uint8_t> bad = bytes;
        storeLE32(&bad[8], length);
        const std::string m = message(bad, false);
        EXPECT_NE(m.find("chunk 7: payload length " + std::to_string(length)), std::string::npos)
            << m;
        EXPECT_NE(m.find("set-coded chunk of 2000 samples takes"), std::string::npos) << m;
    }
}

TEST_F(SetChunkErrors, ForgedStreamsAreErrorsNamingTheChunk) {
    // With a valid CRC, only the decoder's own checks stand between damaged
    // bytes and a cloud: a stream length that does not add up, a stream
    // that ends early or late, codes outside the grid.
    std::vector<uint8_t> longer = bytes;
    storeLE32(&longer[kChunkPrefixBytes], loadLE32(&longer[kChunkPrefixBytes]) + 1);
    EXPECT_NE(message(longer, true).find("does not hold its position stream"), std::string::npos);

    std::mt19937_64 rng(23);
    int rejected = 0, trials = 0;
    const size_t streamEnd = kChunkPrefixBytes + 4 + loadLE32(&bytes[kChunkPrefixBytes]);
    for (; trials < 3000; ++trials) {
        std::vector<uint8_t> bad = bytes;
        const size_t at = kChunkPrefixBytes + 4 + rng() % (streamEnd - kChunkPrefixBytes - 4);
        bad[at] ^= uint8_t(1 + rng() % 255);
        const std::string m = message(bad, true);
        if (m == "(no CloudError)") continue;
        ++rejected;
        ASSERT_EQ(m.rfind("chunk 7: ", 0), 0u) << m;
        ASSERT_NE(m.find("corrupted"), std::string::npos) << m;
    }
    // The CRC is what catches damage; these checks keep a forgery from
    // crashing the decoder or placing samples outside the grid. Rice codes
    // resynchronise within a few gaps, so most single-byte forgeries are
    // other valid sets (measured: 30 % are rejected).
    EXPECT_GT(rejected, trials / 10);
}

TEST_F(SetChunkErrors, CodesOutsideTheGridAreErrors) {
    // A chunk whose one gap jumps past the last cell of the grid.
    CloudHeader h = test::makeSetHeader(1, {}, 10, 0.25);
    const PositionGrid grid(h);
    std::vector<uint8_t> stream;
    GapWriter writer(stream, grid.codeLimit() / 2);
    writer.put(grid.codeLimit() - 1);  // x = y = z = 2^B - 1 lies outside 32 x 24 x 16
    writer.finish();
    std::vector<uint8_t> chunk(kChunkPrefixBytes + 4);
    storeLE32(&chunk[0], kChunkMagic);
    storeLE32(&chunk[4], 1);
    storeLE32(&chunk[8], uint32_t(4 + stream.size()));
    storeLE32(&chunk[12], uint32_t(stream.size()));
    chunk.insert(chunk.end(), stream.begin(), stream.end());
    chunk.resize(chunk.size() + 4);
    storeLE32(&chunk[chunk.size() - 4], crc32c(std::span(chunk).subspan(4, chunk.size() - 8)));
    try {
        (void)decodeChunk(h, chunk, 3);
        FAIL() << "accepted a code outside the grid";
    } catch (const CloudError& e) {
        EXPECT_NE(std::string(e.what()).find("chunk 3: set-coded positions fall outside"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace mcvr
