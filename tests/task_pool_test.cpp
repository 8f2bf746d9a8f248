// animz::offline::TaskPool: nested loops on one set of threads, every index once, exceptions, and the compressor on a
// pool giving the same bytes as on its own threads.
#include <animz/compression/compress.h>
#include <animz/compression/import.h>
#include <animz/compression/task_pool.h>
#include <doctest/doctest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "test_data.h"

TEST_CASE("every index of nested loops runs once, on at most the pool's threads") {
  for (uint32_t threads : {1u, 2u, 4u}) {
    CAPTURE(threads);
    animz::offline::TaskPool pool(threads);
    CHECK(pool.threads() == threads);
    std::vector<std::atomic<int>> hits(50 * 37);
    std::mutex m;
    std::set<std::thread::id> seen;
    pool.parallel_for(50, [&](uint32_t i) {
      pool.parallel_for(37, [&](uint32_t k) {
        hits[i * 37 + k]++;
        std::lock_guard lock(m);
        seen.insert(std::this_thread::get_id());
      });
    });
    for (auto& h : hits) CHECK(h.load() == 1);
    CHECK(seen.size() <= threads);
  }
}

TEST_CASE("an exception stops the loop and reaches the caller; the pool stays usable") {
  animz::offline::TaskPool pool(3);
  std::atomic<int> ran{0};
  CHECK_THROWS_WITH(pool.parallel_for(1000,
                                      [&](uint32_t i) {
                                        ++ran;
                                        if (i == 5) throw std::runtime_error("clip 5 is bad");
                                      }),
                    "clip 5 is bad");
  CHECK(ran.load() < 1000);
  std::atomic<int> again{0};
  pool.parallel_for(10, [&](uint32_t) { ++again; });
  CHECK(again.load() == 10);
}

TEST_CASE("compress on a shared pool writes the same bytes as on 1 thread, clips in parallel") {
  const std::string walk = std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh";
  animz::test::require_file(walk);
  const animz::offline::Import imported = animz::offline::import_file(walk);
  animz::offline::Clip clip = imported.clips.at(0);
  animz::offline::CompressSettings one;
  one.threads = 1;
  const std::vector<std::byte> expected = animz::offline::compress(clip, one);
  animz::offline::TaskPool pool(3);
  animz::offline::CompressSettings shared;
  shared.pool = &pool;
  std::vector<std::vector<std::byte>> out(4);
  pool.parallel_for(4, [&](uint32_t i) { out[i] = animz::offline::compress(clip, shared); });
  for (const auto& bytes : out) CHECK(bytes == expected);
}
