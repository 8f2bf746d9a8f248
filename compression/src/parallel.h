// A minimal parallel loop for the compressor (internal).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <animz/compression/compress.h>
#include <animz/compression/task_pool.h>

namespace animz::offline {

// Runs fn(i) for i in [0, n) on `threads` threads (0 = every core). Work is handed out one index at a time, so
// results must depend on i alone; the first exception is rethrown on the caller's thread.
template <typename Fn>
void parallel_for(uint32_t n, uint32_t threads, Fn&& fn) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, n);
  if (threads <= 1) {
    for (uint32_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<uint32_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (uint32_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (uint32_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// The compressor's loops: on settings.pool when one is given (threads then ignored), else as above.
template <typename Fn>
void parallel_for(uint32_t n, const CompressSettings& settings, Fn&& fn) {
  if (settings.pool)
    settings.pool->parallel_for(n, std::function<void(uint32_t)>(std::ref(fn)));
  else
    parallel_for(n, settings.threads, fn);
}

}  // namespace animz::offline
