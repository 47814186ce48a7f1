// Streaming decompression on in-memory streams: gzip, zlib and multi-member
// gzip in pieces of any size, rewinding, and the two ways data go wrong
// (cut off: a short read; corrupt: zlib's message).

#include <sstream>

#include <gtest/gtest.h>

#include "core/volume_io/inflate_stream.h"
#include "core/volume_io/stream_volume.h"
#include "tests/core/volume/volume_test_files.h"

namespace mcvr {
namespace {

std::unique_ptr<ByteStream> memory(const std::string& bytes) {
    return std::make_unique<IstreamByteStream>(std::make_unique<std::istringstream>(bytes), 0,
                                               "memory");
}

// A megabyte that compresses but not to nothing, so that the compressed
// stream spans several of the reader's input buffers.
std::string sampleData() {
    std::string s;
    uint32_t x = 12345;
    for (int i = 0; i < (1 << 20); ++i) {
        x = x * 1664525u + 1013904223u;
        s += static_cast<char>((x >> 24) % 16 + (i / 4096) % 7);
    }
    return s;
}

std::string readAllIn(ByteStream& s, size_t piece) {
    std::string out;
    std::vector<std::byte> buffer(piece);
    for (;;) {
        const size_t got = s.read(buffer);
        out.append(reinterpret_cast<const char*>(buffer.data()), got);
        if (got < piece) return out;
    }
}

TEST(InflateStream, GzipAndZlibInPiecesOfAnySize) {
    const std::string data = sampleData();
    for (const std::string& packed : {test::gzipBytes(data), test::zlibBytes(data)}) {
        for (size_t piece : {size_t(7), size_t(65536), size_t(1) << 20, size_t(3) << 20}) {
            InflateStream s(memory(packed), "m");
            EXPECT_EQ(readAllIn(s, piece), data) << piece;
        }
    }
}

TEST(InflateStream, MultiMemberGzipIsOneStream) {
    const std::string a = sampleData().substr(0, 300000), b = "and then some more";
    InflateStream s(memory(test::gzipBytes(a) + test::gzipBytes(b)), "m");
    EXPECT_EQ(readAllIn(s, 4096), a + b);
}

TEST(InflateStream, RewindRestartsDecompression) {
    const std::string data = sampleData();
    InflateStream s(memory(test::gzipBytes(data)), "m");
    std::vector<std::byte> part(1000);
    ASSERT_EQ(s.read(part), part.size());
    s.rewind();
    EXPECT_EQ(readAllIn(s, 1 << 16), data);
    s.rewind();
    EXPECT_EQ(readAllIn(s, 1 << 16), data);
}

TEST(InflateStream, CutOffDataIsAShortRead) {
    const std::string data = sampleData();
    const std::string packed = test::gzipBytes(data);
    InflateStream s(memory(packed.substr(0, packed.size() / 3)), "m");
    const std::string got = readAllIn(s, 1 << 16);
    EXPECT_LT(got.size(), data.size());
    EXPECT_EQ(got, data.substr(0, got.size()));
}

TEST(InflateStream, CorruptDataThrowsZlibsMessage) {
    std::string packed = test::gzipBytes(sampleData());
    for (size_t i = 1000; i < 1100; ++i) packed[i] = static_cast<char>(~packed[i]);
    InflateStream s(memory(packed), "the/file.gz");
    test::expectVolumeError([&] { readAllIn(s, 1 << 16); },
                            {"the/file.gz", "corrupt compressed data", "zlib says '"});
}

// Data that decode but whose gzip CRC does not match are corrupt too: the
// check is at the end of the stream, so reading must go there.
TEST(InflateStream, WrongChecksumIsCorrupt) {
    const std::string data = sampleData().substr(0, 5000);
    std::string packed = test::gzipBytes(data);
    packed[packed.size() - 8] = static_cast<char>(packed[packed.size() - 8] ^ 1);  // CRC32
    InflateStream s(memory(packed), "crc.gz");
    test::expectVolumeError(
        [&] {
            s.rewind();
            readAllIn(s, 1 << 16);
        },
        {"crc.gz", "zlib says 'incorrect data check'"});
}

// The volume, not the stream, knows how many bytes to expect: it names the
// slice where in-memory gzip data ends and both byte counts.
TEST(InflateStream, TruncatedVolumeNamesSliceAndByteCounts) {
    VolumeInfo info;
    info.dims = {4, 4, 4};
    info.type = ScalarType::UInt8;
    info.path = "mem.raw.gz";
    StreamVolume raw(info, memory(std::string(40, '\2')), false, NegativeSamples::Refuse);
    std::vector<float> out(64);
    test::expectVolumeError([&] { raw.read(4, out); }, {"mem.raw.gz", "ends in slice 2 of 4",
                                                        "header says 4x4x4 uint8 = 64 "
                                                        "bytes but the data holds only "
                                                        "40 bytes"});
    StreamVolume packed(info,
                        std::make_unique<InflateStream>(
                            memory(test::gzipBytes(std::string(40, '\2'))), "mem.raw.gz"),
                        false, NegativeSamples::Refuse);
    EXPECT_EQ(packed.read(2, out), 2);
    EXPECT_EQ(out[31], 2.0f);
    test::expectVolumeError([&] { packed.read(2, out); },
                            {"mem.raw.gz", "ends in slice 2 of 4", "holds only 40 bytes"});
}

}  // namespace
}  // namespace mcvr
