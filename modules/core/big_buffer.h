// core/big_buffer.h — an allocator for frame-sized arrays (hundreds of MB): huge pages where the
// kernel offers them on request.
//
// A 1920x1080 frame's buffers are touched once each, right after allocation, so their cost is mostly
// page faults: about 45 000 of them per 182 MB with 4 KiB pages, each a trip into the kernel (costly
// on virtual machines). Blocks of at least kBigBufferMin bytes are aligned to 2 MiB and marked
// MADV_HUGEPAGE (transparent huge pages in "madvise" mode), which cuts the faults 512-fold; smaller
// blocks, and systems without huge pages, get ordinary memory. Only the speed differs.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace nytr {

inline constexpr size_t kBigBufferMin = size_t(4) << 20;

void* big_buffer_allocate(size_t bytes);  // throws std::bad_alloc
void big_buffer_free(void* p) noexcept;

template <class T>
struct BigBufferAllocator {
  using value_type = T;
  BigBufferAllocator() = default;
  template <class U>
  BigBufferAllocator(const BigBufferAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
    return static_cast<T*>(big_buffer_allocate(n * sizeof(T)));
  }
  void deallocate(T* p, size_t) noexcept { big_buffer_free(p); }
  template <class U>
  bool operator==(const BigBufferAllocator<U>&) const noexcept {
    return true;
  }
};

// A std::vector whose storage comes from big_buffer_allocate.
template <class T>
using BigVector = std::vector<T, BigBufferAllocator<T>>;

// The same storage, for scratch arrays whose every element is written before it is read:
// resize(n) default-initialises (a float is left as the memory was) instead of zeroing, which for a
// frame-sized array is a serial pass over all of it.
template <class T>
struct BigScratchAllocator : BigBufferAllocator<T> {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = BigScratchAllocator<U>;
  };
  BigScratchAllocator() = default;
  template <class U>
  BigScratchAllocator(const BigScratchAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U)) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <class T>
using BigScratch = std::vector<T, BigScratchAllocator<T>>;

}  // namespace nytr
