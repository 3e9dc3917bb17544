// malloc, calloc, realloc, free and the aligned allocators, defined in the program so that every
// allocation (operator new's and Eigen's, which calls std::malloc) passes here, then forwarded to
// glibc's own implementations (__libc_malloc and the others it exports for this purpose).
#include "heap_counter.hpp"

#include <atomic>

// Not under AddressSanitizer, which replaces malloc itself (interposed twice, a sanitized Debug
// build crashed at start): there the figures stay 0, as heapCounted() says.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#include <unistd.h>

#include <cerrno>
#include <cstddef>

// Declared here rather than through <malloc.h> and <cstdlib>: those headers declare malloc and the
// others with reserved parameter names (__size, __ptr), which clang-tidy's
// readability-inconsistent-declaration-parameter-name reports against the definitions below.
// The __libc_ names are glibc's, reserved because they belong to the implementation.
extern "C" {
std::size_t malloc_usable_size(void* pointer) noexcept;
// NOLINTBEGIN(bugprone-reserved-identifier)
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void __libc_free(void* pointer) noexcept;
// NOLINTEND(bugprone-reserved-identifier)
}

namespace {

std::atomic<std::size_t> in_use{0};
std::atomic<std::size_t> peak{0};

void* counted(void* pointer) {
  if (pointer == nullptr) return pointer;
  const std::size_t now = in_use.fetch_add(malloc_usable_size(pointer), std::memory_order_relaxed) + malloc_usable_size(pointer);
  std::size_t seen = peak.load(std::memory_order_relaxed);
  while (now > seen && !peak.compare_exchange_weak(seen, now, std::memory_order_relaxed)) {
  }
  return pointer;
}

void uncount(void* pointer) {
  if (pointer != nullptr) in_use.fetch_sub(malloc_usable_size(pointer), std::memory_order_relaxed);
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) noexcept { return counted(__libc_malloc(size)); }
void* calloc(std::size_t count, std::size_t size) noexcept { return counted(__libc_calloc(count, size)); }
void free(void* pointer) noexcept {
  uncount(pointer);
  __libc_free(pointer);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  uncount(pointer);
  void* moved = __libc_realloc(pointer, size);
  if (moved == nullptr && size != 0 && pointer != nullptr) return counted(pointer);  // the old block stays
  return counted(moved);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept { return counted(__libc_memalign(alignment, size)); }
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* pointer = memalign(alignment, size);
  if (pointer == nullptr) return ENOMEM;
  *out = pointer;
  return 0;
}
void* valloc(std::size_t size) noexcept { return memalign(static_cast<std::size_t>(sysconf(_SC_PAGESIZE)), size); }
void* pvalloc(std::size_t size) noexcept {
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return memalign(page, (size + page - 1) / page * page);
}

}  // extern "C"

namespace comap::bench {
bool heapCounted() { return true; }
std::size_t heapInUse() { return in_use.load(); }
std::size_t heapPeak() { return peak.load(); }
void resetHeapPeak() { peak.store(in_use.load()); }
}  // namespace comap::bench

#else

namespace comap::bench {
bool heapCounted() { return false; }
std::size_t heapInUse() { return 0; }
std::size_t heapPeak() { return 0; }
void resetHeapPeak() {}
}  // namespace comap::bench

#endif
