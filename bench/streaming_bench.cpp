// animz_bench_streaming: how many players one Streamer sustains at 60 Hz and 1x speed with zero misses, from a
// memory-mapped file and from streamed reads (pread on the I/O thread), and the latency from a seek to its
// first pose.
//
// The clip: the CMU clips 01_01 and 01_03 (assimp-testmodels) back to back, 120 Hz, 31 joints, 60 s, compressed
// page-aligned, written beside the executable. Each trial gives P players random start times, waits until every
// one has its first pose, then runs a real-time 60 Hz loop for --seconds: every tick one CrowdJob updates each
// player by the wall time since the last tick and samples it (the game thread's work; the streamer's I/O thread
// and decode workers run beside it on the same cores). A trial passes when no pose was held (zero misses) and at least 99%
// of ticks finished their work within the 16.7 ms frame. P doubles until a trial fails, then bisects.
//
// Seek latency: time from Player::seek to the first fresh pose, polling ready(), for random targets; with the
// streamer otherwise idle, and with 1,000 players playing. For streamed reads also "cold": the file's pages are
// dropped from the page cache (posix_fadvise DONTNEED) before each seek, so every seek reads from the device.
//
// Nothing here asserts a time; it is not part of ctest. Figures on a shared machine are noisy: rerun to compare.
//
// Usage: animz_bench_streaming [--seconds S] [--max-players N] [--decode-threads T] [--reads-in-flight K]
//                              [--seeks N] [--source mmap|file|both] [--cost-only] [--read-cost]
//
// --read-cost: only the sources' cost per block: every block of the clip read once per pass in a shuffled order
// (pages in the page cache, one thread), best of 7 passes, through Source::read, through Source::read_many in
// batches, and, for comparison, the earlier mmap source's copy (fstat, then memcpy out of the mapping: SIGBUS if
// the file is cut in between, which is why it is gone), emulated here.

#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/streaming/player.h>
#include <animz/streaming/source.h>
#include <animz/streaming/streamer.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/resource.h>
#include <unistd.h>

using namespace animz;
using namespace animz::offline;
using namespace animz::streaming;
using Clock = std::chrono::steady_clock;

namespace {

using Status = animz::streaming::Status;  // every status here comes from the streamer

struct Config {
  double seconds = 10.0;
  uint32_t max_players = 32768;
  uint32_t decode_threads = 1;
  uint32_t reads_in_flight = 8;
  uint32_t seeks = 200;
  std::string source = "both";
};

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "animz_bench_streaming: %s\n", what.c_str());
  std::exit(1);
}

std::string make_clip_file(const std::string& path) {
  if (std::filesystem::exists(path)) return path;
  const char* dir = "/usr/share/assimp/models/BVH/";
  Clip a = import_file(std::string(dir) + "01_01.bvh").clips.at(0);
  const Clip b = import_file(std::string(dir) + "01_03.bvh").clips.at(0);
  a.name = "cmu_01_01_01_03";
  a.samples.insert(a.samples.end(), b.samples.begin(), b.samples.end());
  a.frame_count += b.frame_count;
  CompressSettings s;
  s.page_aligned = true;
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(a, s, &stats);
  write_file_atomic(path, bytes);
  std::printf("compressed %u frames x %u joints in %.1f s: %zu bytes -> %s\n", a.frame_count, a.joint_count(),
              stats.seconds, bytes.size(), path.c_str());
  return path;
}

double cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::unique_ptr<Source> open_source(const std::string& kind, const std::string& path) {
  std::unique_ptr<Source> s;
  StreamError e;
  const Status st = kind == "mmap" ? open_mapped_file(path, s, &e) : open_streamed_file(path, s, &e);
  if (st != Status::Ok) die(e.message);
  return s;
}

struct Rig {
  Streamer streamer;
  StreamClip* clip = nullptr;
  std::vector<std::unique_ptr<Player>> players;
  Rig(const Config& cfg, const std::string& kind, const std::string& path, uint32_t players_wanted) {
    StreamerOptions o;
    o.decode_threads = cfg.decode_threads;
    o.max_reads_in_flight = cfg.reads_in_flight;
    o.queue_capacity = std::max<uint32_t>(16384, players_wanted * 4);
    o.memory_budget = uint64_t(8) << 30;
    StreamError e;
    if (streamer.start(o, &e) != Status::Ok) die(e.message);
    if (streamer.open_clip(open_source(kind, path), clip, &e) != Status::Ok) die(e.message);
  }
  void add_players(uint32_t n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> start(0.0, clip->view().duration());
    for (uint32_t i = 0; i < n; ++i) {
      PlayerOptions po;
      po.start_time = start(rng);
      std::unique_ptr<Player> p;
      StreamError e;
      if (streamer.create_player(*clip, po, p, &e) != Status::Ok) die(e.message);
      players.push_back(std::move(p));
    }
  }
  // Updates with dt 0 until every player has its first pose (hang guard: 120 s).
  bool warm_up() {
    const auto start = Clock::now();
    for (;;) {
      bool all = true;
      for (auto& p : players) {
        p->update(0.0);
        all &= p->ready();
      }
      if (all) return true;
      if (Clock::now() - start > std::chrono::seconds(120)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
};

struct Trial {
  uint32_t players = 0;
  uint64_t misses = 0, ticks = 0, late_ticks = 0;
  double work_median_ms = 0, work_p99_ms = 0, work_max_ms = 0;
  double blocks_per_s = 0, mb_per_s = 0, decode_ms_per_s = 0;
  double cpu_cores = 0;  // process CPU seconds (all threads) per wall second
  double latency_mean_ms = 0, latency_max_ms = 0;  // request to decoded, over the trial
  bool pass() const { return misses == 0 && late_ticks * 100 <= ticks; }
};

Trial run_trial(const Config& cfg, const std::string& kind, const std::string& path, uint32_t count) {
  Rig rig(cfg, kind, path, count);
  rig.add_players(count, 1234 + count);
  Trial t;
  t.players = count;
  if (!rig.warm_up()) {
    t.misses = ~uint64_t(0);
    return t;
  }
  const uint32_t joints = rig.clip->view().joint_count();
  std::vector<Transform> pose(joints);
  // One CrowdJob over the whole crowd per tick; every player samples into the same scratch pose.
  std::vector<Player*> crowd;
  for (auto& p : rig.players) crowd.push_back(p.get());
  const std::vector<std::span<Transform>> outputs(crowd.size(), std::span<Transform>(pose));
  CrowdJob job;
  job.players = crowd;
  job.outputs = outputs;
  const StreamerCounters before = rig.streamer.counters();
  uint64_t misses_before = 0;
  for (auto& p : rig.players) misses_before += p->counters().misses;
  const auto period = std::chrono::nanoseconds(16666667);
  std::vector<double> work;
  const double cpu0 = cpu_seconds();
  const auto begin = Clock::now();
  auto next = begin;
  auto last = begin;
  while (Clock::now() - begin < std::chrono::duration<double>(cfg.seconds)) {
    std::this_thread::sleep_until(next);
    const auto tick = Clock::now();
    const double dt = std::chrono::duration<double>(tick - last).count();
    last = tick;
    job.dt = dt;
    if (job.run() != Status::Ok) die("CrowdJob::run");
    t.misses += job.misses;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - tick).count();
    work.push_back(ms);
    t.late_ticks += ms > 16.6667;
    next += period;
    if (next < Clock::now()) next = Clock::now();  // overloaded: do not bunch up ticks
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
  t.cpu_cores = (cpu_seconds() - cpu0) / elapsed;
  const StreamerCounters after = rig.streamer.counters();
  t.ticks = work.size();
  std::sort(work.begin(), work.end());
  t.work_median_ms = work[work.size() / 2];
  t.work_p99_ms = work[std::min(work.size() - 1, work.size() * 99 / 100)];
  t.work_max_ms = work.back();
  t.blocks_per_s = double(after.blocks_read - before.blocks_read) / elapsed;
  t.mb_per_s = double(after.bytes_read - before.bytes_read) / elapsed / 1e6;
  t.decode_ms_per_s = double(after.decode_ns - before.decode_ns) / elapsed / 1e6;
  const uint64_t decoded = after.blocks_decoded - before.blocks_decoded;
  t.latency_mean_ms = decoded ? double(after.latency_sum_ns - before.latency_sum_ns) / double(decoded) / 1e6 : 0.0;
  t.latency_max_ms = double(after.latency_max_ns) / 1e6;  // includes the warm-up
  return t;
}

void print_trial(const Trial& t) {
  if (t.misses == ~uint64_t(0)) {
    std::printf("  %6u players: did not warm up\n", t.players);
    return;
  }
  std::printf("  %6u players: %s  misses %llu, ticks %llu (late %llu), work per tick median %.2f ms p99 %.2f max %.2f; "
              "%.0f blocks/s, %.1f MB/s read, decode %.1f ms/s, latency mean %.2f ms max %.1f; CPU %.2f cores\n",
              t.players, t.pass() ? "PASS" : "FAIL", (unsigned long long)t.misses, (unsigned long long)t.ticks,
              (unsigned long long)t.late_ticks, t.work_median_ms, t.work_p99_ms, t.work_max_ms, t.blocks_per_s,
              t.mb_per_s, t.decode_ms_per_s, t.latency_mean_ms, t.latency_max_ms, t.cpu_cores);
  std::fflush(stdout);
}

uint32_t sustained(const Config& cfg, const std::string& kind, const std::string& path) {
  std::printf("\n%s: players at 60 Hz, 1x, %.0f s per trial, %u decode thread(s), %u reads in flight\n", kind.c_str(),
              cfg.seconds, cfg.decode_threads, cfg.reads_in_flight);
  uint32_t good = 0, bad = 0;
  for (uint32_t n = 250; n <= cfg.max_players; n *= 2) {
    const Trial t = run_trial(cfg, kind, path, n);
    print_trial(t);
    if (!t.pass()) {
      bad = n;
      break;
    }
    good = n;
  }
  // Bisect to within 10% between the last pass and the first failure.
  while (bad && good && bad - good > std::max<uint32_t>(good / 10, 50)) {
    const uint32_t mid = (good + bad) / 2;
    const Trial t = run_trial(cfg, kind, path, mid);
    print_trial(t);
    (t.pass() ? good : bad) = mid;
  }
  std::printf("%s: sustained %u players with zero misses%s\n", kind.c_str(), good,
              bad ? "" : " (the most tried: raise --max-players)");
  return good;
}

struct Latency {
  double median_us = 0, p90_us = 0, p99_us = 0, max_us = 0;
};

Latency seek_latency(const Config& cfg, const std::string& kind, const std::string& path, uint32_t background,
                     bool cold) {
  Rig rig(cfg, kind, path, background + 1);
  rig.add_players(background, 99);
  if (!rig.warm_up()) die("warm-up timed out");
  std::unique_ptr<Player> p;
  if (rig.streamer.create_player(*rig.clip, {}, p) != Status::Ok) die("player");
  const int fd = cold ? ::open(path.c_str(), O_RDONLY) : -1;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> when(0.0, rig.clip->view().duration());
  std::vector<double> us;
  std::vector<Transform> pose(rig.clip->view().joint_count());
  auto last = Clock::now();
  for (uint32_t i = 0; i < cfg.seeks; ++i) {
    if (fd >= 0) ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
    const double t = when(rng);
    const auto t0 = Clock::now();
    p->seek(t);
    // Meanwhile the background players keep playing at 60 Hz.
    while (!p->ready()) {
      p->update(0.0);
      if (background > 0 && Clock::now() - last > std::chrono::microseconds(16667)) {
        const double dt = std::chrono::duration<double>(Clock::now() - last).count();
        last = Clock::now();
        for (auto& q : rig.players) {
          q->update(dt);
          (void)q->sample(pose);
        }
      }
      if (Clock::now() - t0 > std::chrono::seconds(30)) die("seek did not complete in 30 s");
      std::this_thread::yield();  // two cores: leave them to the I/O thread and the decode worker
    }
    if (p->sample(pose) != Status::Ok) die("sample after ready");
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  if (fd >= 0) ::close(fd);
  std::sort(us.begin(), us.end());
  Latency l;
  l.median_us = us[us.size() / 2];
  l.p90_us = us[us.size() * 9 / 10];
  l.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  l.max_us = us.back();
  return l;
}

void print_latency(const char* what, const Latency& l) {
  std::printf("  %-44s median %8.1f us  p90 %8.1f  p99 %8.1f  max %8.1f\n", what, l.median_us, l.p90_us, l.p99_us,
              l.max_us);
  std::fflush(stdout);
}

// The game thread's cost per player per tick, apart from any waiting: `count` players at 1x over a memory
// source, 600 ticks of 1/60 s run back to back (blocks are decoded beside this by the streamer's threads).
void game_thread_cost(const Config& cfg, const std::string& path, int count) {
  Streamer streamer;
  StreamerOptions o;
  o.decode_threads = cfg.decode_threads;
  o.memory_budget = uint64_t(1) << 30;
  if (streamer.start(o) != Status::Ok) die("start");
  StreamClip* clip = nullptr;
  if (streamer.open_clip(memory_source(read_file(path)), clip) != Status::Ok) die("open");
  std::vector<std::unique_ptr<Player>> players;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> start(0.0, clip->view().duration());
  for (int i = 0; i < count; ++i) {
    PlayerOptions po;
    po.start_time = start(rng);
    std::unique_ptr<Player> p;
    if (streamer.create_player(*clip, po, p) != Status::Ok) die("player");
    players.push_back(std::move(p));
  }
  std::vector<Transform> pose(clip->view().joint_count());
  std::vector<double> update_ns, sample_ns;
  uint64_t misses = 0;
  for (int tick = 0; tick < 600; ++tick) {
    const auto t0 = Clock::now();
    for (auto& p : players) p->update(1.0 / 60);
    const auto t1 = Clock::now();
    for (auto& p : players) misses += p->sample(pose) != Status::Ok;
    const auto t2 = Clock::now();
    update_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(players.size()));
    sample_ns.push_back(std::chrono::duration<double, std::nano>(t2 - t1).count() / double(players.size()));
  }
  std::sort(update_ns.begin(), update_ns.end());
  std::sort(sample_ns.begin(), sample_ns.end());
  std::printf("game-thread cost per player per tick (%d players, %u joints, memory source): update %.0f ns, "
              "sample %.0f ns (medians over 600 ticks; %llu held poses while running flat out)\n",
              count, clip->view().joint_count(), update_ns[300], sample_ns[300], (unsigned long long)misses);
}

void read_cost(const std::string& path) {
  const std::vector<std::byte> bytes = read_file(path);
  ClipView view;
  if (ClipView::open(bytes, view) != animz::Status::Ok) die("open " + path);
  std::vector<uint32_t> order(view.block_count());
  for (uint32_t b = 0; b < view.block_count(); ++b) order[b] = b;
  std::shuffle(order.begin(), order.end(), std::mt19937(42));
  std::vector<std::byte> buffers(size_t(64) * 65536);
  auto best_of = [&](auto&& pass) {
    double best = 1e300;
    for (int r = 0; r < 7; ++r) {
      const auto t0 = Clock::now();
      pass();
      best = std::min(best, std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / double(order.size()));
    }
    return best;
  };
  std::printf("\nread cost per block (%u blocks, mean %.0f bytes, page cache warm, best of 7 passes):\n",
              view.block_count(), double(view.file_size() - view.block_range(0).offset) / view.block_count());
  for (const char* kind : {"mmap", "file"}) {
    std::unique_ptr<Source> source = open_source(kind, path);
    StreamError e;
    const double single = best_of([&] {
      for (uint32_t b : order) {
        const BlockRange r = view.block_range(b);
        if (source->read(r.offset, std::span(buffers).first(r.size), e) != Status::Ok) die(e.message);
      }
    });
    std::printf("  %-4s Source::read, one call per block              %8.0f ns\n", kind, single);
    for (size_t k : {4, 8, 16, 64}) {
      const double batched = best_of([&] {
        ReadRange ranges[64];
        for (size_t i = 0; i < order.size(); i += k) {
          const size_t n = std::min(k, order.size() - i);
          for (size_t j = 0; j < n; ++j) {
            const BlockRange r = view.block_range(order[i + j]);
            ranges[j] = {r.offset, std::span(buffers).subspan(j * 65536, r.size)};
          }
          for (size_t done = source->read_many(std::span(ranges, n)); done < n; ++done)  // the rest one by one
            if (source->read(ranges[done].offset, ranges[done].out, e) != Status::Ok) die(e.message);
        }
      });
      std::printf("  %-4s Source::read_many, batches of %-2zu                %8.0f ns\n", kind, k, batched);
    }
  }
  const int fd = ::open(path.c_str(), O_RDONLY);
  void* map = ::mmap(nullptr, bytes.size(), PROT_READ, MAP_SHARED, fd, 0);
  if (fd < 0 || map == MAP_FAILED) die("mmap " + path);
  const double old = best_of([&] {
    for (uint32_t b : order) {
      const BlockRange r = view.block_range(b);
      struct stat st;
      if (::fstat(fd, &st) != 0 || uint64_t(st.st_size) < r.offset + r.size) die("fstat");
      std::memcpy(buffers.data(), static_cast<const std::byte*>(map) + r.offset, r.size);
    }
  });
  const double bare = best_of([&] {
    for (uint32_t b : order) {
      const BlockRange r = view.block_range(b);
      std::memcpy(buffers.data(), static_cast<const std::byte*>(map) + r.offset, r.size);
    }
  });
  std::printf("  earlier mmap source (fstat + memcpy, not signal-safe)  %8.0f ns\n", old);
  std::printf("  memcpy out of the mapping alone (no check at all)      %8.0f ns\n", bare);
  ::munmap(map, bytes.size());
  ::close(fd);
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  animz::cli::Parser p("animz_bench_streaming", "[options]",
                       "Measures animz::streaming: game-thread cost, sustained players, seek latency, read cost\n"
                       "(see the comment at the top of bench/streaming_bench.cpp).");
  p.number("--seconds", "S", "a number of seconds", "length of each sustained run", &cfg.seconds, animz::cli::Positive);
  p.number("--max-players", "N", "a whole number", "most players tried", &cfg.max_players, animz::cli::Positive);
  p.number("--decode-threads", "N", "a whole number", "decode workers", &cfg.decode_threads, animz::cli::Positive);
  p.number("--reads-in-flight", "N", "a whole number", "reads queued at once", &cfg.reads_in_flight,
           animz::cli::Positive);
  p.number("--seeks", "N", "a whole number", "random seeks per latency figure (0: none)", &cfg.seeks);
  p.text("--source", "mmap|file|both", "which sources to measure", &cfg.source);
  p.flag("--cost-only", "only the game-thread cost", [&cfg] { cfg.source = "none"; });
  p.flag("--read-cost", "only the read cost per block", [&cfg] { cfg.source = "read-cost"; });
  if (auto code = p.parse(argc, argv)) return *code;
  const std::string exe_dir = std::filesystem::absolute(argv[0]).parent_path().string();
  const std::string path = make_clip_file(exe_dir + "/streaming_bench_clip.animz");
  std::printf("clip %s, %u hardware threads\n", path.c_str(), std::thread::hardware_concurrency());

  if (cfg.source == "read-cost") {
    read_cost(path);
    return 0;
  }
  std::printf("\n");
  for (int count : {100, 1000, 10000}) game_thread_cost(cfg, path, count);

  std::vector<std::string> kinds;
  if (cfg.source == "both" || cfg.source == "mmap") kinds.push_back("mmap");
  if (cfg.source == "both" || cfg.source == "file") kinds.push_back("file");
  std::vector<std::pair<std::string, uint32_t>> results;
  for (const std::string& k : kinds) results.emplace_back(k, sustained(cfg, k, path));

  if (cfg.seeks > 0) std::printf("\nseek to first pose (%u random seeks each):\n", cfg.seeks);
  for (const std::string& k : cfg.seeks > 0 ? kinds : std::vector<std::string>{}) {
    print_latency((k + ", idle streamer").c_str(), seek_latency(cfg, k, path, 0, false));
    print_latency((k + ", 1000 players playing").c_str(), seek_latency(cfg, k, path, 1000, false));
    if (k == "file") print_latency("file, idle, page cache dropped before each", seek_latency(cfg, k, path, 0, true));
  }
  std::printf("\nsummary:");
  for (auto& [k, n] : results) std::printf(" %s %u players;", k.c_str(), n);
  std::printf(" (60 Hz, 1x, zero misses)\n");
  return 0;
}
