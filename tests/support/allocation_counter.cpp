#include "support/allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

// Counts every heap allocation of the process: operator new, and (outside AddressSanitizer)
// malloc, calloc, realloc and the aligned forms too, since Eigen and C libraries allocate
// through malloc. The C functions are replaced by definitions that forward to glibc's own
// (__libc_malloc and friends). Under ASan, which owns malloc, only operator new is counted:
// the sanitizer build checks Eigen with set_is_malloc_allowed(false) instead.

namespace {
std::atomic<long> g_allocations{0};
void count() noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define COBOT_GUARD_COUNT_MALLOC 0
#else
#define COBOT_GUARD_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void __libc_free(void* p);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr)
    return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) {
  __libc_free(p);
}
}
#endif

void* operator new(std::size_t n) {
  // Outside ASan the malloc below counts it.
  if (!COBOT_GUARD_COUNT_MALLOC)
    count();
  if (void* p = std::malloc(n == 0 ? 1 : n))
    return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace cobot_guard::test {
long allocation_count() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}
bool counts_malloc() noexcept {
  return COBOT_GUARD_COUNT_MALLOC != 0;
}
}  // namespace cobot_guard::test
