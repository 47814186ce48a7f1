#include "core/cloud/coarse_preview.h"

#include <cmath>
#include <cstring>

#include <zlib.h>

#include "core/cloud/cloud_format.h"
#include "core/cloud/coarse_section.h"
#include "core/util/crc32c.h"
#include "core/util/error.h"

namespace mcvr {
namespace {

// The preview of dims `from` reduced by `by` along `axis`: each new knot J
// the tent-weighted mean of the old knots within `by` of knot by J.
std::vector<float> reduceAxis(const std::vector<float>& values, std::array<int64_t, 3>& dims,
                              int axis, int64_t to, int64_t by) {
    const std::array<int64_t, 3> from = dims;
    dims[size_t(axis)] = to;
    const int64_t stride = axis == 0 ? 1 : axis == 1 ? from[0] : from[0] * from[1];
    std::vector<float> out(size_t(dims[0] * dims[1] * dims[2]));
    for (int64_t k = 0; k < dims[2]; ++k)
        for (int64_t j = 0; j < dims[1]; ++j)
            for (int64_t i = 0; i < dims[0]; ++i) {
                const std::array<int64_t, 3> at{i, j, k};
                const int64_t centre = at[size_t(axis)] * by, n = from[size_t(axis)];
                int64_t base = 0;
                for (int a = 2; a >= 0; --a)
                    base = base * from[size_t(a)] + (a == axis ? 0 : at[size_t(a)]);
                double sum = 0.0, weights = 0.0;
                for (int64_t q = std::max<int64_t>(0, centre - by + 1);
                     q < std::min(n, centre + by); ++q) {
                    const double w = 1.0 - double(std::abs(q - centre)) / double(by);
                    sum += w * values[size_t(base + q * stride)];
                    weights += w;
                }
                out[size_t((k * dims[1] + j) * dims[0] + i)] = float(sum / weights);
            }
    return out;
}

// To 8 significant bits, rounded to nearest; a value that would round past
// the largest finite float is cut instead.
float toPreviewPrecision(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    const uint32_t rounded = (bits + 0x8000u) & 0xFFFF0000u;
    bits = (rounded & 0x7F800000u) == 0x7F800000u ? bits & 0xFFFF0000u : rounded;
    std::memcpy(&v, &bits, sizeof bits);
    return v;
}

int64_t knotCountAt(const std::array<int64_t, 3>& fine, int spacing) {
    return coarseKnots(fine[0], spacing) * coarseKnots(fine[1], spacing) *
           coarseKnots(fine[2], spacing);
}

bool isPreviewSpacing(int64_t spacing, int factor) {
    for (int j = 1; j <= kMaxPreviewSteps; ++j)
        if (spacing == int64_t(factor) << j) return true;
    return false;
}

}  // namespace

CoarseGrid reduceCoarseGrid(const CoarseGrid& grid, int spacing) {
    if (spacing % grid.factor != 0 || spacing <= grid.factor)
        throw ArgumentError("a preview's spacing " + std::to_string(spacing) +
                            " is no multiple of the grid's " + std::to_string(grid.factor));
    CoarseGrid preview;
    preview.factor = spacing;
    preview.fine = grid.fine;
    preview.dims = grid.dims;
    preview.values = grid.values;
    for (int a = 0; a < 3; ++a)
        preview.values =
            reduceAxis(preview.values, preview.dims, a, coarseKnots(grid.fine[size_t(a)], spacing),
                       spacing / grid.factor);
    for (float& v : preview.values) v = toPreviewPrecision(v);
    return preview;
}

int previewSpacing(const CoarseGrid& grid) {
    int spacing = grid.factor * 2;
    for (int j = 1; j < kMaxPreviewSteps && knotCountAt(grid.fine, spacing) > kMaxPreviewKnots; ++j)
        spacing *= 2;
    return spacing;
}

std::vector<uint8_t> encodePreviewSection(const CloudHeader& header, const CoarseGrid& grid) {
    if (!header.residual || grid.factor != header.residual->factor ||
        grid.fine != header.volume.dims)
        throw CloudError("the coarse grid is not the one of cloud " + header.contentHash());
    const CoarseGrid preview = reduceCoarseGrid(grid, previewSpacing(grid));
    const std::vector<uint8_t> raw = knotBytes(preview.values, CoarseEncoding::Shuffled);
    uLongf packed = compressBound(uLong(raw.size()));
    std::vector<uint8_t> out(12 + packed + kCrcBytes);
    if (compress2(&out[12], &packed, raw.data(), uLong(raw.size()), Z_BEST_COMPRESSION) != Z_OK)
        throw CloudError("cannot compress the coarse preview of cloud " + header.contentHash());
    out.resize(12 + packed + kCrcBytes);
    storeLE32(&out[0], kCoarsePreviewMagic);
    storeLE32(&out[4], uint32_t(preview.factor));
    storeLE32(&out[8], uint32_t(packed));
    storeLE32(&out[12 + packed], crc32c({out.data() + 4, 8 + packed}));
    return out;
}

namespace {

// The preview grid, of zero values, that a section's spacing names.
CoarseGrid previewOf(const CloudHeader& header, uint32_t spacing, const std::string& name) {
    if (!header.residual)
        throw CloudError(name + ": cloud " + header.contentHash() +
                         " is not residual: it has no coarse preview");
    const int factor = header.residual->factor;
    if (!isPreviewSpacing(spacing, factor))
        throw CloudError(name + ": a preview spacing of " + std::to_string(spacing) +
                         " voxels; a cloud of K = " + std::to_string(factor) +
                         " has previews of K times 2 to 2^" + std::to_string(kMaxPreviewSteps));
    const int64_t knots = knotCountAt(header.volume.dims, int(spacing));
    if (knots > kMaxPreviewKnots)
        throw CloudError(name + ": a preview of " + std::to_string(knots) +
                         " knots, more than the " + std::to_string(kMaxPreviewKnots) + " allowed");
    CoarseGrid preview;
    preview.factor = int(spacing);
    preview.fine = header.volume.dims;
    for (int a = 0; a < 3; ++a)
        preview.dims[size_t(a)] = coarseKnots(header.volume.dims[size_t(a)], int(spacing));
    preview.values.assign(size_t(knots), 0.0f);
    return preview;
}

}  // namespace

CoarseGrid decodePreviewSection(std::span<const uint8_t> section, const CloudHeader& header,
                                const std::string& name) {
    if (section.size() < kMinPreviewSectionBytes)
        throw CloudError(name + ": a coarse preview of " + std::to_string(section.size()) +
                         " bytes, shorter than its framing of " +
                         std::to_string(kMinPreviewSectionBytes));
    if (loadLE32(section.data()) != kCoarsePreviewMagic)
        throw CloudError(name + ": the coarse preview does not start with \"CPRV\"");
    CoarseGrid preview = previewOf(header, loadLE32(section.data() + 4), name);
    const uint64_t packed = loadLE32(section.data() + 8);
    const uint64_t cap = compressBound(uLong(preview.values.size() * sizeof(float)));
    if (packed > cap || packed != section.size() - kMinPreviewSectionBytes)
        throw CloudError(name + ": the coarse preview claims " + std::to_string(packed) +
                         " bytes of knots in a section of " + std::to_string(section.size()) +
                         " (at most " + std::to_string(cap) + ")");
    if (crc32c(section.subspan(4, 8 + packed)) != loadLE32(section.data() + 12 + packed))
        throw CloudError(name + ": coarse preview CRC32C mismatch");
    std::vector<uint8_t> raw(preview.values.size() * sizeof(float));
    uLongf rawBytes = uLongf(raw.size());
    if (uncompress(raw.data(), &rawBytes, section.data() + 12, uLong(packed)) != Z_OK ||
        rawBytes != raw.size())
        throw CloudError(name + ": the coarse preview does not inflate to " +
                         std::to_string(preview.values.size()) + " knots");
    knotValues(raw, CoarseEncoding::Shuffled, preview.values);
    checkCoarseKnots(preview.values, name);
    return preview;
}

}  // namespace mcvr
