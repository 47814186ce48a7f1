#pragma once
// Splits index ranges over the machine's cores. Most loops this project runs
// (projection, the passes over slices) are coarse and uniform, so a static
// split with one thread per core is enough. The longest ones (placing the
// samples, reordering them) also run on machines whose cores are not equally
// fast for long stretches (a virtual machine whose host is busy), and there
// a worker that is done takes over half of what another has left.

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

/// Calls fn(worker, begin, end) on disjoint consecutive pieces of [begin,
/// end), each at most `chunk` long, and waits for all. Each worker starts
/// with one part of a static split and walks it front to back, a piece at a
/// time; a worker whose part is done takes the back half of the largest part
/// left, when that part has more than a piece left. A worker's pieces come
/// in increasing order within each part it walks, so per-worker state that
/// caches what the last piece used stays useful. fn must give the same
/// results whichever worker runs a piece. Exceptions are rethrown, once the
/// pieces that had started are done.
void parallelForBalanced(int64_t begin, int64_t end, int64_t chunk,
                         const std::function<void(int worker, int64_t begin, int64_t end)>& fn);

}  // namespace mcvr
