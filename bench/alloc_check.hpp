// Heap-allocation counter for the benchmark programs: replaces the C allocator (glibc supports this, see
// "Replacing malloc" in its manual) with thin forwarders to glibc's own __libc_* functions that count the
// calls. Every heap allocation of the process goes through it: operator new (libstdc++ calls malloc),
// Eigen's aligned_malloc, Ceres and glog.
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
/// Counting is switched on only inside an AllocationScope, so timed loops pay one relaxed load per
/// allocation and no atomic read-modify-write.
inline std::atomic<bool> g_heap_counting{false};

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAllocationCounting = false;
#else
inline constexpr bool kAllocationCounting = true;
#endif

inline void count_allocation() {
  if (g_heap_counting.load(std::memory_order_relaxed))
    g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
}

/// Counts the allocations (malloc, calloc, realloc, the aligned variants) made while it is alive.
/// One scope at a time, single-threaded use.
class AllocationScope {
 public:
  AllocationScope() : start_(g_heap_allocations.load()) { g_heap_counting.store(true); }
  ~AllocationScope() { g_heap_counting.store(false); }
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  uint64_t count() const { return g_heap_allocations.load() - start_; }
  /// Allocations per item, or -1 when counting is unavailable.
  double per(double items) const {
    return kAllocationCounting && items > 0 ? static_cast<double>(count()) / items : -1.0;
  }

 private:
  uint64_t start_;
};

/// Self-test: true if the counter sees a malloc (made through a volatile pointer so it cannot be elided).
inline bool heap_counter_works() {
  if (!kAllocationCounting) return false;
  void* (*volatile allocate)(size_t) = &std::malloc;
  const AllocationScope scope;
  void* p = allocate(16);
  const bool seen = scope.count() > 0;
  std::free(p);
  return seen;
}

/// Heap allocations per call of fix(k), k = 0..n−1, counted over one untimed pass after a warm-up pass
/// (lazily initialised statics do not count). Counting outside the timed loop keeps the harness's own
/// allocations (counter maps, reports) out of the figure.
template <typename F>
double allocations_per_call(size_t n, F&& fix) {
  for (size_t k = 0; k < n; ++k) fix(k);
  const AllocationScope scope;
  for (size_t k = 0; k < n; ++k) fix(k);
  return scope.per(static_cast<double>(n));
}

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
