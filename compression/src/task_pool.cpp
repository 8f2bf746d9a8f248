#include <animz/compression/task_pool.h>

#include <algorithm>
#include <exception>

namespace animz::offline {

struct TaskPool::Loop {
  const std::function<void(uint32_t)>* fn = nullptr;
  uint32_t n = 0, next = 0, running = 0;
  uint32_t depth = 0;  // 0: called from outside any task of this pool
  std::exception_ptr error;
};

namespace {
// How deep in nested loops of a pool the current thread runs (0 outside any task).
thread_local uint32_t t_depth = 0;
}  // namespace

TaskPool::TaskPool(uint32_t threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  for (uint32_t t = 1; t < threads; ++t) workers_.emplace_back([this] { worker(); });
}

TaskPool::~TaskPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

// Takes one index of the first loop at depth >= min_depth that has one, runs it unlocked, and reports whether
// it found one. The lock is held on entry and on return.
bool TaskPool::run_one(std::unique_lock<std::mutex>& lock, uint32_t min_depth) {
  Loop* loop = nullptr;
  // The newest (deepest) loops first: finishing a clip's blocks frees its memory before a new clip starts.
  for (auto it = loops_.rbegin(); it != loops_.rend(); ++it)
    if ((*it)->depth >= min_depth) {
      loop = *it;
      break;
    }
  if (!loop) return false;
  const uint32_t i = loop->next++;
  if (loop->next == loop->n) loops_.erase(std::find(loops_.begin(), loops_.end(), loop));
  ++loop->running;
  lock.unlock();
  const uint32_t saved = t_depth;
  t_depth = loop->depth + 1;
  std::exception_ptr error;
  try {
    (*loop->fn)(i);
  } catch (...) {
    error = std::current_exception();
  }
  t_depth = saved;
  lock.lock();
  if (error && !loop->error) {
    loop->error = error;
    if (loop->next < loop->n) {  // abandon the rest
      loop->next = loop->n;
      loops_.erase(std::find(loops_.begin(), loops_.end(), loop));
    }
  }
  --loop->running;
  if (loop->running == 0 && loop->next == loop->n) wake_.notify_all();
  return true;
}

void TaskPool::worker() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (run_one(lock, 0)) continue;
    if (stop_) return;
    wake_.wait(lock);
  }
}

void TaskPool::parallel_for(uint32_t n, const std::function<void(uint32_t)>& fn) {
  if (n == 0) return;
  if (workers_.empty()) {
    for (uint32_t i = 0; i < n; ++i) fn(i);
    return;
  }
  Loop loop;
  loop.fn = &fn;
  loop.n = n;
  loop.depth = t_depth;
  std::unique_lock lock(mutex_);
  loops_.push_back(&loop);
  wake_.notify_all();
  // Run our own indices, then help loops at least as deep as ours (a top-level caller helps any), then wait.
  const uint32_t help_from = loop.depth;
  while (loop.next < loop.n || loop.running > 0) {
    if (loop.next < loop.n) {
      // Our own loop is in the list; take from it directly so it finishes first.
      const uint32_t i = loop.next++;
      if (loop.next == loop.n) loops_.erase(std::find(loops_.begin(), loops_.end(), &loop));
      ++loop.running;
      lock.unlock();
      std::exception_ptr error;
      const uint32_t saved = t_depth;
      t_depth = loop.depth + 1;
      try {
        fn(i);
      } catch (...) {
        error = std::current_exception();
      }
      t_depth = saved;
      lock.lock();
      --loop.running;
      if (error && !loop.error) {
        loop.error = error;
        if (loop.next < loop.n) {
          loop.next = loop.n;
          loops_.erase(std::find(loops_.begin(), loops_.end(), &loop));
        }
      }
      continue;
    }
    if (run_one(lock, help_from)) continue;
    wake_.wait(lock);
  }
  lock.unlock();
  if (loop.error) std::rethrow_exception(loop.error);
}

}  // namespace animz::offline
