// animz compression: a pool of worker threads that parallel loops share, so a batch of clips and the blocks of
// each clip run on the same threads (animz compress runs files x clips x blocks on one pool of -j threads).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace animz::offline {

class TaskPool {
 public:
  // threads: how many threads run a loop, the calling thread included (0 = every core); threads - 1 workers
  // are started here and live until the pool is destroyed. No thread is created per loop or per task.
  explicit TaskPool(uint32_t threads = 0);
  ~TaskPool();
  TaskPool(const TaskPool&) = delete;
  TaskPool& operator=(const TaskPool&) = delete;

  uint32_t threads() const { return uint32_t(workers_.size()) + 1; }

  // Runs fn(i) for every i in [0, n) and returns when all have run. The caller runs indices too; idle workers
  // take indices of any running loop, so loops nest: fn may itself call parallel_for (a loop over clips whose
  // bodies loop over blocks). While a nested loop waits for its last indices, its thread helps other nested
  // loops, never an outer one, so the stack stays bounded. Indices are handed out one at a time in no fixed
  // order: results must depend on i alone. The first exception fn throws is rethrown here after the loop's
  // other indices are abandoned (those already running finish). Cost: one lock per index.
  void parallel_for(uint32_t n, const std::function<void(uint32_t)>& fn);

 private:
  struct Loop;
  bool run_one(std::unique_lock<std::mutex>& lock, uint32_t min_depth);
  void worker();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Loop*> loops_;  // loops with indices left to hand out
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace animz::offline
