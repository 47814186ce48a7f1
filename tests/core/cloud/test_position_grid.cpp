// The cells of set coding: Morton codes, cells that tile the frame, decoded
// positions that stay in their cells at every jitter, the corners of the
// frame, and precisions that cannot be used.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/cloud/position_grid.h"
#include "core/util/error.h"
#include "tests/core/cloud/cloud_fixtures.h"

namespace mcvr {
namespace {

CloudHeader setHeader(double precision, PositionEncoding encoding = PositionEncoding::UNorm16) {
    return test::makeSetHeader(0, {}, 10, precision, encoding);
}

TEST(MortonCode, InterleavesAndDecodesEveryAxisBit) {
    EXPECT_EQ(mortonEncode(1, 0, 0), 1u);
    EXPECT_EQ(mortonEncode(0, 1, 0), 2u);
    EXPECT_EQ(mortonEncode(0, 0, 1), 4u);
    EXPECT_EQ(mortonEncode(2, 0, 0), 8u);
    const uint32_t top = (1u << kMortonAxisBits) - 1;
    EXPECT_EQ(mortonEncode(top, top, top), (uint64_t(1) << 63) - 1);
    std::mt19937_64 rng(2);
    for (int bits : {0, 1, 5, 11, 16, 21}) {
        const MortonDecoder decode(bits);
        const uint32_t mask = (1u << bits) - 1;
        for (int i = 0; i < 1000; ++i) {
            const std::array<uint32_t, 3> c{uint32_t(rng()) & mask, uint32_t(rng()) & mask,
                                            uint32_t(rng()) & mask};
            ASSERT_EQ(decode(mortonEncode(c[0], c[1], c[2])), c) << bits << " bits";
        }
    }
}

TEST(PositionGrid, CellsTileTheFrame) {
    // The phantom's tent support is 8 x 6 x 4 voxels. Float32 positions:
    // cells of 1/4 voxel over it.
    const PositionGrid floats(setHeader(0.25, PositionEncoding::Float32));
    EXPECT_EQ(floats.cells(), (std::array<uint32_t, 3>{32, 24, 16}));
    EXPECT_EQ(floats.axisBits(), 5);
    EXPECT_EQ(floats.codeLimit(), uint64_t(1) << 15);
    CloudHeader odd = setHeader(2.0, PositionEncoding::Float32);
    odd.frame.hi.x += 0.5;
    EXPECT_EQ(PositionGrid(odd).cells()[0], 5u);  // a partial last cell
    // Unorm16 positions: a power of two of cells on each axis that reaches
    // past the support (32 cells of 1/4 voxel end one step short of 8 voxels).
    const CloudHeader h = setHeader(0.25);
    const PositionGrid unorm(h);
    EXPECT_EQ(unorm.cells(), (std::array<uint32_t, 3>{64, 32, 32}));
    EXPECT_EQ(unorm.axisBits(), 6);
    const PositionFrame support = test::makeHeader(0).frame;
    EXPECT_EQ(h.frame.lo, support.lo);
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(h.frame.hi[a], support.hi[a]);
        EXPECT_EQ(h.frame.hi[a] - h.frame.lo[a], 0.25 * unorm.cells()[size_t(a)] * 65535 / 65536);
    }
    EXPECT_EQ(PositionGrid(setHeader(0.5)).cells(), (std::array<uint32_t, 3>{32, 16, 16}));
    // A unorm16 frame that is not a cell frame has no grid.
    CloudHeader support16 = h;
    support16.frame = support;
    EXPECT_NE(PositionGrid::problem(support16).find("cellFrame"), std::string::npos);
}

// Every cell and many jitters: the decoded position is in the cell, and
// encoding it gives the cell back. Cells of a grid never overlap.
template <typename Stored>
void expectPlacesStayInTheirCells(const CloudHeader& h) {
    const PositionGrid grid(h);
    std::mt19937_64 rng(6);
    const auto n = grid.cells();
    auto check = [&](uint32_t x, uint32_t y, uint32_t z) {
        const uint64_t code = mortonEncode(x, y, z);
        for (uint64_t j : {uint64_t(0), ~uint64_t(0), uint64_t(rng()), uint64_t(rng())}) {
            Stored q[3];
            grid.place(grid.cellOf(code), j, q);
            ASSERT_EQ(grid.codeOf(q), code) << x << " " << y << " " << z << " j " << j;
        }
    };
    // Every cell of each axis, with the other two at random.
    for (int a = 0; a < 3; ++a)
        for (uint32_t c = 0; c < n[size_t(a)]; ++c) {
            std::array<uint32_t, 3> cell{uint32_t(rng() % n[0]), uint32_t(rng() % n[1]),
                                         uint32_t(rng() % n[2])};
            cell[size_t(a)] = c;
            check(cell[0], cell[1], cell[2]);
        }
}

TEST(PositionGrid, DecodedPositionsStayInTheirCells) {
    for (double p : {1.0 / 64, 0.25, 0.5, 2.0}) {
        SCOPED_TRACE(p);
        expectPlacesStayInTheirCells<uint16_t>(setHeader(p));
        expectPlacesStayInTheirCells<float>(setHeader(p, PositionEncoding::Float32));
    }
}

TEST(PositionGrid, UniformJitterCoversTheCell) {
    // Over uniform jitter bits the 256 slices of a cell are equally likely:
    // decoded samples are uniform within their cells, so no lattice shows.
    const PositionGrid grid(setHeader(0.25));
    std::vector<int> hits(65536, 0);
    const uint64_t code = mortonEncode(7, 3, 2);
    for (uint32_t j = 0; j < (1u << 24); j += 97) {
        uint16_t q[3];
        grid.place(grid.cellOf(code), j, q);
        ++hits[q[0]];
        ASSERT_EQ(q[1] >> 11, 3) << j;
        ASSERT_EQ(q[2] >> 11, 2) << j;
    }
    // Cell 7 of 64 on x holds the values 7 * 1024 ... 8 * 1024 - 1; its
    // slices of 4 values decode at their centres (the third value).
    int total = 0;
    for (int q = 0; q < 65536; ++q) {
        const bool centre = q >= 7 * 1024 && q < 8 * 1024 && q % 4 == 2;
        if (!centre) {
            ASSERT_EQ(hits[size_t(q)], 0) << q;
        }
        total += hits[size_t(q)];
    }
    for (int q = 7 * 1024 + 2; q < 8 * 1024; q += 4)
        EXPECT_NEAR(hits[size_t(q)], total / 256.0, 5 * std::sqrt(total / 256.0)) << q;
    // Cells of fewer than 256 stored values use every one of them equally.
    CloudHeader fine = setHeader(0x1.0p-10);
    const PositionGrid small(fine);
    std::vector<int> seen(65536, 0);
    for (uint32_t j = 0; j < 256; ++j) {
        uint16_t q[3];
        small.place(small.cellOf(mortonEncode(5, 0, 0)), j, q);
        ++seen[q[0]];
    }
    const uint32_t width = 65536 / small.cells()[0];
    ASSERT_LT(width, 256u);
    for (uint32_t q = 5 * width; q < 6 * width; ++q) EXPECT_EQ(seen[q], int(256 / width)) << q;
}

TEST(PositionGrid, CornersOfTheFrameHaveCells) {
    const CloudHeader h = setHeader(0.25);
    const PositionGrid grid(h);
    const auto n = grid.cells();
    const uint16_t low[3] = {0, 0, 0}, high[3] = {65535, 65535, 65535};
    EXPECT_EQ(grid.codeOf(low), 0u);
    EXPECT_EQ(grid.codeOf(high), mortonEncode(n[0] - 1, n[1] - 1, n[2] - 1));
    // Float positions outside the frame (and NaN) clamp to the edge cells.
    const CloudHeader hf = setHeader(0.25, PositionEncoding::Float32);
    const PositionGrid gf(hf);
    const float lo[3] = {float(hf.frame.lo.x), float(hf.frame.lo.y), float(hf.frame.lo.z)};
    const float hi[3] = {float(hf.frame.hi.x), float(hf.frame.hi.y), float(hf.frame.hi.z)};
    const float outside[3] = {-1e30f, 1e30f, std::nanf("")};
    const auto nf = gf.cells();
    EXPECT_EQ(gf.codeOf(lo), 0u);
    EXPECT_EQ(gf.codeOf(hi), mortonEncode(nf[0] - 1, nf[1] - 1, nf[2] - 1));
    EXPECT_EQ(gf.codeOf(outside), mortonEncode(0, nf[1] - 1, 0));
}

TEST(PositionGrid, NamesWhyAPrecisionCannotBeUsed) {
    const std::vector<std::pair<CloudHeader, std::string>> cases = [] {
        std::vector<std::pair<CloudHeader, std::string>> c;
        c.push_back({setHeader(0.3), "not a power of two"});
        c.push_back({setHeader(0.0), "not a power of two"});
        c.push_back({setHeader(-0.25), "not a power of two"});
        c.push_back({setHeader(std::nan("")), "not a power of two"});
        c.push_back({setHeader(0x1.0p-17), "from 2^-16"});
        // The x axis spans 8 voxels: 2^-13 voxels is just under a 16-bit step.
        c.push_back({setHeader(0x1.0p-13), "finer than 16-bit positions"});
        CloudHeader wide = setHeader(0x1.0p-16, PositionEncoding::Float32);
        wide.frame.hi.x = 40;
        c.push_back({wide, "more than 2^21 cells"});
        CloudHeader far = setHeader(0x1.0p-10, PositionEncoding::Float32);
        far.frame.lo.x = 1e6;
        far.frame.hi.x = 1e6 + 8;
        c.push_back({far, "finer than float32 positions"});
        return c;
    }();
    for (const auto& [h, mention] : cases) {
        const std::string why = PositionGrid::problem(h);
        EXPECT_NE(why.find(mention), std::string::npos) << "\"" << why << "\"";
        try {
            const PositionGrid grid(h);
            ADD_FAILURE() << "accepted: " << mention;
        } catch (const CloudError& e) {
            EXPECT_EQ(e.what(), why);
        }
    }
    EXPECT_EQ(PositionGrid::problem(setHeader(0x1.0p-12)), "");
}

}  // namespace
}  // namespace mcvr
