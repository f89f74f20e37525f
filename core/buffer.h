// buffer.h: Floats, a float vector whose size constructor and resize() leave the new elements
// uninitialised instead of zeroing them.
//
// For buffers an op writes whole before it reads them: an op's output tensor, a product's
// destination, a recomputed activation. A std::vector<float> of n elements is memset first, and
// in the decoder's hundreds of such buffers a step that memset ran on one thread while the other
// waited. Everything else is std::vector's: assign(n, v), push_back, copies, the growth policy.
// Reading an element before writing it is a bug (the value is whatever the allocator held): use
// std::vector<float> or assign(n, 0.0f) wherever a buffer accumulates.
#pragma once
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace qloss {

// std::allocator, except that construct(p) with no arguments default-initialises (for float:
// leaves the memory as it is) rather than value-initialising (zero).
template <class T>
struct NoZeroAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = NoZeroAllocator<U>;
  };
  NoZeroAllocator() = default;
  template <class U>
  NoZeroAllocator(const NoZeroAllocator<U>&) noexcept {}

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

using Floats = std::vector<float, NoZeroAllocator<float>>;

}  // namespace qloss
