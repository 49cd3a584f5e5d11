// Heap-allocation counter for the benchmark programs: replaces the C allocator (glibc supports this, see
// "Replacing malloc" in its manual) with thin forwarders to glibc's own __libc_* functions that count the
// calls. Every heap allocation of the process goes through it: operator new (libstdc++ calls malloc),
// Eigen's aligned_malloc, Ceres and glog. The cost is one relaxed atomic increment per allocation.
//
// Include this header in exactly ONE translation unit of a program (it defines malloc & co.).
// Under AddressSanitizer (which has its own allocator) the counter is disabled and reports -1.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace rtls::bench {

inline std::atomic<uint64_t> g_heap_allocations{0};

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAllocationCounting = false;
#else
inline constexpr bool kAllocationCounting = true;
#endif

/// Allocations made by the process so far (malloc, calloc, realloc, the aligned variants).
inline uint64_t heap_allocations() { return g_heap_allocations.load(std::memory_order_relaxed); }

inline void count_allocation() { g_heap_allocations.fetch_add(1, std::memory_order_relaxed); }

/// Counts the allocations made while it is alive.
class AllocationScope {
 public:
  AllocationScope() : start_(heap_allocations()) {}
  uint64_t count() const { return heap_allocations() - start_; }
  /// Allocations per item, or -1 when counting is unavailable.
  double per(double items) const {
    return kAllocationCounting && items > 0 ? static_cast<double>(count()) / items : -1.0;
  }

 private:
  uint64_t start_;
};

}  // namespace rtls::bench

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void* __libc_valloc(size_t size);
void* __libc_pvalloc(size_t size);
void __libc_free(void* ptr);

void* malloc(size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_realloc(ptr, size);
}
void free(void* ptr) noexcept { __libc_free(ptr); }
void* memalign(size_t alignment, size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  rtls::bench::count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_valloc(size);
}
void* pvalloc(size_t size) noexcept {
  rtls::bench::count_allocation();
  return __libc_pvalloc(size);
}
}  // extern "C"
#endif
