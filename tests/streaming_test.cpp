// animz::streaming: players over memory, mmap and streamed-file sources give the runtime's in-memory poses bit for
// bit (forward, reverse, variable speed, looping, seeks); faults (truncation, checksums, read errors, a file that
// shrinks while mapped, the budget) are clear errors; late blocks hold the last pose; and a 20-minute cinematic
// plays from a streamed file with resident memory bounded by header + block index + the ring.
//
// No test asserts a wall-clock limit: waits for asynchronous readiness poll with a generous timeout that only
// guards against a hang.
#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/scalar_tracks.h>
#include <animz/streaming/player.h>
#include <animz/streaming/source.h>
#include <animz/streaming/streamer.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <map>
#include <new>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "test_data.h"

#include "counting_allocator.h"  // the players' hot path runs on the test's thread: t_allocations
using animz::test::t_allocations;

// Inside animz::streaming, so that Status is the streamer's (animz::Status is the runtime's).
namespace animz::streaming {
using namespace animz::offline;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

constexpr double kHangGuardSeconds = 120.0;

const Clip& bvh(const std::string& name) {
  static std::map<std::string, Clip> cache;  // node-based: references stay valid as it grows
  if (auto it = cache.find(name); it != cache.end()) return it->second;
  const std::string path = test::kBvhDir + "/" + name;
  test::require_file(path);
  return cache.emplace(name, import_file(path).clips.at(0)).first->second;
}

Clip first_frames(const Clip& c, uint32_t count) {
  Clip out = c;
  out.frame_count = count;
  out.samples.resize(size_t(count) * c.joint_count());
  return out;
}

// 01_01's first 600 frames (5 s at 120 Hz, 38 blocks, the last one 8 frames): page-aligned or packed.
const std::vector<std::byte>& small_file(bool page_aligned) {
  static std::vector<std::byte> files[2];
  std::vector<std::byte>& f = files[page_aligned];
  if (f.empty()) {
    CompressSettings s;
    s.page_aligned = page_aligned;
    f = compress(first_frames(bvh("01_01.bvh"), 600), s);
  }
  return f;
}

// A file in the test's working directory, unique per process (ctest runs test cases in parallel), removed at exit.
struct TempFile {
  std::string path;
  TempFile(const std::string& stem, const std::vector<std::byte>& bytes)
      : path(stem + "." + std::to_string(::getpid()) + ".animz") {
    write_file_atomic(path, bytes);
  }
  ~TempFile() { std::filesystem::remove(path); }
};

// The in-memory reference: the runtime's ClipSampler over the whole file.
struct Reference {
  ClipView view;
  ClipSampler sampler;
  explicit Reference(const std::vector<std::byte>& bytes) {
    REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
    REQUIRE(sampler.init(view) == animz::Status::Ok);
  }
};

bool same_bits(std::span<const Transform> a, std::span<const Transform> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Transform)) == 0);
}

// Polls until pred() holds, calling update(0) so the player collects finished blocks; fails the test after the
// hang guard.
template <typename Pred>
bool wait_for(Player& p, Pred pred) {
  const auto start = std::chrono::steady_clock::now();
  while (!pred()) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(kHangGuardSeconds)) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(20));
    p.update(0.0);
  }
  return true;
}

bool wait_ready(Player& p) { return wait_for(p, [&] { return p.ready(); }); }

enum class Kind { Memory, Mapped, Streamed };
const char* kind_name(Kind k) { return k == Kind::Memory ? "memory" : k == Kind::Mapped ? "mmap" : "streamed file"; }

std::unique_ptr<Source> make_source(Kind kind, const std::vector<std::byte>& bytes, const std::string& path) {
  std::unique_ptr<Source> s;
  StreamError e;
  if (kind == Kind::Memory) return memory_source(std::span<const std::byte>(bytes));
  const Status st = kind == Kind::Mapped ? open_mapped_file(path, s, &e) : open_streamed_file(path, s, &e);
  INFO(e.message);
  REQUIRE(st == Status::Ok);
  return s;
}

// Events, recorded on the thread that updates the players (the test's).
struct Events {
  std::vector<Event> list;
  std::vector<std::string> messages;
  static void record(const Event& e, void* user) {
    auto* self = static_cast<Events*>(user);
    self->list.push_back(e);
    self->messages.emplace_back(e.message);
  }
  size_t count(EventKind k, Status s) const {
    size_t n = 0;
    for (const Event& e : list) n += e.kind == k && e.status == s;
    return n;
  }
};

struct Rig {
  Streamer streamer;
  StreamClip* clip = nullptr;
  Events events;
  explicit Rig(std::unique_ptr<Source> source, StreamerOptions options = {}) {
    options.on_event = &Events::record;
    options.event_user = &events;
    REQUIRE(streamer.start(options) == Status::Ok);
    StreamError e;
    const Status s = streamer.open_clip(std::move(source), clip, &e);
    INFO(e.message);
    REQUIRE(s == Status::Ok);
  }
  std::unique_ptr<Player> player(const PlayerOptions& o = {}) {
    std::unique_ptr<Player> p;
    StreamError e;
    const Status s = streamer.create_player(*clip, o, p, &e);
    INFO(e.message);
    REQUIRE(s == Status::Ok);
    return p;
  }
};

// Plays `steps` updates of dt seconds with speed(k), waiting at each step until the pose is resident, and checks
// every pose against ClipSampler at the player's own time, bit for bit. Returns the number of mismatches.
int play_exact(Player& p, Reference& ref, int steps, double dt, const std::function<float(int)>& speed) {
  const uint32_t n = ref.view.joint_count();
  std::vector<Transform> got(n), want(n);
  int mismatches = 0;
  for (int k = 0; k < steps; ++k) {
    p.set_speed(speed(k));
    p.update(dt);
    REQUIRE(wait_ready(p));
    REQUIRE(p.sample(got) == Status::Ok);
    REQUIRE(ref.sampler.sample(p.time(), p.looping(), p.rounding(), want) == animz::Status::Ok);
    if (!same_bits(got, want)) {
      if (mismatches == 0) MESSAGE("first mismatch at step " << k << ", t = " << p.time());
      ++mismatches;
    }
  }
  return mismatches;
}

}  // namespace

TEST_CASE("streaming: players are bit-exact with in-memory decoding (forward, reverse, variable speed, looping)") {
  for (bool page_aligned : {true, false}) {
    const std::vector<std::byte>& bytes = small_file(page_aligned);
    TempFile file(page_aligned ? "stream_exact_paged" : "stream_exact_packed", bytes);
    Reference ref(bytes);
    const double duration = ref.view.duration();
    for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed}) {
      CAPTURE(kind_name(kind));
      CAPTURE(page_aligned);
      Rig rig(make_source(kind, bytes, file.path));
      {
        INFO("forward 1x at 60 Hz, clamped past the end");
        PlayerOptions o;
        o.looping = Looping::Clamp;
        auto p = rig.player(o);
        CHECK(play_exact(*p, ref, int(duration * 60) + 30, 1.0 / 60, [](int) { return 1.0f; }) == 0);
        CHECK(p->time() == doctest::Approx(duration));  // clamped at the end
      }
      {
        INFO("reverse from the end at 120 Hz updates");
        PlayerOptions o;
        o.looping = Looping::Clamp;
        o.start_time = duration;
        o.speed = -1.0f;
        auto p = rig.player(o);
        CHECK(play_exact(*p, ref, int(duration * 120) + 10, 1.0 / 120, [](int) { return -1.0f; }) == 0);
        CHECK(p->time() == 0.0);
      }
      {
        INFO("variable speed, both directions, up to 12x, looping");
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> jitter(-0.5f, 0.5f);
        auto p = rig.player({});
        CHECK(play_exact(*p, ref, 900, 1.0 / 60,
                         [&](int k) { return 6.0f * std::sin(float(k) * 0.02f) * (1.0f + jitter(rng)) * 2.0f; }) == 0);
      }
      {
        INFO("looping forward across the end, three times round");
        PlayerOptions o;
        o.start_time = duration - 0.3;
        auto p = rig.player(o);
        CHECK(play_exact(*p, ref, int(3 * duration * 30), 1.0 / 30, [](int) { return 1.0f; }) == 0);
        CHECK(p->time() > 3 * duration);
      }
      {
        INFO("looping backwards across 0, with nearest-frame rounding");
        PlayerOptions o;
        o.start_time = 0.2;
        o.speed = -1.5f;
        o.rounding = Rounding::Nearest;
        auto p = rig.player(o);
        CHECK(play_exact(*p, ref, int(duration * 60), 1.0 / 60, [](int) { return -1.5f; }) == 0);
        CHECK(p->time() < -duration);
      }
      {
        INFO("fast forward at 40x skips blocks no pose lands in; ring of 3");
        PlayerOptions o;
        o.ring_blocks = 3;
        auto p = rig.player(o);
        CHECK(play_exact(*p, ref, 120, 1.0 / 60, [](int) { return 40.0f; }) == 0);
      }
      const StreamerCounters c = rig.streamer.counters();
      CHECK(c.failures == 0);
      CHECK(c.blocks_decoded > 0);
      CHECK(c.blocks_read >= c.blocks_decoded);
      CHECK(c.bytes_read > 0);
    }
  }
}

TEST_CASE("streaming: seeks land anywhere through the block index and are exact") {
  const std::vector<std::byte>& bytes = small_file(true);
  TempFile file("stream_seek", bytes);
  Reference ref(bytes);
  for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    Rig rig(make_source(kind, bytes, file.path));
    for (Looping looping : {Looping::Wrap, Looping::Clamp}) {
      PlayerOptions o;
      o.looping = looping;
      auto p = rig.player(o);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> when(-2.0, ref.view.duration() + 2.0);
      std::vector<Transform> got(ref.view.joint_count()), want(ref.view.joint_count());
      int mismatches = 0;
      for (int i = 0; i < 200; ++i) {
        const double t = i == 0 ? 0.0 : i == 1 ? ref.view.duration() : when(rng);
        p->seek(t);
        REQUIRE(wait_ready(*p));
        REQUIRE(p->sample(got) == Status::Ok);
        REQUIRE(ref.sampler.sample(p->time(), looping, Rounding::None, want) == animz::Status::Ok);
        mismatches += !same_bits(got, want);
        // And a few frames on from there.
        p->update(1.0 / 60);
        REQUIRE(wait_ready(*p));
        REQUIRE(p->sample(got) == Status::Ok);
        REQUIRE(ref.sampler.sample(p->time(), looping, Rounding::None, want) == animz::Status::Ok);
        mismatches += !same_bits(got, want);
      }
      CHECK(mismatches == 0);
    }
  }
}

TEST_CASE("streaming: a late block never blocks the caller, the player holds its last good pose and reports it") {
  const std::vector<std::byte>& bytes = small_file(true);
  Reference ref(bytes);
  // Every read takes 200 ms: far longer than a sample() call could go unnoticed.
  auto faulty = std::make_unique<FaultySource>(memory_source(std::span<const std::byte>(bytes)));
  FaultySource* source = faulty.get();
  FaultPlan slow;
  slow.delay_us = 200000;
  source->set_plan(slow);
  Rig rig(std::move(faulty));
  PlayerOptions o;
  o.looping = Looping::Clamp;
  auto p = rig.player(o);
  const uint32_t n = ref.view.joint_count();
  std::vector<Transform> pose(n), want(n);

  // Before the first block arrives: NotReady and the base pose (rest pose with constants).
  CHECK(p->sample(pose) == Status::NotReady);
  CHECK(same_bits(pose, p->held_pose()));
  CHECK(p->counters().misses == 1);
  CHECK(p->counters().startup_misses == 1);
  CHECK(rig.events.count(EventKind::Miss, Status::NotReady) == 1);

  REQUIRE(wait_ready(*p));
  REQUIRE(p->sample(pose) == Status::Ok);
  CHECK(rig.events.count(EventKind::Recovered, Status::Ok) == 1);
  const std::vector<Transform> good = pose;

  // Jump to a block that is not resident: the pose from before the jump is held, once per call, reported once.
  p->seek(3.0);
  CHECK(p->sample(pose) == Status::NotReady);
  CHECK(same_bits(pose, good));
  CHECK(p->sample(pose) == Status::NotReady);
  CHECK(same_bits(pose, good));
  CHECK(p->counters().misses == 3);
  CHECK(rig.events.count(EventKind::Miss, Status::NotReady) == 2);
  CHECK(rig.streamer.counters().misses == 3);

  REQUIRE(wait_ready(*p));
  REQUIRE(p->sample(pose) == Status::Ok);
  REQUIRE(ref.sampler.sample(p->time(), Looping::Clamp, Rounding::None, want) == animz::Status::Ok);
  CHECK(same_bits(pose, want));

  // Destroying a player whose block is still being read must not wait for the read or crash.
  p->seek(1.0);
  p.reset();
  source->set_plan({});
}

TEST_CASE("streaming: truncated files are refused at open with both sizes named") {
  const std::vector<std::byte>& bytes = small_file(true);
  Streamer streamer;
  REQUIRE(streamer.start() == Status::Ok);
  StreamError e;
  StreamClip* clip = nullptr;

  SUBCASE("shorter than the header") {
    std::vector<std::byte> cut(bytes.begin(), bytes.begin() + 10);
    CHECK(streamer.open_clip(memory_source(std::move(cut)), clip, &e) == Status::Truncated);
    CHECK(std::string(e.message).find("shorter than the header") != std::string::npos);
  }
  SUBCASE("metadata cut") {
    std::vector<std::byte> cut(bytes.begin(), bytes.begin() + 100);
    CHECK(streamer.open_clip(memory_source(std::move(cut)), clip, &e) == Status::Truncated);
    CHECK(std::string(e.message).find("metadata") != std::string::npos);
  }
  SUBCASE("blocks cut, streamed file") {
    std::vector<std::byte> cut(bytes.begin(), bytes.begin() + ptrdiff_t(bytes.size() / 2));
    TempFile file("stream_trunc", cut);
    std::unique_ptr<Source> s;
    REQUIRE(open_streamed_file(file.path, s) == Status::Ok);
    CHECK(streamer.open_clip(std::move(s), clip, &e) == Status::Truncated);
    MESSAGE(e.message);
    CHECK(std::string(e.message).find("cut off") != std::string::npos);
    CHECK(std::string(e.message).find(file.path) != std::string::npos);
  }
  SUBCASE("blocks cut, mapped file") {
    std::vector<std::byte> cut(bytes.begin(), bytes.end() - 1);
    TempFile file("stream_trunc_map", cut);
    std::unique_ptr<Source> s;
    REQUIRE(open_mapped_file(file.path, s) == Status::Ok);
    CHECK(streamer.open_clip(std::move(s), clip, &e) == Status::Truncated);
  }
  SUBCASE("not a clip, missing file") {
    std::vector<std::byte> junk(bytes.size(), std::byte{0x5a});
    CHECK(streamer.open_clip(memory_source(std::move(junk)), clip, &e) == Status::BadMagic);
    std::unique_ptr<Source> s;
    CHECK(open_streamed_file("no/such/file.animz", s, &e) == Status::IoError);
    CHECK(std::string(e.message).find("no/such/file.animz") != std::string::npos);
    CHECK(open_mapped_file("no/such/file.animz", s, &e) == Status::IoError);
  }
  CHECK(clip == nullptr);
}

TEST_CASE("streaming: checksum mismatches are errors in the metadata at open and in a block while playing") {
  const std::vector<std::byte>& bytes = small_file(true);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  Streamer streamer;
  REQUIRE(streamer.start() == Status::Ok);
  StreamError e;
  StreamClip* clip = nullptr;
  {
    std::vector<std::byte> bad = bytes;
    bad[view.metadata_size() - 1] ^= std::byte{1};
    CHECK(streamer.open_clip(memory_source(std::move(bad)), clip, &e) == Status::ChecksumMismatch);
  }
  // One bit flipped in block 5 (frames 80..95), in a file on disk.
  std::vector<std::byte> bad = bytes;
  const BlockRange r5 = view.block_range(5);
  bad[r5.offset + r5.size / 3] ^= std::byte{4};
  TempFile file("stream_checksum", bad);
  for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    Rig rig(make_source(kind, bad, file.path));
    PlayerOptions o;
    o.looping = Looping::Clamp;
    o.max_retries = 1;
    auto p = rig.player(o);
    std::vector<Transform> pose(view.joint_count());
    REQUIRE(wait_ready(*p));
    p->seek(85.0 / 120.0);
    Status s = Status::NotReady;
    REQUIRE(wait_for(*p, [&] { return (s = p->sample(pose)) != Status::NotReady; }));
    CHECK(s == Status::ChecksumMismatch);
    CHECK(same_bits(pose, p->held_pose()));
    CHECK(p->last_error().status == Status::ChecksumMismatch);
    MESSAGE(p->last_error().message);
    CHECK(std::string(p->last_error().message).find("block 5") != std::string::npos);
    CHECK(rig.events.count(EventKind::BlockFailed, Status::ChecksumMismatch) == 2);  // the read and one retry
    CHECK(rig.streamer.counters().failures == 2);
    // The blocks around it still play.
    p->seek(100.0 / 120.0);
    REQUIRE(wait_ready(*p));
    CHECK(p->sample(pose) == Status::Ok);
  }
}

TEST_CASE("streaming: injected read errors are reported, retried, and recovered from") {
  const std::vector<std::byte>& bytes = small_file(true);
  Reference ref(bytes);
  const BlockRange r10 = ref.view.block_range(10);  // frames 160..175: not in the first window (blocks 0..3)
  auto faulty = std::make_unique<FaultySource>(memory_source(std::span<const std::byte>(bytes)));
  FaultySource* source = faulty.get();
  Rig rig(std::move(faulty));
  std::vector<Transform> pose(ref.view.joint_count()), want(ref.view.joint_count());

  // Block 10 cannot be read at all: after the retries the player reports IoError and holds its pose.
  FaultPlan plan;
  plan.fail_begin = r10.offset;
  plan.fail_end = r10.offset + 1;
  source->set_plan(plan);
  PlayerOptions o;
  o.looping = Looping::Clamp;
  o.max_retries = 2;
  auto p = rig.player(o);
  REQUIRE(wait_ready(*p));
  CHECK(p->counters().failures == 0);
  p->seek(165.0 / 120.0);  // block 10
  Status s = Status::NotReady;
  REQUIRE(wait_for(*p, [&] { return (s = p->sample(pose)) != Status::NotReady; }));
  CHECK(s == Status::IoError);
  CHECK(std::string(p->last_error().message).find("injected read error") != std::string::npos);
  CHECK(rig.events.count(EventKind::BlockFailed, Status::IoError) == 3);
  CHECK(source->injected_failures() == 3);
  CHECK(p->counters().failures == 3);

  // The disk recovers; a seek retries and the pose is exact again.
  source->set_plan({});
  p->seek(165.0 / 120.0);
  REQUIRE(wait_ready(*p));
  REQUIRE(p->sample(pose) == Status::Ok);
  REQUIRE(ref.sampler.sample(p->time(), Looping::Clamp, Rounding::None, want) == animz::Status::Ok);
  CHECK(same_bits(pose, want));

  // A transient error (every 3rd read fails) is absorbed by the retries while playing through.
  FaultPlan flaky;
  flaky.fail_every = 3;
  source->set_plan(flaky);
  auto q = rig.player(o);
  CHECK(play_exact(*q, ref, 300, 1.0 / 60, [](int) { return 1.0f; }) == 0);
  CHECK(source->injected_failures() > 0);
  CHECK(q->counters().failures > 0);

  // A read error while opening is an error too.
  FaultPlan dead;
  dead.fail_next = 1;
  auto broken = std::make_unique<FaultySource>(memory_source(std::span<const std::byte>(bytes)), dead);
  StreamClip* clip = nullptr;
  StreamError e;
  CHECK(rig.streamer.open_clip(std::move(broken), clip, &e) == Status::IoError);
  CHECK(std::string(e.message).find("injected") != std::string::npos);
}

TEST_CASE("streaming: a file that shrinks while mapped or streamed gives Truncated, never SIGBUS") {
  const std::vector<std::byte>& bytes = small_file(true);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  for (Kind kind : {Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    TempFile file(kind == Kind::Mapped ? "stream_shrink_map" : "stream_shrink_file", bytes);
    Rig rig(make_source(kind, bytes, file.path));
    PlayerOptions o;
    o.looping = Looping::Clamp;
    o.max_retries = 0;
    auto p = rig.player(o);
    REQUIRE(wait_ready(*p));
    std::vector<Transform> pose(view.joint_count());
    REQUIRE(p->sample(pose) == Status::Ok);
    // Cut the file to its first 10 blocks under the mapping. Touching the mapping past the new end would raise
    // SIGBUS and kill this test.
    const uint64_t keep = view.block_range(10).offset;
    REQUIRE(::truncate(file.path.c_str(), off_t(keep)) == 0);
    p->seek(400.0 / 120.0);  // block 25
    Status s = Status::NotReady;
    REQUIRE(wait_for(*p, [&] { return (s = p->sample(pose)) != Status::NotReady; }));
    CHECK(s == Status::Truncated);
    MESSAGE(p->last_error().message);
    CHECK(std::string(p->last_error().message).find("now " + std::to_string(keep) + " bytes") != std::string::npos);
    // What is still in the file still plays.
    p->seek(50.0 / 120.0);
    REQUIRE(wait_ready(*p));
    CHECK(p->sample(pose) == Status::Ok);
  }
}

// The race itself. A writer thread cuts the file mid-page and writes its tail back, over and over, while looping
// players run through it at speed 30 with rings of 2 and a second source of the same kind reads random blocks
// (singly and in batches of 8) as fast as it can. Reading a mapped page the file no longer covers would raise
// SIGBUS and kill the test; every read must instead be Ok or Truncated, every pose that comes out Ok must be the
// in-memory pose bit for bit (a block read half-cut fails its checksum, it never plays), and once the writer
// stops every player plays exactly again. It runs ANIMZ_STREAM_RACE_SECONDS per source (default 1; the long run
// in docs/streaming.md is 30). The time only bounds the loop; nothing asserts how fast anything was.
TEST_CASE("streaming: a file cut and restored over and over under players never raises a signal") {
  const std::vector<std::byte>& bytes = small_file(false);
  const char* env = std::getenv("ANIMZ_STREAM_RACE_SECONDS");
  const double seconds = env ? std::max(0.1, std::atof(env)) : 1.0;
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  const uint64_t cut = bytes.size() * 45 / 100 | 1;  // mid-page, mid-block
  for (Kind kind : {Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    TempFile file(kind == Kind::Mapped ? "stream_race_map" : "stream_race_file", bytes);
    StreamerOptions so;
    so.max_reads_in_flight = 8;
    so.staging_buffers = 32;
    Rig rig(make_source(kind, bytes, file.path), so);
    std::unique_ptr<Source> hammer_source = make_source(kind, bytes, file.path);

    std::atomic<bool> stop{false};
    std::atomic<uint64_t> cycles{0};
    std::atomic<bool> writer_failed{false};
    std::thread writer([&] {  // no doctest assertion off the test's thread: a failed REQUIRE there would terminate
      const int fd = ::open(file.path.c_str(), O_WRONLY);
      while (fd >= 0 && !stop.load()) {
        writer_failed = writer_failed || ::ftruncate(fd, off_t(cut)) != 0;
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        const ssize_t n = ::pwrite(fd, bytes.data() + cut, bytes.size() - cut, off_t(cut));
        writer_failed = writer_failed || n != ssize_t(bytes.size() - cut);
        std::this_thread::sleep_for(std::chrono::microseconds(50));
        cycles.fetch_add(1);
      }
      writer_failed = writer_failed || fd < 0;
      if (fd >= 0) ::close(fd);
    });
    uint64_t hammer_ok = 0, hammer_truncated = 0, hammer_other = 0, batched = 0;
    std::thread hammer([&] {
      std::mt19937 rng(7);
      std::vector<std::byte> buffers(8 * 65536);
      StreamError e;
      while (!stop.load()) {
        ReadRange ranges[8];
        for (size_t i = 0; i < 8; ++i) {
          const BlockRange r = view.block_range(uint32_t(rng() % view.block_count()));
          ranges[i] = {r.offset, std::span(buffers).subspan(i * 65536, r.size)};
        }
        batched += hammer_source->read_many(ranges);
        for (const ReadRange& r : ranges) {
          const Status st = hammer_source->read(r.offset, r.out, e);
          (st == Status::Ok ? hammer_ok : st == Status::Truncated ? hammer_truncated : hammer_other)++;
        }
      }
    });

    std::vector<std::unique_ptr<Player>> players;
    std::vector<std::unique_ptr<Reference>> refs;
    for (int i = 0; i < 16; ++i) {
      PlayerOptions o;
      o.ring_blocks = 2;
      o.looping = Looping::Wrap;
      o.speed = i % 4 == 3 ? -30.0f : 30.0f;
      o.start_time = view.duration() * i / 16;
      players.push_back(rig.player(o));
      refs.push_back(std::make_unique<Reference>(bytes));
    }
    std::vector<Transform> got(view.joint_count()), want(view.joint_count());
    std::map<Status, uint64_t> statuses;
    uint64_t mismatches = 0, seeks = 0;
    std::mt19937 rng(11);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      for (size_t i = 0; i < players.size(); ++i) {
        Player& p = *players[i];
        p.update(1.0 / 60);
        const Status st = p.sample(got);
        ++statuses[st];
        if (st == Status::Ok) {
          REQUIRE(refs[i]->sampler.sample(p.time(), Looping::Wrap, Rounding::None, want) == animz::Status::Ok);
          mismatches += !same_bits(got, want);
        } else if (st != Status::NotReady) {
          p.seek(view.duration() * double(rng() % 1000) / 1000.0);  // a failed block stays failed until a seek
          ++seeks;
        }
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    stop.store(true);
    writer.join();
    hammer.join();

    std::string summary;
    for (const auto& [st, n] : statuses) summary += std::string(describe(st)) + " " + std::to_string(n) + ", ";
    MESSAGE(std::string(kind_name(kind)) << ": " << cycles.load() << " cut/restore cycles in " << seconds
                            << " s; poses: " << summary << mismatches << " wrong, " << seeks << " re-seeks; direct reads: "
                            << hammer_ok << " ok, " << hammer_truncated << " truncated, " << batched
                            << " batched; streamer failures " << rig.streamer.counters().failures);
    CHECK_FALSE(writer_failed.load());
    CHECK(cycles.load() > 0);
    CHECK(mismatches == 0);
    CHECK(hammer_other == 0);
    CHECK(hammer_ok > 0);
    CHECK(hammer_truncated > 0);  // the race was run: reads did meet the cut file
    for (const auto& [st, n] : statuses) {
      CAPTURE(describe(st));
      CHECK((st == Status::Ok || st == Status::NotReady || st == Status::Truncated ||
             st == Status::ChecksumMismatch));
    }
    // The file is whole again: every player plays exactly.
    for (size_t i = 0; i < players.size(); ++i) {
      players[i]->seek(view.duration() * double(i) / 16);
      REQUIRE(wait_ready(*players[i]));
      REQUIRE(players[i]->sample(got) == Status::Ok);
      REQUIRE(refs[i]->sampler.sample(players[i]->time(), Looping::Wrap, Rounding::None, want) == animz::Status::Ok);
      CHECK(same_bits(got, want));
    }
  }
}

// A clip with no animated sub-track (every track constant or at rest) has 0-byte blocks: every source plays it
// (under UBSan this was a null pointer passed to memcpy, in the memory and mapped sources).
TEST_CASE("streaming: a clip of 0-byte blocks plays from every source") {
  const std::string path =
      std::string(ANIMZ_SOURCE_DIR) + "/tests/regressions/ubsan-block-rates-null-memcpy-no-animated-tracks.animz";
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(c.size());
  std::memcpy(bytes.data(), c.data(), c.size());
  Reference ref(bytes);
  REQUIRE(ref.view.animated_count() == 0);
  REQUIRE(ref.view.block_count() > 0);
  for (uint32_t b = 0; b < ref.view.block_count(); ++b) REQUIRE(ref.view.block_range(b).size == 0);
  TempFile file("stream_empty_blocks", bytes);
  for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    Rig rig(make_source(kind, bytes, file.path));
    for (float speed : {1.0f, -1.0f}) {
      PlayerOptions o;
      o.speed = speed;
      auto p = rig.player(o);
      CHECK(play_exact(*p, ref, 20, 1.0 / 60, [&](int) { return speed; }) == 0);
      p->seek(ref.view.duration() / 2);
      REQUIRE(wait_ready(*p));
    }
    CHECK(rig.streamer.counters().failures == 0);
  }
  // Reads of 0 bytes, into no buffer at all.
  for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    std::unique_ptr<Source> s = make_source(kind, bytes, file.path);
    StreamError e;
    CHECK(s->read(0, {}, e) == Status::Ok);
    CHECK(s->read(bytes.size(), {}, e) == Status::Ok);
    CHECK(s->read(bytes.size() + 1, {}, e) == Status::Truncated);
  }
}

TEST_CASE("streaming: one memory budget for all rings, more players than it holds is OverBudget") {
  const std::vector<std::byte>& bytes = small_file(true);
  Streamer probe;
  REQUIRE(probe.start() == Status::Ok);
  StreamClip* probe_clip = nullptr;
  REQUIRE(probe.open_clip(memory_source(std::span<const std::byte>(bytes)), probe_clip) == Status::Ok);
  const uint64_t each = Streamer::player_bytes(*probe_clip, 4);
  CHECK(each > 0);

  const uint64_t small_each = Streamer::player_bytes(*probe_clip, 2);
  CHECK(small_each < each);
  StreamerOptions options;
  options.memory_budget = 3 * each + small_each;
  Rig rig(memory_source(std::span<const std::byte>(bytes)), options);
  const uint64_t base = rig.streamer.counters().resident_bytes;
  std::vector<std::unique_ptr<Player>> players;
  for (int i = 0; i < 3; ++i) players.push_back(rig.player({}));
  CHECK(rig.streamer.counters().ring_bytes == 3 * each);
  CHECK(rig.streamer.counters().players == 3);
  std::unique_ptr<Player> extra;
  StreamError e;
  CHECK(rig.streamer.create_player(*rig.clip, {}, extra, &e) == Status::OverBudget);
  CHECK(extra == nullptr);
  MESSAGE(e.message);
  CHECK(std::string(e.message).find("budget") != std::string::npos);
  // A smaller ring still fits.
  PlayerOptions small;
  small.ring_blocks = 2;
  CHECK(rig.streamer.create_player(*rig.clip, small, extra, &e) == Status::Ok);
  extra.reset();
  // Freeing one makes room for another; resident memory follows.
  players.pop_back();
  CHECK(rig.streamer.counters().ring_bytes == 2 * each);
  CHECK(rig.streamer.create_player(*rig.clip, {}, extra, &e) == Status::Ok);
  extra.reset();
  players.clear();
  CHECK(rig.streamer.counters().ring_bytes == 0);
  CHECK(rig.streamer.counters().resident_bytes <= base + 4 * rig.clip->max_block_size());
  // A clip in use cannot be closed; bad options are refused.
  players.push_back(rig.player({}));
  CHECK(rig.streamer.close_clip(rig.clip) == Status::BadArgument);
  PlayerOptions one;
  one.ring_blocks = 1;
  CHECK(rig.streamer.create_player(*rig.clip, one, extra) == Status::BadArgument);
  std::vector<Transform> wrong(3);
  CHECK(players[0]->sample(wrong) == Status::BadArgument);
  players.clear();
  CHECK(rig.streamer.close_clip(rig.clip) == Status::Ok);
}

TEST_CASE("streaming: many players share the streamer, each exact") {
  const std::vector<std::byte>& bytes = small_file(true);
  TempFile file("stream_many", bytes);
  Reference ref(bytes);
  StreamerOptions options;
  options.decode_threads = 2;
  options.max_reads_in_flight = 8;
  Rig rig(make_source(Kind::Streamed, bytes, file.path), options);
  std::vector<std::unique_ptr<Player>> players;
  std::vector<std::unique_ptr<Reference>> refs;  // one each: a ClipSampler keeps the blocks of its last poses
  for (int i = 0; i < 64; ++i) {
    PlayerOptions o;
    o.start_time = 0.07 * i;
    o.speed = i % 3 == 0 ? -1.0f : 1.0f + 0.25f * float(i % 4);
    players.push_back(rig.player(o));
    refs.push_back(std::make_unique<Reference>(bytes));
  }
  std::vector<Transform> got(ref.view.joint_count()), want(ref.view.joint_count());
  int mismatches = 0;
  for (int step = 0; step < 200; ++step)
    for (size_t i = 0; i < players.size(); ++i) {
      Player& p = *players[i];
      p.update(1.0 / 60);
      REQUIRE(wait_ready(p));
      REQUIRE(p.sample(got) == Status::Ok);
      REQUIRE(refs[i]->sampler.sample(p.time(), Looping::Wrap, Rounding::None, want) == animz::Status::Ok);
      mismatches += !same_bits(got, want);
    }
  CHECK(mismatches == 0);
  CHECK(rig.streamer.counters().failures == 0);
}

// ---------------------------------------------------------------------------------------------------------------
// The cinematic: 01_01 and 01_03 back to back, repeated, for 20 minutes on one skeleton; 120 Hz (144,000 frames),
// or 30 Hz (36,000 frames) in sanitizer builds. Compressed once and cached in the build directory.

namespace {

Clip make_cinematic(uint32_t step) {
  const Clip& a = bvh("01_01.bvh");
  const Clip& b = bvh("01_03.bvh");
  REQUIRE(a.skeleton.names == b.skeleton.names);
  REQUIRE(a.skeleton.parents == b.skeleton.parents);
  Clip c;
  c.name = "cinematic";
  c.skeleton = a.skeleton;
  c.joint_error = a.joint_error;
  c.sample_rate = a.sample_rate / float(step);
  const uint32_t target = uint32_t(std::lround(20.0 * 60.0 * c.sample_rate));
  const uint32_t n = a.joint_count();
  for (uint32_t k = 0; c.frame_count < target; ++k) {
    const Clip& s = k % 2 ? b : a;
    for (uint32_t f = 0; f < s.frame_count && c.frame_count < target; f += step, ++c.frame_count)
      c.samples.insert(c.samples.end(), s.samples.begin() + ptrdiff_t(size_t(f) * n),
                       s.samples.begin() + ptrdiff_t(size_t(f + 1) * n));
  }
  return c;
}

// The cached file if it opens and decodes, else a freshly compressed one.
std::vector<std::byte> cinematic_file(const std::string& path, uint32_t step) {
  if (std::filesystem::exists(path)) {
    std::vector<std::byte> bytes = read_file(path);
    ClipView v;
    ClipSampler s;
    std::vector<Transform> pose;
    if (ClipView::open(bytes, v) == animz::Status::Ok && v.frame_count() == uint32_t(std::lround(20 * 60 * 120.0 / step)) &&
        (v.flags() & format::kFlagPageAligned) && s.init(v) == animz::Status::Ok) {
      pose.resize(v.joint_count());
      bool ok = true;
      for (uint32_t b = 0; b < v.block_count() && ok; ++b)
        ok = s.sample(double(v.block_first_frame(b)) / v.sample_rate(), Looping::Clamp, Rounding::None, pose) == animz::Status::Ok;
      if (ok) return bytes;
    }
  }
  const Clip clip = make_cinematic(step);
  CompressSettings settings;
  settings.page_aligned = true;
  settings.threads = 0;
  CompressStats stats;
  std::vector<std::byte> bytes = compress(clip, settings, &stats);
  MESSAGE("compressed the cinematic (" << clip.frame_count << " frames at " << clip.sample_rate << " Hz) in "
                                       << stats.seconds << " s: " << bytes.size() << " bytes");
  write_file_atomic(path, bytes);
  return bytes;
}

}  // namespace

TEST_CASE("streaming: a 20-minute cinematic plays from a streamed file, exact at every frame, resident memory "
          "bounded by header + block index + ring") {
  const uint32_t step = kSanitized ? 4 : 1;
  // A cache kept in the temporary folder, not the working directory: run from a checkout, the 37 MB file was
  // once committed by mistake. It is checked before use and rewritten atomically, so runs may share it.
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("animz_streaming_cinematic_" + std::to_string(120 / step) + "hz.animz")).string();
  const std::vector<std::byte> bytes = cinematic_file(path, step);
  Reference ref(bytes);
  const ClipView& v = ref.view;
  REQUIRE(v.frame_count() == 20 * 60 * 120 / step);

  StreamerOptions options;
  options.max_reads_in_flight = 4;
  options.staging_buffers = 4;
  options.memory_budget = 1 << 20;
  Rig rig(make_source(Kind::Streamed, bytes, path), options);
  PlayerOptions o;
  o.looping = Looping::Clamp;
  o.ring_blocks = 4;
  o.update_interval = 1.0 / v.sample_rate();
  auto p = rig.player(o);

  // What may be resident: the clip's metadata (header, sections, block index) with the decoder state sized by it,
  // the ring and held pose, and the staging buffers of one block each (as many as reads in flight).
  const uint64_t bound = rig.clip->resident_bytes() + Streamer::player_bytes(*rig.clip, o.ring_blocks) +
                         uint64_t(options.staging_buffers) * rig.clip->max_block_size();
  MESSAGE("cinematic: " << v.frame_count() << " frames, " << v.block_count() << " blocks, file " << bytes.size()
                        << " bytes, metadata " << v.metadata_size() << " bytes; resident bound " << bound << " bytes");
  CHECK(bound * 20 < bytes.size());

  const uint32_t n = v.joint_count();
  std::vector<Transform> got(n), want(n);
  uint64_t mismatches = 0, over = 0, max_resident = 0;
  for (uint32_t f = 0; f < v.frame_count(); ++f) {
    // Even frames exactly, odd ones a quarter of the way to the next frame.
    const double t = (double(f) + (f % 2 ? 0.25 : 0.0)) / double(v.sample_rate());
    p->update(t - p->time());
    REQUIRE(wait_ready(*p));
    REQUIRE(p->sample(got) == Status::Ok);
    REQUIRE(ref.sampler.sample(p->time(), Looping::Clamp, Rounding::None, want) == animz::Status::Ok);
    mismatches += !same_bits(got, want);
    const uint64_t resident = rig.streamer.counters().resident_bytes;
    max_resident = std::max(max_resident, resident);
    over += resident > bound;
  }
  const StreamerCounters c = rig.streamer.counters();
  MESSAGE("cinematic: max resident " << max_resident << " bytes (peak " << c.peak_resident_bytes << "), bound "
                                     << bound << "; blocks read " << c.blocks_read << ", bytes read " << c.bytes_read
                                     << ", decode " << c.decode_ns / 1e6 << " ms");
  CHECK(mismatches == 0);
  CHECK(over == 0);
  CHECK(c.peak_resident_bytes <= bound);
  CHECK(c.failures == 0);
  CHECK(c.blocks_read >= v.block_count());
}

TEST_CASE("streaming: an additive clip (no skeleton, no rest pose) streams like any other, bit for bit") {
  const Clip clip = first_frames(bvh("01_01.bvh"), 600);
  std::vector<Transform> base(clip.joint_count());
  sample_local(clip, 0.0, Wrap::Clamp, base.data());  // relative to its own first frame
  CompressSettings s;
  s.embed_skeleton = false;  // an additive clip's default sub-tracks are the identity: no rest pose is needed
  s.additive_base = base;
  const std::vector<std::byte> bytes = compress(make_additive(clip, base, "01_01@0"), s);
  TempFile file("stream_additive", bytes);
  Reference ref(bytes);
  REQUIRE(ref.view.additive());
  REQUIRE_FALSE(ref.view.has_skeleton());
  for (Kind kind : {Kind::Memory, Kind::Streamed}) {
    CAPTURE(kind_name(kind));
    Rig rig(make_source(kind, bytes, file.path));
    PlayerOptions o;
    o.looping = Looping::Clamp;
    auto p = rig.player(o);
    CHECK(play_exact(*p, ref, int(ref.view.duration() * 60) + 10, 1.0 / 60, [](int) { return 1.0f; }) == 0);
    CHECK(rig.streamer.counters().failures == 0);
  }
}

namespace {

// Curves of 1 to 4 components at `frames` frames, and a default and a constant track (docs/scalar_tracks.md).
std::vector<ScalarTrack> curves(uint32_t frames) {
  std::vector<ScalarTrack> out;
  for (uint32_t n = 1; n <= 4; ++n) {
    ScalarTrack t{"curve" + std::to_string(n), n, n == 3 ? 0.01f : 0.001f, {}};
    for (uint32_t f = 0; f < frames; ++f)
      for (uint32_t c = 0; c < n; ++c) t.values.push_back(float(std::sin(0.05 * f * (c + 1)) * (c + 1) + 0.1 * c));
    out.push_back(t);
  }
  out.push_back({"zero", 1, 0.001f, std::vector<float>(frames, 0.0f)});
  out.push_back({"constant", 2, 0.001f, {}});
  for (uint32_t f = 0; f < frames; ++f) out.back().values.insert(out.back().values.end(), {0.25f, -3.0f});
  return out;
}

// Plays the clip in every source with the pose and the scalar tracks from one sample(), forward and back, looping
// and clamped, and checks both against ClipSampler and ScalarTracks::sample over the whole file, bit for bit.
// Returns the allocations the players' update and sample made (on this thread).
uint64_t play_scalars(const std::vector<std::byte>& bytes, const std::string& stem) {
  TempFile file(stem, bytes);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view) == animz::Status::Ok);
  ScalarTracks tracks;
  REQUIRE(tracks.init(view) == animz::Status::Ok);
  REQUIRE(tracks.track_count() > 0);
  uint64_t allocations = 0;
  for (Kind kind : {Kind::Memory, Kind::Mapped, Kind::Streamed})
    for (Looping looping : {Looping::Clamp, Looping::Wrap}) {
      CAPTURE(kind_name(kind));
      CAPTURE(int(looping));
      Rig rig(make_source(kind, bytes, file.path));
      CHECK(rig.clip->scalar_tracks().value_count() == tracks.value_count());
      PlayerOptions o;
      o.looping = looping;
      o.ring_blocks = 3;
      auto p = rig.player(o);
      std::vector<Transform> got(view.joint_count()), want(view.joint_count());
      std::vector<float> values(tracks.value_count()), expected(tracks.value_count());
      std::vector<float> wrong(tracks.value_count() + 1);
      CHECK(p->sample(got, wrong) == Status::BadArgument);
      int mismatches = 0, steps = 0;
      const int count = int(view.duration() * 60) + 30;
      for (int k = 0; k < count; ++k) {
        const float speed = k < count / 2 ? 1.0f + 0.5f * float(k % 3) : -0.75f;  // faster, then backwards
        uint64_t before = t_allocations;
        p->set_speed(speed);
        p->update(1.0 / 60);
        allocations += t_allocations - before;
        REQUIRE(wait_ready(*p));
        before = t_allocations;
        const Status st = p->sample(got, values);
        allocations += t_allocations - before;
        REQUIRE(st == Status::Ok);
        REQUIRE(sampler.sample(p->time(), p->looping(), p->rounding(), want) == animz::Status::Ok);
        REQUIRE(tracks.sample(p->time(), p->looping(), p->rounding(), expected) == animz::Status::Ok);
        mismatches += !same_bits(got, want) ||
                      std::memcmp(values.data(), expected.data(), values.size() * sizeof(float)) != 0;
        ++steps;
      }
      CHECK(mismatches == 0);
      CHECK(steps == count);
      CHECK(std::memcmp(p->held_scalars().data(), values.data(), values.size() * sizeof(float)) == 0);
      CHECK(rig.streamer.counters().failures == 0);
    }
  return allocations;
}

}  // namespace

TEST_CASE("streaming: scalar tracks play through the player bit for bit with ScalarTracks::sample, no allocation") {
  // Beside a skeleton: 01_01's first 600 frames (38 blocks) with 6 scalar tracks of 1 to 4 components.
  Clip clip = first_frames(bvh("01_01.bvh"), 600);
  clip.scalars = curves(clip.frame_count);
  CHECK(play_scalars(compress(clip), "stream_scalars") == 0);
  // Scalar tracks only (no joint), generated: 200 frames.
  Clip only;
  only.name = "curves";
  only.sample_rate = 30.0f;
  only.frame_count = 200;
  only.scalars = curves(only.frame_count);
  const std::vector<std::byte> bytes = compress(only);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  CHECK(view.joint_count() == 0);
  CHECK(play_scalars(bytes, "stream_scalars_only") == 0);
  // The count can fail: an allocation on this thread is seen.
  const uint64_t before = t_allocations;
  auto probe = std::make_unique<std::vector<float>>(8);
  CHECK(t_allocations > before);
}

TEST_CASE("streaming: a player's scalar values before the first block, and after a block fails for good, are held") {
  Clip clip = first_frames(bvh("01_01.bvh"), 600);
  clip.scalars = curves(clip.frame_count);
  const std::vector<std::byte> bytes = compress(clip);
  FaultPlan plan;
  plan.fail_every = 1;  // no block ever arrives
  auto faulty = std::make_unique<FaultySource>(memory_source(std::span<const std::byte>(bytes)));
  FaultySource* f = faulty.get();
  Rig rig(std::move(faulty));
  f->set_plan(plan);
  PlayerOptions o;
  o.max_retries = 0;
  auto p = rig.player(o);
  std::vector<Transform> pose(clip.joint_count());
  std::vector<float> values(rig.clip->scalar_tracks().value_count(), 7.0f);
  REQUIRE(wait_for(*p, [&] { return p->counters().failures > 0; }));
  CHECK(p->sample(pose, values) == Status::IoError);
  for (float v : values) CHECK(v == 0.0f);  // the tracks' default until a good sample
  CHECK(p->sample(pose) == Status::IoError);  // the pose alone still works as before
}

TEST_CASE("streaming: resident blocks whose scalar part is corrupt give Corrupt, not NotReady for ever") {
  // Found by fuzz_streaming (tests/regressions/hang-player-scalars-corrupt-block-scalar-part.animz): block 0's
  // scalar-part offset (record 7) at the block's end passes ScalarTracks::init, its transforms decode, and
  // Player::sample(pose, scalars) returned NotReady on every call although nothing was left to arrive.
  Clip clip = first_frames(bvh("01_01.bvh"), 64);
  clip.scalars = curves(clip.frame_count);
  std::vector<std::byte> bytes = compress(clip);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  REQUIRE(view.block_count() > 1);
  const std::span<const std::byte> record = view.scalar_record();
  const size_t at = size_t(record.data() - bytes.data()) + record.size() - 4u * view.block_count();
  const uint32_t end = view.block_range(0).size;
  std::memcpy(bytes.data() + at, &end, 4);
  const uint32_t sum = metadata_checksum(bytes.data(), view.metadata_size());
  std::memcpy(bytes.data() + format::v2::kMetadataChecksumOffset, &sum, 4);
  REQUIRE(ClipView::open(bytes, view) == animz::Status::Ok);
  ScalarTracks tracks;
  REQUIRE(tracks.init(view) == animz::Status::Ok);
  std::vector<float> values(tracks.value_count(), 7.0f), expected(tracks.value_count());
  REQUIRE(tracks.sample(0.0, Looping::Clamp, Rounding::None, expected) == animz::Status::Corrupt);

  Rig rig(memory_source(std::span<const std::byte>(bytes)));
  PlayerOptions o;
  o.looping = Looping::Clamp;
  auto p = rig.player(o);
  REQUIRE(wait_ready(*p));
  std::vector<Transform> pose(view.joint_count());
  CHECK(p->sample(pose) == Status::Ok);  // the transforms are whole
  CHECK(p->sample(pose, values) == Status::Corrupt);
  for (float v : values) CHECK(v == 0.0f);  // held: the tracks' default
  // Block 1's scalar part is whole.
  const double t = double(view.block_frames() + 1) / view.sample_rate();
  p->seek(t);
  REQUIRE(wait_ready(*p));
  CHECK(p->sample(pose, values) == Status::Ok);
  REQUIRE(tracks.sample(t, Looping::Clamp, Rounding::None, expected) == animz::Status::Ok);
  CHECK(std::memcmp(values.data(), expected.data(), values.size() * sizeof(float)) == 0);
}

TEST_CASE("streaming::Status: every runtime status passes through unchanged, plus three of its own") {
  for (uint8_t i = 0; i < kStatusCount; ++i) {
    const animz::Status r = animz::Status(i);
    CHECK(uint8_t(from_runtime(r)) == i);
    CHECK(std::string(describe(from_runtime(r))) == animz::describe(r));
  }
  std::set<std::string> own;
  for (Status s : {Status::NotReady, Status::IoError, Status::OverBudget}) {
    CHECK(uint8_t(s) >= kStatusCount);
    own.insert(describe(s));
  }
  CHECK(own.size() == 3);
  CHECK(own.count("unknown status") == 0);
  CHECK(std::string(describe(Status(200))) == "unknown status");
}

}  // namespace animz::streaming
