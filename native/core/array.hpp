// Arrays of plain numbers that are not zero-filled on construction.
//
// A scene of 3M Gaussians holds ~750 MB; first touch of fresh memory is the
// slowest part of loading it, so buffers that are about to be overwritten are
// allocated with default-initialisation (no memset) instead of value-init.
#pragma once

#include <memory>
#include <vector>

namespace arapgs {

template <class T, class Base = std::allocator<T>>
struct DefaultInitAllocator : Base {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<
        U, typename std::allocator_traits<Base>::template rebind_alloc<U>>;
  };
  using Base::Base;

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
    ::new (static_cast<void*>(p)) U;  // default-init: no zeroing for scalars
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    std::allocator_traits<Base>::construct(static_cast<Base&>(*this), p,
                                           std::forward<Args>(args)...);
  }
};

// std::vector whose resize(n) leaves new scalars uninitialised.
template <class T>
using Array = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace arapgs
