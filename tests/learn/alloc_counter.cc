// A counting replacement of the global operator new for the learn tests.

#include "learn/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_count{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)

namespace adb::test {
bool AllocationsAreCounted() { return false; }
void StartCountingAllocations() {}
long StopCountingAllocations() { return 0; }
}  // namespace adb::test

#else

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace adb::test {
bool AllocationsAreCounted() { return true; }
void StartCountingAllocations() {
  g_count = 0;
  g_counting = true;
}
long StopCountingAllocations() {
  g_counting = false;
  return g_count.load();
}
}  // namespace adb::test

#endif
