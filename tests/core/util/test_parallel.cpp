// The balanced loop hands out every index once, in pieces no longer than
// asked, and moves work away from a worker that is slow.

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/util/parallel.h"

namespace mcvr {
namespace {

struct Piece {
    int worker;
    int64_t begin, end;
};

// Every piece that parallelForBalanced hands out, in the order they were handed.
std::vector<Piece> balancedPieces(int64_t begin, int64_t end, int64_t chunk,
                                  std::chrono::microseconds workerZeroDelay = {}) {
    std::mutex mutex;
    std::vector<Piece> pieces;
    parallelForBalanced(begin, end, chunk, [&](int w, int64_t b, int64_t e) {
        if (w == 0) std::this_thread::sleep_for(workerZeroDelay);
        std::lock_guard lock(mutex);
        pieces.push_back({w, b, e});
    });
    return pieces;
}

// Each of [begin, begin + n) is in exactly one piece, and no piece is longer than the chunk.
void expectEachIndexOnce(const std::vector<Piece>& pieces, int64_t begin, int64_t n,
                         int64_t chunk) {
    std::vector<int> seen(size_t(n), 0);
    for (const Piece& p : pieces) {
        ASSERT_LT(p.begin, p.end);
        ASSERT_LE(p.end - p.begin, chunk);
        ASSERT_GE(p.worker, 0);
        ASSERT_LT(p.worker, workerCount());
        ASSERT_GE(p.begin, begin);
        ASSERT_LE(p.end, begin + n);
        for (int64_t i = p.begin; i < p.end; ++i) ++seen[size_t(i - begin)];
    }
    for (int64_t i = 0; i < n; ++i)
        ASSERT_EQ(seen[size_t(i)], 1) << "index " << i << " of " << n << ", chunk " << chunk;
}

TEST(ParallelForBalanced, HandsOutEveryIndexOnceInPiecesOfAtMostTheChunk) {
    for (const int64_t n : {int64_t(1), int64_t(7), int64_t(64), int64_t(1000), int64_t(4099)})
        for (const int64_t chunk : {int64_t(1), int64_t(3), int64_t(64), int64_t(5000)})
            expectEachIndexOnce(balancedPieces(10, 10 + n, chunk), 10, n, chunk);
}

TEST(ParallelForBalanced, EmptyRangeCallsNothing) {
    EXPECT_TRUE(balancedPieces(5, 5, 4).empty());
    EXPECT_TRUE(balancedPieces(5, 3, 4).empty());
}

TEST(ParallelForBalanced, AShortRangeStaysOnTheCallingThread) {
    const std::vector<Piece> pieces = balancedPieces(0, 100, 100);
    ASSERT_EQ(pieces.size(), 1u);
    EXPECT_EQ(pieces[0].worker, 0);
}

TEST(ParallelForBalanced, OthersTakeOverTheWorkOfASlowWorker) {
    if (workerCount() < 2) GTEST_SKIP() << "one worker: nothing to balance";
    // Worker 0 takes 5 ms a piece, the others no time: with a static split it
    // would place its 1 / workerCount() share; balanced, the others take most
    // of it (for worker 0 of two to place half its share, the other would
    // have to stand still for 125 ms).
    const int64_t n = 400, chunk = 4;
    const std::vector<Piece> pieces = balancedPieces(0, n, chunk, std::chrono::milliseconds(5));
    expectEachIndexOnce(pieces, 0, n, chunk);
    int64_t byZero = 0;
    for (const Piece& p : pieces)
        if (p.worker == 0) byZero += p.end - p.begin;
    EXPECT_LT(byZero, n / workerCount() / 2) << "worker 0 placed " << byZero << " of " << n;
}

TEST(ParallelForBalanced, RethrowsAWorkersException) {
    EXPECT_THROW(parallelForBalanced(0, 1000, 10,
                                     [](int, int64_t b, int64_t e) {
                                         if (b <= 500 && 500 < e) throw std::runtime_error("500");
                                     }),
                 std::runtime_error);
}

}  // namespace
}  // namespace mcvr
