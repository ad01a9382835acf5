// Big arrays on transparent huge pages. Page faults dominate filling big fresh arrays (a 4 KiB
// page costs microseconds to fault in, far more on virtual machines; a 1M-vertex scan's arrays
// are tens of megabytes); madvise(MADV_HUGEPAGE) on memory not yet touched makes them 512 times
// rarer. Where THP is off it is a no-op. Two ways in: HugeVector (an allocator) for working
// arrays, and the std::vector helpers for arrays whose type is fixed (io::Mesh's).
#pragma once

#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

namespace handrig {

inline constexpr size_t kHugePageBytes = size_t{2} << 20;

// Advises the 2 MiB-aligned interior of [p, p + bytes) to use huge pages (nothing below two
// pages). Call it before the memory is first written.
inline void AdviseHugePages(const void* p, size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr uintptr_t kHuge = kHugePageBytes;
  if (bytes < 2 * kHuge) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// v.reserve(n), with the new storage advised before the old elements are copied in.
template <class T, class A>
void ReserveHuge(std::vector<T, A>& v, size_t n) {
  if (n <= v.capacity()) return;
  std::vector<T, A> bigger;
  bigger.reserve(n);
  AdviseHugePages(bigger.data(), n * sizeof(T));
  bigger.insert(bigger.end(), v.begin(), v.end());
  v.swap(bigger);
}

// Room for `extra` more elements, growing geometrically (for push_back loops).
template <class T, class A>
void ReserveMore(std::vector<T, A>& v, size_t extra) {
  if (v.capacity() - v.size() < extra) ReserveHuge(v, std::max({v.size() + extra, 2 * v.capacity(), size_t{4096}}));
}

// v.resize(n) of a fresh vector, on huge pages.
template <class T, class A>
void ResizeHuge(std::vector<T, A>& v, size_t n) {
  ReserveHuge(v, n);
  v.resize(n);
}

// An allocator whose big blocks (4 MiB and more) are 2 MiB-aligned and advised; small ones go
// through plain operator new.
template <class T>
struct HugeAllocator {
  using value_type = T;
  static constexpr size_t kThreshold = size_t{4} << 20;

  HugeAllocator() = default;
  template <class U>
  HugeAllocator(const HugeAllocator<U>&) {}

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < kThreshold) return static_cast<T*>(::operator new(bytes));
    const size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    if (!p) throw std::bad_alloc();
    AdviseHugePages(p, rounded);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) {
    if (n * sizeof(T) < kThreshold) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }
  template <class U>
  bool operator==(const HugeAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const HugeAllocator<U>&) const { return false; }
};

template <class T>
using HugeVector = std::vector<T, HugeAllocator<T>>;

// An array every element of which is written before it is read: HugeAllocator's memory without
// the zeroing pass a vector's resize makes, so each page is first touched by the loop (often a
// parallel one) that fills it.
template <class T>
class HugeBuffer {
 public:
  explicit HugeBuffer(size_t n) : n_(n), p_(n ? HugeAllocator<T>().allocate(n) : nullptr) {}
  ~HugeBuffer() {
    if (p_) HugeAllocator<T>().deallocate(p_, n_);
  }
  HugeBuffer(const HugeBuffer&) = delete;
  HugeBuffer& operator=(const HugeBuffer&) = delete;
  T* data() const { return p_; }
  size_t size() const { return n_; }

 private:
  size_t n_;
  T* p_;
};

}  // namespace handrig
