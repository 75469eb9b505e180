// Counts heap allocations made by the current thread while a MallocCounter is
// alive: malloc/calloc/realloc/aligned_alloc/posix_memalign (and so operator new) are
// interposed in the test
// binary and forwarded to glibc. Used to prove that real-time paths do not allocate.
// Not available under AddressSanitizer (it owns malloc); kMallocCounterAvailable tells.
#pragma once

#include <cstddef>

namespace stride::testing {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kMallocCounterAvailable = false;
#else
inline constexpr bool kMallocCounterAvailable = true;
#endif

class MallocCounter {
 public:
  MallocCounter();
  ~MallocCounter();
  std::size_t count() const;
};

}  // namespace stride::testing
