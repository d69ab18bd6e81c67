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

}  // namespace nytr
