#include "core/util/parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace mcvr {

int workerCount() {
    static const int count = [] {
        if (const char* env = std::getenv("MCVR_THREADS")) {
            int n = std::atoi(env);
            if (n > 0) return n;
        }
        return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    }();
    return count;
}

void parallelFor(int64_t begin, int64_t end, int64_t grain,
                 const std::function<void(int, int64_t, int64_t)>& fn) {
    const int64_t n = end - begin;
    if (n <= 0) return;
    const int64_t parts = std::clamp<int64_t>(n / std::max<int64_t>(grain, 1), 1, workerCount());
    if (parts == 1) {
        fn(0, begin, end);
        return;
    }
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto run = [&](int w) {
        const int64_t b = begin + n * w / parts;
        const int64_t e = begin + n * (w + 1) / parts;
        try {
            fn(w, b, e);
        } catch (...) {
            std::lock_guard lock(failureMutex);
            if (!failure) failure = std::current_exception();
        }
    };
    std::vector<std::thread> threads;
    threads.reserve(static_cast<size_t>(parts - 1));
    for (int w = 1; w < parts; ++w) threads.emplace_back(run, w);
    run(0);
    for (auto& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
}

namespace {

// One worker's part of a balanced loop: the indices [next, end) not yet
// handed out. The owner takes pieces from the front, a thief the back half.
struct BalancedPart {
    std::mutex mutex;
    int64_t next = 0, end = 0;

    // The owner's next piece, or an empty one when the part is done.
    std::pair<int64_t, int64_t> take(int64_t chunk) {
        std::lock_guard lock(mutex);
        const int64_t b = next;
        next = std::min(end, next + chunk);
        return {b, next};
    }

    int64_t left() {
        std::lock_guard lock(mutex);
        return end - next;
    }

    // The back half of what is left, when more than a chunk is; empty otherwise.
    std::pair<int64_t, int64_t> split(int64_t chunk) {
        std::lock_guard lock(mutex);
        if (end - next <= chunk) return {0, 0};
        const int64_t mid = next + (end - next) / 2, e = end;
        end = mid;
        return {mid, e};
    }

    void reset(int64_t b, int64_t e) {
        std::lock_guard lock(mutex);
        next = b;
        end = e;
    }
};

}  // namespace

void parallelForBalanced(int64_t begin, int64_t end, int64_t chunk,
                         const std::function<void(int, int64_t, int64_t)>& fn) {
    const int64_t n = end - begin;
    if (n <= 0) return;
    chunk = std::max<int64_t>(chunk, 1);
    const int parts = int(std::clamp<int64_t>(n / chunk, 1, workerCount()));
    const auto part = std::make_unique<BalancedPart[]>(size_t(parts));
    for (int w = 0; w < parts; ++w)
        part[w].reset(begin + n * w / parts, begin + n * (w + 1) / parts);
    std::atomic<bool> failed{false};
    std::exception_ptr failure;
    std::mutex failureMutex;
    // The part with the most left, other than w's own; -1 when none has more than a chunk.
    auto victim = [&](int w) {
        int best = -1;
        int64_t most = chunk;
        for (int v = 0; v < parts; ++v)
            if (const int64_t left = v == w ? 0 : part[v].left(); left > most)
                best = v, most = left;
        return best;
    };
    auto run = [&](int w) {
        try {
            while (!failed.load(std::memory_order_relaxed)) {
                if (const auto [b, e] = part[w].take(chunk); b < e) {
                    fn(w, b, e);
                    continue;
                }
                const int v = victim(w);
                if (v < 0) return;
                if (const auto [b, e] = part[v].split(chunk); b < e) part[w].reset(b, e);
            }
        } catch (...) {
            failed = true;
            std::lock_guard lock(failureMutex);
            if (!failure) failure = std::current_exception();
        }
    };
    std::vector<std::thread> threads;
    threads.reserve(size_t(parts - 1));
    for (int w = 1; w < parts; ++w) threads.emplace_back(run, w);
    run(0);
    for (auto& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace mcvr
