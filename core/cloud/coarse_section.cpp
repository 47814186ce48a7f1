#include "core/cloud/coarse_section.h"

#include <cmath>
#include <cstring>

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

}  // namespace

uint64_t maxCoarseSectionPayload(const CloudHeader& header) {
    return compressBound(uLong(rawBytes(header)));
}

std::vector<uint8_t> encodeCoarseSection(const CloudHeader& header, const CoarseGrid& grid) {
    const CoarseGrid expected = emptyGridOf(header);
    if (grid.dims != expected.dims || grid.factor != expected.factor ||
        grid.values.size() != expected.values.size())
        throw CloudError("the coarse grid is not the one of cloud " + header.contentHash());
    std::vector<uint8_t> raw(grid.values.size() * sizeof(float));
    for (size_t i = 0; i < grid.values.size(); ++i) {
        uint32_t bits;
        std::memcpy(&bits, &grid.values[i], sizeof bits);
        storeLE32(&raw[4 * i], bits);
    }
    uLongf packed = compressBound(uLong(raw.size()));
    std::vector<uint8_t> out(8 + packed + kCrcBytes);
    if (compress2(&out[8], &packed, raw.data(), uLong(raw.size()), Z_BEST_COMPRESSION) != Z_OK)
        throw CloudError("cannot compress the coarse grid of cloud " + header.contentHash());
    out.resize(8 + packed + kCrcBytes);
    storeLE32(&out[0], kCoarseMagic);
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

}  // namespace

CoarseGrid readCoarseSection(std::istream& in, const CloudHeader& header, const std::string& name) {
    CoarseGrid grid = emptyGridOf(header);
    uint8_t prefix[8];
    readExactly(in, prefix, sizeof prefix, name);
    if (loadLE32(prefix) != kCoarseMagic)
        throw CloudError(name +
                         ": the coarse grid section does not start with \"CRSE\": the "
                         "file is corrupted");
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
    for (size_t i = 0; i < grid.values.size(); ++i) {
        const uint32_t bits = loadLE32(&raw[4 * i]);
        std::memcpy(&grid.values[i], &bits, sizeof bits);
        if (!(grid.values[i] >= 0.0f) || !std::isfinite(grid.values[i]))
            throw CloudError(name + ": coarse grid knot " + std::to_string(i) + " holds " +
                             std::to_string(grid.values[i]) +
                             ", not a density: the file is corrupted");
    }
    return grid;
}

}  // namespace mcvr
