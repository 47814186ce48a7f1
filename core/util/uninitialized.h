#pragma once
// A std::vector whose new elements are default-initialised, which for plain
// values means not written at all: for large buffers that are filled in
// full before they are read. A value-initialising resize writes every byte
// twice, and on fresh memory takes every page fault up front, on one thread.

#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace mcvr {

/// std::allocator, except that construct() with no arguments default-initialises.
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
