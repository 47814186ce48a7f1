// One chunk encoding for disk and wire (DESIGN.md): frames built from the
// bytes of a saved .mcpc file, as the server builds them, decode on the
// client side into exactly the samples and the image of the file itself.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/cloud/chunk_codec.h"
#include "core/cloud/chunk_schedule.h"
#include "core/cloud/cloud_format.h"
#include "core/cloud/cloud_reader.h"
#include "core/cloud/cloud_writer.h"
#include "core/render/accumulator.h"
#include "core/render/camera.h"
#include "core/sampling/preprocess.h"
#include "tests/core/volume/volume_test_files.h"
#include "tests/protocol/protocol_fixtures.h"
#include "tests/support/test_volumes.h"

namespace mcvr::protocol {
namespace {

std::vector<uint8_t> readBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Where each chunk of the file starts and ends: a walk over the chunks'
// prefixes, as a server indexes a cloud it serves.
std::vector<size_t> chunkOffsets(const std::vector<uint8_t>& file, const CloudHeader& header) {
    std::vector<size_t> offsets = {encodeFileHeader(header).size()};
    for (uint64_t c = 0; c < chunkCount(header); ++c) {
        const auto rest = std::span(file).subspan(offsets.back());
        const ChunkPrefix prefix = decodeChunkPrefix(header, rest, c);
        offsets.push_back(offsets.back() + kChunkPrefixBytes + prefix.payloadBytes + kCrcBytes);
    }
    return offsets;
}

// The server's side: frames of 1, 2, 3, ... whole chunks (sizes that grow as
// an adaptive sender's would), each payload a byte range of the file.
std::vector<std::vector<uint8_t>> framesFromFile(const std::vector<uint8_t>& file,
                                                 const CloudHeader& header) {
    const std::vector<size_t> offsets = chunkOffsets(file, header);
    EXPECT_EQ(offsets.back(), file.size());
    const uint64_t chunks = chunkCount(header);
    std::vector<std::vector<uint8_t>> frames;
    uint32_t perFrame = 1;
    for (uint64_t c = 0; c < chunks; c += perFrame, ++perFrame) {
        const uint32_t n = static_cast<uint32_t>(std::min<uint64_t>(perFrame, chunks - c));
        FrameHeader h;
        h.cloud = CloudId::fromHex(header.contentHash());
        h.sequence = frames.size();
        h.firstChunk = c;
        h.firstSample = firstSampleOfChunk(header, c);
        h.sampleCount = static_cast<uint32_t>(firstSampleOfChunk(header, c + n) - h.firstSample);
        h.chunkCount = n;
        h.layout = ChunkLayout::of(header);
        const size_t begin = offsets[c], end = offsets[c + n];
        frames.push_back(encodeFrame(h, std::span(file).subspan(begin, end - begin)));
    }
    return frames;
}

template <typename T>
bool sameValues(const std::vector<T>& a, std::span<const T> b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), b.size_bytes()) == 0);
}

struct Case {
    const char* name;
    SamplingMethod method;
    PositionEncoding positions;
    ChunkCoding coding;
    uint64_t samples;
    uint32_t chunkSamples;
    std::vector<uint32_t> schedule;
};

std::vector<Case> cases() {
    return {
        {"mc unorm16",
         SamplingMethod::MonteCarlo,
         PositionEncoding::UNorm16,
         ChunkCoding::Plain,
         5000,
         512,
         {}},
        {"qmc float32",
         SamplingMethod::QuasiMonteCarlo,
         PositionEncoding::Float32,
         ChunkCoding::Plain,
         4095,
         500,
         {}},
        {"hybrid, one chunk",
         SamplingMethod::Hybrid,
         PositionEncoding::UNorm16,
         ChunkCoding::Plain,
         2047,
         2047,
         {}},
        {"mc scheduled",
         SamplingMethod::MonteCarlo,
         PositionEncoding::UNorm16,
         ChunkCoding::Plain,
         6000,
         1024,
         {16, 64, 256}},
        {"mc set-coded",
         SamplingMethod::MonteCarlo,
         PositionEncoding::UNorm16,
         ChunkCoding::Set,
         6000,
         1024,
         {64, 256}},
    };
}

// Decoded positions must equal the file's, sample for sample, where a chunk
// keeps generation order (plain coding); set-coded chunks are sets, whose
// order the image does not see.
void expectSamePositions(const DecodedChunk& d, const FrameChunk& chunk, const PointCloud& offline,
                         const CloudHeader& header) {
    if (header.chunkCoding != ChunkCoding::Plain) return;
    const size_t first = 3 * size_t(chunk.firstSample), n = 3 * size_t(d.count);
    if (header.positions == PositionEncoding::UNorm16)
        EXPECT_TRUE(sameValues(d.unorm16, offline.unorm16().subspan(first, n)));
    else
        EXPECT_TRUE(sameValues(d.float32, offline.float32().subspan(first, n)));
}

TEST(WireBytes, StreamedChunksAreTheFilesChunksAndGiveTheSameImage) {
    const auto volume = mcvr::test::makeLumpyVolume(12, 10, 8);
    const Camera camera(volume->info(), ViewParams{30.0, 20.0}, ImageSize{64, 48});
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        PreprocessOptions options;
        options.method = c.method;
        options.samples = c.samples;
        options.chunkSamples = c.chunkSamples;
        options.chunkSchedule = c.schedule;
        options.positions = c.positions;
        options.coding = c.coding;
        const PointCloud cloud = preprocess(*volume, options);
        mcvr::test::TempDir dir;
        const auto path = dir / "lumpy.mcpc";
        saveCloud(path, cloud);
        const std::vector<uint8_t> file = readBytes(path);
        const PointCloud offline = readCloud(path);

        // The client learns the header from the "cloud" message.
        const CloudDescription sent{CloudReader(path).header(), 0, cloud.size()};
        const CloudHeader header =
            std::get<CloudDescription>(parseServerMessage(serialize(sent))).header;
        ASSERT_EQ(header.contentHash(), cloud.header().contentHash());

        Accumulator streamed(camera.size());
        uint64_t received = 0;
        for (const auto& frame : framesFromFile(file, header)) {
            for (const FrameChunk& chunk : frameChunks(header, decodeFrame(frame))) {
                ASSERT_EQ(chunk.firstSample, received);
                // Same bytes on disk and on the wire as encodeChunk makes.
                const auto encoded = encodeChunk(header, cloud, chunk.firstSample, chunk.count);
                ASSERT_TRUE(std::equal(encoded.begin(), encoded.end(), chunk.bytes.begin(),
                                       chunk.bytes.end()));
                const DecodedChunk d = decodeChunk(header, chunk.bytes, chunk.index);
                expectSamePositions(d, chunk, offline, header);
                streamed.add(header, d.positions(), camera);
                received += d.count;
            }
        }
        EXPECT_EQ(received, cloud.size());

        Accumulator fromFile(camera.size());
        fromFile.add(header, offline.positions(), camera);
        EXPECT_EQ(streamed.total(), fromFile.total());
        EXPECT_TRUE(std::equal(streamed.counts().begin(), streamed.counts().end(),
                               fromFile.counts().begin(), fromFile.counts().end()));
    }
}

}  // namespace
}  // namespace mcvr::protocol
