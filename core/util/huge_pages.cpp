#include "core/util/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>
#include <mutex>
#include <new>
#include <vector>

namespace mcvr {
namespace {

constexpr size_t kHugePage = size_t(2) << 20;

size_t roundUp(size_t bytes) {
    return (bytes + kHugePage - 1) & ~(kHugePage - 1);
}

void* mapHugePages(size_t size) {
    // Map one huge page more than needed and trim both ends, since mmap
    // aligns only to the base page and a huge page needs aligned memory.
    void* raw =
        mmap(nullptr, size + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const uintptr_t start = reinterpret_cast<uintptr_t>(raw);
    const uintptr_t aligned = (start + kHugePage - 1) & ~uintptr_t(kHugePage - 1);
    if (aligned > start) munmap(raw, aligned - start);
    if (const size_t tail = start + kHugePage - aligned; tail > 0)
        munmap(reinterpret_cast<void*>(aligned + size), tail);
    void* p = reinterpret_cast<void*>(aligned);
#ifdef MADV_HUGEPAGE
    madvise(p, size, MADV_HUGEPAGE);  // advice: failure only means small pages
#endif
    return p;
}

// Freed mappings kept for a request of the same size: preprocessing and
// rendering allocate the same few buffers job after job, and a kept mapping
// costs neither faults nor the kernel's zeroing of its pages again. At most
// the bound the executable sets is kept (none by default), the oldest
// returned first, so an idle process holds little it does not use.
class KeptMappings {
  public:
    void* take(size_t size) {
        std::lock_guard lock(mutex_);
        for (size_t i = kept_.size(); i-- > 0;)
            if (kept_[i].size == size) {
                void* p = kept_[i].p;
                bytes_ -= size;
                kept_.erase(kept_.begin() + std::ptrdiff_t(i));
                return p;
            }
        return nullptr;
    }

    void setBound(size_t maxBytes) {
        std::lock_guard lock(mutex_);
        maxBytes_ = maxBytes;
    }

    void keep(void* p, size_t size) {
        std::lock_guard lock(mutex_);
        kept_.push_back({p, size});
        bytes_ += size;
        while (!kept_.empty() && (kept_.size() > kMaxKept || bytes_ > maxBytes_)) {
            munmap(kept_.front().p, kept_.front().size);
            bytes_ -= kept_.front().size;
            kept_.erase(kept_.begin());
        }
    }

  private:
    struct Mapping {
        void* p;
        size_t size;
    };
    static constexpr size_t kMaxKept = 16;
    std::mutex mutex_;
    std::vector<Mapping> kept_;
    size_t bytes_ = 0;
    size_t maxBytes_ = 0;
};

KeptMappings& keptMappings() {
    static KeptMappings* kept = new KeptMappings;  // outlives every static buffer
    return *kept;
}

}  // namespace

void* allocateHugePages(size_t bytes) {
    const size_t size = roundUp(bytes);
    if (void* p = keptMappings().take(size)) return p;
    return mapHugePages(size);
}

void keepFreedHugePages(size_t maxBytes) {
    keptMappings().setBound(maxBytes);
}

void freeHugePages(void* p, size_t bytes) noexcept {
    if (p) keptMappings().keep(p, roundUp(bytes));
}

}  // namespace mcvr
