#pragma once
// Memory for large buffers (clouds, slabs, sort orders) in 2 MiB pages where
// the system offers them. A fresh 4 KiB page costs a fault on first touch,
// and on virtual machines that fault is dearer than the work done on the
// page, where a huge page takes one fault for 512 of them. Where the system
// has no transparent huge pages the advice is ignored and the memory is
// ordinary.

#include <cstddef>

namespace mcvr {

/// Buffers at least this large are worth a mapping of their own.
inline constexpr size_t kHugePageThreshold = size_t(4) << 20;

/// A mapping of at least `bytes`, aligned to 2 MiB and advised to use huge
/// pages; throws std::bad_alloc when the system has no memory for it.
void* allocateHugePages(size_t bytes);

/// Lets up to `maxBytes` of freed mappings stay with the process for the
/// next request of the same size, which then costs no page faults: for
/// programs that run the same jobs again and again (the server, benchmarks).
void keepFreedHugePages(size_t maxBytes);

/// Gives back a mapping from allocateHugePages of the same `bytes`; the
/// memory may be kept for the next request of that size.
void freeHugePages(void* p, size_t bytes) noexcept;

}  // namespace mcvr
