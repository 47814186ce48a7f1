#include "core/util/parallel.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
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

}  // namespace mcvr
