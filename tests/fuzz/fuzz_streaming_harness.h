// One fuzz input played through animz::streaming from each of its three real sources (memory, a memory-mapped
// file, pread), with players forwards and backwards, clamped and looping, at speeds that skip blocks, with rings
// of 2 and 4, and seeks to awkward times. Shared by the libFuzzer target (fuzz_streaming.cpp) and
// regression_test.
//
// Besides "no crash, no sanitizer report, no hang", it checks what the streaming layer promises for any input:
// the three sources agree on whether the clip opens, a file ClipSampler opens also opens as a stream (unless it
// has bytes past its header's file size), every pose a player gives as Ok is ClipSampler's pose at the player's
// time bit for bit, and a pose fails only where ClipSampler fails too (the file is whole, so only the data can
// make a block fail); for a clip with scalar tracks, Player::sample(pose, scalars) gives ScalarTracks::sample's
// values bit for bit when Ok and its held values otherwise, a clip ScalarTracks refuses does not open as a stream,
// and default and constant tracks keep their values (fuzz_scalars.h). run_streaming() returns the
// first broken promise (nullptr when none); the fuzz target aborts on it.
//
// As in fuzz_harness.h, an input that does not open gets its metadata checksum recomputed, so mutations reach
// the parsers behind it.
#pragma once

#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/streaming/player.h>
#include <animz/streaming/source.h>
#include <animz/streaming/streamer.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fuzz_scalars.h"
#include "reseal.h"

namespace animz::fuzz {

struct StreamOutcome {
  using Status = streaming::Status;
  Status open[3] = {Status::Ok, Status::Ok, Status::Ok};  // memory, mmap, file (open_clip)
  uint32_t poses_ok = 0, poses_failed = 0;
  const char* violation = nullptr;
};

// Work limits per input (inputs are a few KiB anyway).
inline constexpr uint32_t kMaxStreamBlocks = 1024;
inline constexpr uint32_t kMaxStreamJoints = 1024;
// A player that is not ready after this long has hung (normally microseconds; sanitizers and a loaded machine
// make it milliseconds).
inline constexpr double kReadyGuardSeconds = 20.0;

namespace detail {

inline streaming::Streamer& fuzz_streamer() {
  static streaming::Streamer streamer;
  if (!streamer.running()) {
    streaming::StreamerOptions o;
    o.max_reads_in_flight = 4;
    o.staging_buffers = 8;
    o.queue_capacity = 256;
    o.memory_budget = uint64_t(256) << 20;
    (void)streamer.start(o);
  }
  return streamer;
}

inline bool write_all(const std::string& path, std::span<const std::byte> bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

// Polls until the player's pose is no longer NotReady; NotReady only if the guard ran out. With scalars (the
// clip's value_count() floats), through Player::sample(pose, scalars), else sample(pose).
inline streaming::Status settle(streaming::Player& p, std::span<Transform> pose, std::span<float> scalars,
                                bool with_scalars) {
  auto sample = [&] { return with_scalars ? p.sample(pose, scalars) : p.sample(pose); };
  streaming::Status s = sample();
  const auto start = std::chrono::steady_clock::now();
  while (s == streaming::Status::NotReady) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(kReadyGuardSeconds)) break;
    std::this_thread::yield();
    p.update(0.0);
    s = sample();
  }
  return s;
}

// What Player::sample may return once settled: Ok or why a block failed (BadArgument is checked apart).
inline bool settled_status(streaming::Status s) {
  using S = streaming::Status;
  return s == S::Ok || s == S::IoError || s == S::Truncated || s == S::ChecksumMismatch || s == S::Corrupt ||
         s == S::BadArgument || s == S::NotReady;
}

// One player: a few updates, a seek, a few more; each pose checked against the reference, and with_scalars (a clip
// with scalar tracks) each Player::sample(pose, scalars) against ScalarTracks::sample at the same time.
inline const char* play_one(streaming::StreamClip& clip, const streaming::PlayerOptions& o, ClipSampler& ref,
                            const ScalarTracks& ref_scalars, bool with_scalars, double seek_to, StreamOutcome& out) {
  std::unique_ptr<streaming::Player> p;
  if (fuzz_streamer().create_player(clip, o, p) != streaming::Status::Ok) return "create_player fails on an open clip";
  const uint32_t joints = clip.view().joint_count(), values = ref_scalars.value_count();
  if (clip.scalar_tracks().value_count() != values) return "the stream and ScalarTracks disagree on the scalar values";
  std::vector<Transform> pose(joints), want(joints);
  std::vector<float> scalars(values), want_scalars(values);
  ScalarConstants constants(ref_scalars);
  for (int step = 0; step < 12; ++step) {
    if (step == 4) p->seek(seek_to);
    if (step == 8) p->seek(clip.view().duration() * 0.5);
    p->update(1.0 / 60);
    const streaming::Status s = settle(*p, pose, scalars, with_scalars);
    if (!settled_status(s)) return "Player::sample returns an impossible status";
    if (s == streaming::Status::NotReady) return "a player never got its pose (hang)";
    const Status r = ref.sample(p->time(), o.looping, o.rounding, want);
    // Scalars: Ok only with the reference's values; else the held ones (which start at 0).
    const Status rs = with_scalars ? ref_scalars.sample(p->time(), o.looping, o.rounding, want_scalars) : Status::Ok;
    if (with_scalars && !same_bits(scalars, p->held_scalars())) return "Player::sample's scalars are not the held ones";
    if (s == streaming::Status::Ok) {
      ++out.poses_ok;
      if (r != Status::Ok) return "a streamed pose is Ok where ClipSampler fails";
      if (!pose.empty() && std::memcmp(pose.data(), want.data(), pose.size() * sizeof(Transform)) != 0)
        return "a streamed pose differs from ClipSampler's";
      if (rs != Status::Ok) return "streamed scalars are Ok where ScalarTracks fails";
      if (!same_bits(scalars, want_scalars)) return "streamed scalars differ from ScalarTracks'";
      if (with_scalars)
        if (const char* v = constants.check(scalars)) return v;
    } else {
      ++out.poses_failed;
      if (s == streaming::Status::BadArgument) return "sample refuses a valid call";
      if (r == Status::Ok && rs == Status::Ok) return "a streamed pose fails where ClipSampler decodes it";
      p->seek(double(step) / 7.0);  // a failed block stays failed until a seek
    }
  }
  return nullptr;
}

inline StreamOutcome run_streaming_once(std::span<const std::byte> bytes, const std::string& scratch) {
  StreamOutcome out;
  ClipView view;
  const Status ref_open = ClipView::open(bytes, view);
  ClipSampler ref;
  ScalarTracks ref_scalars;  // over the whole file, as the stream reads it
  std::vector<Transform> rest;
  bool have_ref = false, scalars_refused = false;
  if (ref_open == Status::Ok) {
    scalars_refused = ref_scalars.init(view) != Status::Ok;
    Status init = ref.init(view);
    if (init == Status::NoRestPose) {  // no skeleton section: the engine brings the rest pose
      rest.assign(view.joint_count(), Transform{});
      init = ref.init(view, {}, rest);
    }
    have_ref = init == Status::Ok && !scalars_refused;
  }
  if (!write_all(scratch, bytes)) return out;  // no scratch file: nothing to compare the file sources with

  streaming::Streamer& streamer = fuzz_streamer();
  if (!streamer.running()) {
    out.violation = "the streamer does not start";
    return out;
  }
  for (int kind = 0; kind < 3; ++kind) {
    std::unique_ptr<streaming::Source> source;
    streaming::Status s = streaming::Status::Ok;
    if (kind == 0)
      source = streaming::memory_source(std::vector<std::byte>(bytes.begin(), bytes.end()));
    else
      s = kind == 1 ? streaming::open_mapped_file(scratch, source) : streaming::open_streamed_file(scratch, source);
    if (s != streaming::Status::Ok) {
      out.violation = "a file source cannot open the scratch file";
      return out;
    }
    streaming::StreamClip* clip = nullptr;
    out.open[kind] = streamer.open_clip(std::move(source), clip);
    if (out.open[kind] != out.open[0]) {
      out.violation = "the sources disagree on whether the clip opens";
      return out;
    }
    // The streamer also refuses bytes past the header's file size, which ClipView leaves alone.
    if (have_ref && bytes.size() == view.file_size() && out.open[kind] != streaming::Status::Ok) {
      out.violation = "a clip ClipView opens does not open as a stream";
      return out;
    }
    // ScalarTracks::init is part of opening a stream.
    if (scalars_refused && out.open[kind] == streaming::Status::Ok) {
      out.violation = "a clip whose scalar tracks ScalarTracks refuses opens as a stream";
      (void)streamer.close_clip(clip);
      return out;
    }
    if (out.open[kind] != streaming::Status::Ok) continue;
    const ClipView& v = clip->view();
    if (have_ref && v.block_count() <= kMaxStreamBlocks && v.joint_count() <= kMaxStreamJoints) {
      double seek_to = -0.25;
      if (bytes.size() >= 8) std::memcpy(&seek_to, bytes.data() + bytes.size() - 8, 8);  // any double, NaN too
      // Start times must be finite (create_player refuses others); a clip may open with an infinite duration
      // (a denormal sample rate), which still plays from 0.
      const double d = std::isfinite(v.duration()) ? v.duration() : 0.0;
      struct Plan {
        Looping looping;
        float speed;
        uint32_t ring;
        double start, seek;
      } plans[] = {
          {Looping::Clamp, 1.0f, 4, 0.0, seek_to},
          {Looping::Wrap, -2.5f, 2, d * 0.3, d},
          {Looping::Wrap, 40.0f, 4, d, std::numeric_limits<double>::quiet_NaN()},
          {Looping::Clamp, -1.0f, 2, d, 1e300},
      };
      const bool has_scalars = ref_scalars.track_count() > 0;
      for (const Plan& plan : plans) {
        streaming::PlayerOptions o;
        o.looping = plan.looping;
        o.speed = plan.speed;
        o.ring_blocks = plan.ring;
        o.start_time = plan.start;
        o.rest_pose = rest;
        // Scalars on every other plan, so both Player::sample overloads play every clip with scalar tracks.
        const bool with_scalars = has_scalars && (&plan - plans) % 2 == 0;
        if ((out.violation = play_one(*clip, o, ref, ref_scalars, with_scalars, plan.seek, out))) break;
      }
    }
    if (streamer.close_clip(clip) != streaming::Status::Ok && !out.violation) out.violation = "close_clip fails";
    if (out.violation) return out;
  }
  std::remove(scratch.c_str());
  return out;
}

}  // namespace detail

// The input as it is, or, when ClipView does not open it and it has a header, with its metadata checksum
// recomputed. scratch: a file path this process may write (the mmap and pread sources read it).
inline StreamOutcome run_streaming(std::span<const std::byte> bytes, const std::string& scratch) {
  ClipView view;
  std::vector<std::byte> sealed;
  if (ClipView::open(bytes, view) == Status::Ok || !reseal(bytes, sealed)) return detail::run_streaming_once(bytes, scratch);
  return detail::run_streaming_once(sealed, scratch);
}

}  // namespace animz::fuzz
