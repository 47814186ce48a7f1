#pragma once
// Splits index ranges over the machine's cores. The loops this project runs
// (sampling, projection) are coarse and uniform, so a static split with one
// thread per core is enough and keeps results deterministic.

#include <cstdint>
#include <functional>

namespace mcvr {

/// Number of worker threads loops use: hardware concurrency, or the value of
/// the environment variable MCVR_THREADS when set (tests pin it).
int workerCount();

/// Calls fn(worker, begin, end) on disjoint consecutive parts of [begin, end),
/// one part per worker, and waits for all. Parts are at least `grain` long so
/// that tiny loops stay on the calling thread. Exceptions are rethrown.
void parallelFor(int64_t begin, int64_t end, int64_t grain,
                 const std::function<void(int worker, int64_t begin, int64_t end)>& fn);

}  // namespace mcvr
