#include "test_support/malloc_counter.h"

#include <cstddef>

namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_count = 0;
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  if (g_counting) ++g_count;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  if (g_counting) ++g_count;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  if (g_counting) ++g_count;
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  if (g_counting) ++g_count;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t size) {
  if (g_counting) ++g_count;
  *p = __libc_memalign(alignment, size);
  return *p ? 0 : 12;  // ENOMEM
}
}
#endif

namespace stride::testing {

MallocCounter::MallocCounter() {
  g_count = 0;
  g_counting = true;
}
MallocCounter::~MallocCounter() { g_counting = false; }
std::size_t MallocCounter::count() const { return g_count; }

}  // namespace stride::testing
