// Large buffers in huge pages: aligned, whole, reused only where the
// executable asked for it, and the same to a vector's user as any memory.

#include <cstdint>
#include <cstring>
#include <numeric>

#include <gtest/gtest.h>

#include "core/util/huge_pages.h"
#include "core/util/uninitialized.h"

namespace mcvr {
namespace {

constexpr size_t kMiB = size_t(1) << 20;

TEST(HugePages, MappingsAreAlignedAndWritableToTheLastByte) {
    for (const size_t bytes : {kHugePageThreshold, 5 * kMiB + 3, 64 * kMiB}) {
        auto* p = static_cast<unsigned char*>(allocateHugePages(bytes));
        EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % (2 * kMiB), 0u) << bytes;
        std::memset(p, 0xab, bytes);
        EXPECT_EQ(p[0], 0xab);
        EXPECT_EQ(p[bytes - 1], 0xab);
        freeHugePages(p, bytes);
    }
}

TEST(HugePages, AFreedMappingServesTheNextRequestOfItsSizeWhenKeepingIsOn) {
    const size_t bytes = 6 * kMiB;
    keepFreedHugePages(16 * kMiB);
    void* b = allocateHugePages(bytes);
    std::memset(b, 2, bytes);
    freeHugePages(b, bytes);
    void* c = allocateHugePages(bytes);  // the same size: the kept mapping
    EXPECT_EQ(c, b);
    EXPECT_EQ(static_cast<unsigned char*>(c)[bytes - 1], 2);
    freeHugePages(c, bytes);

    keepFreedHugePages(0);
}

TEST(HugePages, LargeUninitializedVectorsBehaveAsVectors) {
    UninitializedVector<uint32_t> v;
    for (uint32_t i = 0; i < (8u << 20) / 4; ++i) v.push_back(i);  // grows through the threshold
    UninitializedVector<uint32_t> w = v;
    w.resize(w.size() * 2);
    std::iota(w.begin() + std::ptrdiff_t(v.size()), w.end(), uint32_t(v.size()));
    for (size_t i = 0; i < w.size(); i += 4099) ASSERT_EQ(w[i], i);
    EXPECT_EQ(w.back(), w.size() - 1);
}

}  // namespace
}  // namespace mcvr
