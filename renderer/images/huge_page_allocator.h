// An allocator for the large buffers a still is made of (images of several megapixels): blocks
// of 2 MiB and more are placed on 2 MiB boundaries and the kernel is asked for transparent huge
// pages for them (madvise MADV_HUGEPAGE, which the kernel's "madvise" and "always" modes honour).
// Each such buffer is then first touched with one page fault per 2 MiB instead of one per 4 KiB: on
// the virtual machines these tools run on, faults cost about a fifth of a comparison still.
// Smaller blocks are ordinary allocations.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>

namespace skinray {

template <class T>
struct HugePageAllocator {
  static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__);
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > std::size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* block = std::aligned_alloc(kHugePage, rounded);
    if (!block) throw std::bad_alloc();
    madvise(block, rounded, MADV_HUGEPAGE);  // advice only: a refusal leaves small pages
    return static_cast<T*>(block);
  }
  void deallocate(T* block, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage)
      ::operator delete(block);
    else
      std::free(block);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace skinray
