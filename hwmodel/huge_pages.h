#pragma once
// An allocator that asks the OS for transparent huge pages on large blocks. The traversal reads
// the set-up triangles of a bin in submission order, i.e. at random addresses across the whole
// batch (tens of MB for a fill-rate frame); with 4 KiB pages nearly every such read also misses
// the TLB and waits for a page walk. 2 MiB pages make the batch a few dozen TLB entries. The
// advice is a hint (ignored where transparent huge pages are off or unsupported); contents and
// results do not depend on it.
#include <cstddef>
#include <cstdlib>
#include <new>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace logpsm::hw {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  explicit HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    const size_t bytes = n * sizeof(T);
    if (bytes < kHugePageBytes) {
      return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
    }
    const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* block = std::aligned_alloc(kHugePageBytes, rounded);
    if (block == nullptr) throw std::bad_alloc();
#ifdef __linux__
    madvise(block, rounded, MADV_HUGEPAGE);  // before the first touch, so faults map 2 MiB pages
#endif
    return static_cast<T*>(block);
  }
  void deallocate(T* block, size_t n) noexcept {
    if (n * sizeof(T) < kHugePageBytes) {
      ::operator delete(block, std::align_val_t(alignof(T)));
    } else {
      std::free(block);
    }
  }
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) {
    return true;
  }
};

}  // namespace logpsm::hw
