#pragma once
// A std::vector whose new elements are default-initialised, which for plain
// values means not written at all: for large buffers that are filled in
// full before they are read. A value-initialising resize writes every byte
// twice, and on fresh memory takes every page fault up front, on one thread.
// Large buffers come in huge pages (huge_pages.h), except under
// AddressSanitizer, which checks only memory from its own allocator.

#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/util/huge_pages.h"

namespace mcvr {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kLargeBuffersInHugePages = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kLargeBuffersInHugePages = false;
#else
inline constexpr bool kLargeBuffersInHugePages = true;
#endif
#else
inline constexpr bool kLargeBuffersInHugePages = true;
#endif

/// std::allocator, except that construct() with no arguments default-initialises
/// and that large buffers are mapped in huge pages.
template <class T>
class DefaultInitAllocator : public std::allocator<T> {
  public:
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };

    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    T* allocate(size_t n) {
        if (kLargeBuffersInHugePages && n * sizeof(T) >= kHugePageThreshold)
            return static_cast<T*>(allocateHugePages(n * sizeof(T)));
        return std::allocator<T>::allocate(n);
    }
    void deallocate(T* p, size_t n) noexcept {
        if (kLargeBuffersInHugePages && n * sizeof(T) >= kHugePageThreshold)
            return freeHugePages(p, n * sizeof(T));
        std::allocator<T>::deallocate(p, n);
    }

    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// A vector whose resize() leaves new plain-value elements unwritten.
template <class T>
using UninitializedVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace mcvr
