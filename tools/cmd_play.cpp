// animz play: plays an .animz file in real time through animz::streaming, as a game would, and prints the
// streamer's counters every second: blocks and bytes read, decode time, misses (poses held because a block was
// late), failures, and resident memory. The poses themselves are computed and discarded.
#include <animz/compression/clip.h>
#include <animz/compression/file_io.h>
#include <animz/streaming/player.h>
#include <animz/streaming/source.h>
#include <animz/streaming/streamer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"

namespace animz::cli {

using namespace animz::offline;

namespace {

std::string bytes_text(double b) {
  char buf[32];
  if (b >= 1e6)
    std::snprintf(buf, sizeof buf, "%.2f MB", b / 1e6);
  else if (b >= 1e3)
    std::snprintf(buf, sizeof buf, "%.1f KB", b / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  return buf;
}

// Options: the command line.
struct Options {
  std::vector<std::string> files;
  bool stream = false, mmap = false, loop = false;
  float speed = 1.0f;
  double seconds = 0.0, rate = 60.0, start = 0.0;
  uint32_t players = 1, ring = 4, threads = 1;
};

void add_options(Parser& p, Options& o) {
  p.positional("FILE", "the .animz file", &o.files, 1);
  p.flag("--stream", "read blocks with pread on the I/O thread (resident: metadata + rings)", &o.stream);
  p.flag("--mmap", "memory-map the file", &o.mmap);
  p.number("--speed", "S", "a number", "playback speed, negative plays backwards (default 1)", &o.speed);
  p.number("--seconds", "N", "a number of seconds", "how long to play (default: once through the clip)", &o.seconds,
           Positive);
  p.flag("--loop", "wrap around the clip's ends (default: stop at the end)", &o.loop);
  p.number("--start", "T", "a time in seconds", "clip time to start at (default 0, or the end when S < 0)", &o.start,
           NonNegative);
  p.number("--players", "P", "a whole number",
           "players over the same clip, starts spread over it (default 1, at most 16384)", &o.players, Positive);
  p.number("--ring", "N", "a whole number", "decoded blocks per player (2 to 32, default 4)", &o.ring, Positive);
  p.number("--rate", "HZ", "a rate in Hz", "updates per second (1 to 1000, default 60)", &o.rate, Positive);
  p.number("--threads", "T", "a whole number", "decode worker threads (default 1, at most 64)", &o.threads, Positive);
}

// The limits the parser does not know; throws UsageError. Past these nothing plays in real time (the streaming
// bench sustains about 8,000 players on 2 cores), and 100,000 players or threads only exhaust memory.
void check(const Options& o) {
  if (o.files.size() != 1) throw UsageError("expected one FILE, got " + std::to_string(o.files.size()));
  auto bound = [](const char* option, double value, double low, double high) {
    if (value >= low && value <= high) return;
    std::ostringstream m;
    m << option << " " << value << " is outside " << low << " to " << high;
    throw UsageError(m.str());
  };
  bound("--players", o.players, 1, 16384);
  bound("--threads", o.threads, 1, 64);
  bound("--ring", o.ring, 2, 32);
  bound("--rate", o.rate, 1, 1000);
  if (o.stream && o.mmap) throw UsageError("--stream and --mmap exclude each other");
}

// Plan: the source, the streamer, the clip and the players, or throws Error with the streamer's message.
struct Session {
  streaming::Streamer streamer;
  streaming::StreamClip* clip = nullptr;
  std::vector<std::unique_ptr<streaming::Player>> players;
  std::string kind;  // the source's
  double seconds = 0.0, duration = 0.0;
};

void open(const Options& o, Session& session) {
  using Status = streaming::Status;  // every status here comes from the streamer
  const std::string& path = o.files[0];
  streaming::StreamError error;
  auto ok = [&](Status s) {
    if (s != Status::Ok) throw Error(error.message);
  };
  std::unique_ptr<streaming::Source> source;
  if (o.stream)
    ok(streaming::open_streamed_file(path, source, &error));
  else if (o.mmap)
    ok(streaming::open_mapped_file(path, source, &error));
  else
    source = streaming::memory_source(read_animz_file(path));  // header first, as info and verify read it
  session.kind = source->kind();
  streaming::StreamerOptions options;
  options.decode_threads = o.threads;
  options.memory_budget = uint64_t(4) << 30;
  ok(session.streamer.start(options, &error));
  ok(session.streamer.open_clip(std::move(source), session.clip, &error));
  const double duration = double(session.clip->view().duration());
  session.duration = duration;
  session.seconds = o.seconds > 0.0 ? o.seconds
                    : o.speed != 0.0f ? std::max(duration / std::fabs(double(o.speed)), 1.0)
                                      : 10.0;
  const double start = o.speed < 0.0f && o.start == 0.0 ? duration : o.start;
  for (uint32_t i = 0; i < o.players; ++i) {
    streaming::PlayerOptions po;
    po.ring_blocks = o.ring;
    po.speed = o.speed;
    po.looping = o.loop ? Looping::Wrap : Looping::Clamp;
    po.update_interval = 1.0 / o.rate;
    po.start_time = std::fmod(start + duration * double(i) / double(o.players), std::max(duration, 1e-9));
    std::unique_ptr<streaming::Player> pl;
    ok(session.streamer.create_player(*session.clip, po, pl, &error));
    session.players.push_back(std::move(pl));
  }
}

// Run: real-time updates at o.rate for session.seconds, a line of counters every second. Returns the worst
// sample status (NotReady aside: a held pose is a miss, counted, not an error).
streaming::Status run(const Options& o, Session& session) {
  using Status = streaming::Status;
  const ClipView& v = session.clip->view();
  std::printf("%s: %u joints, %u frames at %g Hz (%.2f s), %u blocks, %s; source %s; %u player(s), ring %u, "
              "speed %g, %s, %g Hz updates for %.1f s\n",
              o.files[0].c_str(), v.joint_count(), v.frame_count(), double(v.sample_rate()), session.duration,
              v.block_count(), bytes_text(double(v.file_size())).c_str(), session.kind.c_str(), o.players, o.ring,
              double(o.speed), o.loop ? "looping" : "clamped", o.rate, session.seconds);
  std::printf("%6s %10s %8s %10s %10s %12s %8s %8s %11s\n", "wall", "clip t", "blocks", "read", "decode",
              "latency", "misses", "failed", "resident");

  std::vector<Transform> pose(v.joint_count());
  using Clock = std::chrono::steady_clock;
  const auto begin = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate));
  auto next = begin, last = begin;
  double next_report = 1.0;
  streaming::StreamerCounters prev = session.streamer.counters();
  auto report = [&](double wall) {
    const streaming::StreamerCounters c = session.streamer.counters();
    const uint64_t decoded = c.blocks_decoded - prev.blocks_decoded;
    char latency[48];
    if (decoded)
      std::snprintf(latency, sizeof latency, "%.2f ms", double(c.latency_sum_ns - prev.latency_sum_ns) / 1e6 / double(decoded));
    else
      std::snprintf(latency, sizeof latency, "-");
    std::printf("%5.1fs %9.3fs %8llu %10s %8.2fms %12s %8llu %8llu %11s\n", wall, session.players[0]->time(),
                (unsigned long long)(c.blocks_read - prev.blocks_read),
                bytes_text(double(c.bytes_read - prev.bytes_read)).c_str(), double(c.decode_ns - prev.decode_ns) / 1e6,
                latency, (unsigned long long)(c.misses - prev.misses), (unsigned long long)(c.failures - prev.failures),
                bytes_text(double(c.resident_bytes)).c_str());
    std::fflush(stdout);
    prev = c;
  };
  Status worst = Status::Ok;
  for (;;) {
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - begin).count();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    for (auto& pl : session.players) {
      pl->update(dt);
      const Status r = pl->sample(pose);
      if (r != Status::Ok && r != Status::NotReady) worst = r;
    }
    if (wall >= next_report) {
      report(wall);
      next_report += 1.0;
    }
    if (wall >= session.seconds) break;
    next += period;
    if (next < Clock::now()) next = Clock::now();
  }
  return worst;
}

// Report: the totals and the first player's error, if any; the exit code.
int report(Session& session, streaming::Status worst) {
  const streaming::StreamerCounters c = session.streamer.counters();
  uint64_t startup = 0;
  for (auto& pl : session.players) startup += pl->counters().startup_misses;
  std::printf("total: %llu blocks read (%s), decode %.2f ms, latency mean %.2f ms max %.2f ms, %llu misses (%llu before "
              "the first pose), %llu failures, peak resident %s\n",
              (unsigned long long)c.blocks_read, bytes_text(double(c.bytes_read)).c_str(), double(c.decode_ns) / 1e6,
              c.blocks_decoded ? double(c.latency_sum_ns) / 1e6 / double(c.blocks_decoded) : 0.0,
              double(c.latency_max_ns) / 1e6, (unsigned long long)c.misses, (unsigned long long)startup,
              (unsigned long long)c.failures, bytes_text(double(c.peak_resident_bytes)).c_str());
  for (auto& pl : session.players)
    if (pl->last_error()) {
      std::cerr << "animz play: " << pl->last_error().message << "\n";
      break;
    }
  session.players.clear();
  return worst == streaming::Status::Ok && c.failures == 0 ? kExitOk : kExitFailure;
}

}  // namespace

int cmd_play(std::span<const std::string> args) {
  Parser p("play", "FILE [--stream | --mmap] [--speed S] [--seconds N] [options]",
           "Plays FILE in real time with animz::streaming and prints the streamer's counters every second: blocks\n"
           "and bytes read, decode time, request-to-decoded latency, misses (poses held because their block was\n"
           "late: the player keeps its last good pose and never waits), failures and resident memory.\n"
           "By default the file is read into memory first; --stream reads blocks with pread on the streamer's I/O\n"
           "thread, --mmap maps the file. Exits 1 if a block fails (truncated, checksum, read error).");
  Options o;
  add_options(p, o);
  if (auto code = p.parse(args)) return *code;
  try {
    check(o);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  }
  Session session;
  try {
    open(o, session);
  } catch (const Error& e) {
    std::cerr << "animz play: " << e.what() << "\n";
    return kExitFailure;
  }
  const streaming::Status worst = run(o, session);
  return report(session, worst);
}

}  // namespace animz::cli
