#include "allocation_count.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STEWART_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define STEWART_ASAN 1
#endif

namespace {
std::atomic<long> g_allocs{0};
}

// Under AddressSanitizer the runtime owns the global operator new / delete (a replacement of some of them
// mixes its allocations with ours: alloc-dealloc-mismatch), so nothing is counted there.
#ifndef STEWART_ASAN
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif

namespace stewart::vision::test {

long allocationCount() { return g_allocs.load(); }

bool allocationsCounted() {
#ifdef STEWART_ASAN
  return false;
#else
  return true;
#endif
}

}  // namespace stewart::vision::test
