#include "core/cloud/coarse_section.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include <zlib.h>

#include "core/cloud/cloud_format.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

CoarseGrid emptyGridOf(const CloudHeader& header) {
    if (!header.residual)
        throw CloudError("cloud " + header.contentHash() +
                         " is not residual: it has no coarse grid");
    return CoarseGrid::zero(header.volume.dims, header.residual->factor);
}

uint64_t rawBytes(const CloudHeader& header) {
    const CoarseGrid grid = emptyGridOf(header);
    return uint64_t(grid.knotCount()) * sizeof(float);
}

uint32_t magicOf(CoarseEncoding encoding) {
    return encoding == CoarseEncoding::Shuffled ? kCoarseShuffledMagic : kCoarseMagic;
}

// Where byte `b` (0 the lowest) of knot `i` of `n` goes before zlib.
size_t byteSlot(CoarseEncoding encoding, size_t n, size_t i, size_t b) {
    return encoding == CoarseEncoding::Shuffled ? b * n + i : 4 * i + b;
}

}  // namespace

std::vector<uint8_t> knotBytes(std::span<const float> values, CoarseEncoding encoding) {
    const size_t n = values.size();
    std::vector<uint8_t> raw(n * sizeof(float));
    for (size_t i = 0; i < n; ++i) {
        uint32_t bits;
        std::memcpy(&bits, &values[i], sizeof bits);
        for (size_t b = 0; b < 4; ++b) raw[byteSlot(encoding, n, i, b)] = uint8_t(bits >> (8 * b));
    }
    return raw;
}

void knotValues(std::span<const uint8_t> raw, CoarseEncoding encoding, std::span<float> values) {
    const size_t n = values.size();
    for (size_t i = 0; i < n; ++i) {
        uint32_t bits = 0;
        for (size_t b = 0; b < 4; ++b)
            bits |= uint32_t(raw[byteSlot(encoding, n, i, b)]) << (8 * b);
        std::memcpy(&values[i], &bits, sizeof bits);
    }
}

uint64_t maxCoarseSectionPayload(const CloudHeader& header) {
    return compressBound(uLong(rawBytes(header)));
}

std::vector<uint8_t> encodeCoarseSection(const CloudHeader& header, const CoarseGrid& grid,
                                         CoarseEncoding encoding) {
    const CoarseGrid expected = emptyGridOf(header);
    if (grid.dims != expected.dims || grid.factor != expected.factor ||
        grid.values.size() != expected.values.size())
        throw CloudError("the coarse grid is not the one of cloud " + header.contentHash());
    const std::vector<uint8_t> raw = knotBytes(grid.values, encoding);
    uLongf packed = compressBound(uLong(raw.size()));
    std::vector<uint8_t> out(8 + packed + kCrcBytes);
    if (compress2(&out[8], &packed, raw.data(), uLong(raw.size()), Z_BEST_COMPRESSION) != Z_OK)
        throw CloudError("cannot compress the coarse grid of cloud " + header.contentHash());
    out.resize(8 + packed + kCrcBytes);
    storeLE32(&out[0], magicOf(encoding));
    storeLE32(&out[4], uint32_t(packed));
    storeLE32(&out[8 + packed], crc32c({out.data() + 4, 4 + packed}));
    return out;
}

namespace {

void readExactly(std::istream& in, uint8_t* dst, size_t n, const std::string& name) {
    in.read(reinterpret_cast<char*>(dst), std::streamsize(n));
    if (size_t(in.gcount()) != n)
        throw CloudError(name + " is truncated inside its coarse grid section: re-create the file");
}

CoarseEncoding encodingOf(uint32_t magic, const std::string& name) {
    if (magic == kCoarseShuffledMagic) return CoarseEncoding::Shuffled;
    if (magic == kCoarseMagic) return CoarseEncoding::Plain;
    throw CloudError(name +
                     ": the coarse grid section starts with neither \"CRS2\" nor \"CRSE\": the "
                     "file is corrupted");
}

}  // namespace

void checkCoarseKnots(std::span<const float> values, const std::string& name) {
    for (size_t i = 0; i < values.size(); ++i)
        if (!(values[i] >= 0.0f) || !std::isfinite(values[i]))
            throw CloudError(name + ": coarse grid knot " + std::to_string(i) + " holds " +
                             std::to_string(values[i]) + ", not a density: the file is corrupted");
}

CoarseGrid readCoarseSection(std::istream& in, const CloudHeader& header, const std::string& name) {
    CoarseGrid grid = emptyGridOf(header);
    uint8_t prefix[8];
    readExactly(in, prefix, sizeof prefix, name);
    const CoarseEncoding encoding = encodingOf(loadLE32(prefix), name);
    const uint64_t packed = loadLE32(prefix + 4), cap = maxCoarseSectionPayload(header);
    if (packed > cap)
        throw CloudError(name + ": the coarse grid section claims " + std::to_string(packed) +
                         " bytes; a grid of " + std::to_string(grid.knotCount()) +
                         " knots takes at most " + std::to_string(cap) + ": the file is corrupted");
    std::vector<uint8_t> bytes(4 + packed + kCrcBytes);
    std::memcpy(bytes.data(), prefix + 4, 4);
    readExactly(in, bytes.data() + 4, packed + kCrcBytes, name);
    if (crc32c({bytes.data(), 4 + packed}) != loadLE32(bytes.data() + 4 + packed))
        throw CloudError(name + ": coarse grid section CRC32C mismatch: the file is corrupted");
    std::vector<uint8_t> raw(grid.values.size() * sizeof(float));
    uLongf rawBytes = uLongf(raw.size());
    if (uncompress(raw.data(), &rawBytes, bytes.data() + 4, uLong(packed)) != Z_OK ||
        rawBytes != raw.size())
        throw CloudError(name + ": the coarse grid section does not inflate to " +
                         std::to_string(grid.knotCount()) + " knots: the file is corrupted");
    knotValues(raw, encoding, grid.values);
    checkCoarseKnots(grid.values, name);
    return grid;
}

std::vector<uint8_t> recodeCoarseSection(const CloudHeader& header,
                                         std::span<const uint8_t> section,
                                         CoarseEncoding encoding) {
    const std::string name = "the coarse section of cloud " + header.contentHash();
    if (section.size() < 4)
        throw CloudError(name + " is truncated inside its coarse grid section: re-create the file");
    if (encodingOf(loadLE32(section.data()), name) == encoding)
        return {section.begin(), section.end()};
    std::istringstream in(std::string(section.begin(), section.end()));
    return encodeCoarseSection(header, readCoarseSection(in, header, name), encoding);
}

}  // namespace mcvr
