// Replaces the global operator new and delete of the test executable whose one translation unit includes this
// header (include it nowhere else), so that a test can assert that a hot path does not allocate. Every plain,
// aligned and nothrow form is counted; everything is freed with free().
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace animz::test {

// Allocations by every thread of the process.
inline std::atomic<uint64_t> g_allocations{0};
// Allocations by the calling thread (a player's hot path runs on the test's thread, its streamer on another).
inline thread_local uint64_t t_allocations = 0;

// align 0: malloc; else aligned_alloc at max(align, sizeof(void*)). Throws std::bad_alloc like operator new.
inline void* counted_alloc(std::size_t n, std::size_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  const std::size_t a = align ? std::max(align, sizeof(void*)) : 0;
  void* p = a ? std::aligned_alloc(a, (n + a - 1) / a * a) : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}

inline void* counted_alloc_nothrow(std::size_t n, std::size_t align) noexcept {
  try {
    return counted_alloc(n, align);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace animz::test

void* operator new(std::size_t n) { return animz::test::counted_alloc(n, 0); }
void* operator new[](std::size_t n) { return animz::test::counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return animz::test::counted_alloc(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return animz::test::counted_alloc(n, std::size_t(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return animz::test::counted_alloc_nothrow(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return animz::test::counted_alloc_nothrow(n, 0);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return animz::test::counted_alloc_nothrow(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return animz::test::counted_alloc_nothrow(n, std::size_t(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
