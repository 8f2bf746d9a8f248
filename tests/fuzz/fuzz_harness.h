// One fuzz input through the whole runtime: ClipView::open, every accessor, every block through every decoder
// path (each instruction set, checksums on and off, whole blocks and single frames), then ClipSampler playback
// and seeks, and the clip's scalar tracks (ScalarTracks, fuzz_scalars.h) at the same times. Shared by the libFuzzer target (fuzz_clip_view.cpp) and the regression test (regression_test.cpp).
//
// Besides "no crash, no sanitizer report", it checks what the runtime promises for any input: the decoders of
// every instruction set agree bit for bit and report the same status, decode_frames agrees with decode_block,
// checksums only ever add a ChecksumMismatch, and seek and sample_joint give the pose sample gives. run()
// returns the first broken promise (nullptr when none); the fuzz target aborts on it.
//
// A mutated file almost always fails its metadata checksum, which would stop the fuzzer at the door; so each
// input also runs "resealed", with the metadata checksum recomputed (checksum.h), and blocks are decoded with
// block checksums off as well as on.
#pragma once

#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/inspect.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

#include "fuzz_scalars.h"
#include "reseal.h"

namespace animz::fuzz {

struct Outcome {
  Status open = Status::Ok;
  uint32_t blocks_ok = 0, blocks_failed = 0;    // with block checksums off
  uint32_t samples_ok = 0, samples_failed = 0;  // ClipSampler::sample calls
  uint32_t scalars_ok = 0, scalars_failed = 0;  // ScalarTracks::sample calls (time, looping, rounding)
  const char* violation = nullptr;              // a broken promise, or nullptr
};

// Work limits per input, to keep each run fast (inputs are a few KiB anyway).
inline constexpr uint32_t kMaxBlocks = 1024;
inline constexpr uint32_t kMaxJoints = 4096;

namespace detail {

inline bool same_values(std::span<const inspect::AnimatedTrack> tracks, const BlockBuffer& a, const BlockBuffer& b,
                        uint32_t first, uint32_t end) {
  if (end <= first) return true;
  for (uint32_t i = 0; i < tracks.size(); ++i) {
    const uint32_t comps = tracks[i].sub_track == format::kRotation ? 4u : 3u;
    for (uint32_t c = 0; c < comps; ++c)
      for (uint32_t f = first; f < end; ++f) {
        const float x = inspect::value(a, i, c, f), y = inspect::value(b, i, c, f);
        if (std::memcmp(&x, &y, 4) != 0) return false;
      }
  }
  return true;
}

inline std::vector<Isa> isas() {
  std::vector<Isa> out{Isa::Scalar};
  const Isa best = best_isa();
  if (best == Isa::Sse2 || best == Isa::Avx2) out.push_back(Isa::Sse2);
  if (best == Isa::Avx2) out.push_back(Isa::Avx2);
  return out;
}

// Blocks through every decoder. Returns a broken promise or nullptr.
inline const char* decode_blocks(const ClipView& view, std::span<const inspect::AnimatedTrack> tracks, Outcome& out) {
  const std::vector<Isa> isas = detail::isas();
  std::vector<Decoder> fast(isas.size());  // checksums off, one per instruction set
  Decoder checked;
  for (size_t i = 0; i < isas.size(); ++i)
    if (fast[i].init(view, {false, isas[i]}) != Status::Ok) return "Decoder::init failed on an open view";
  if (checked.init(view, {true, Isa::Auto}) != Status::Ok) return "Decoder::init failed on an open view";
  BlockBuffer reference, other, frames;
  reference.reserve(view);
  other.reserve(view);
  frames.reserve(view);
  std::vector<uint8_t> rates(view.animated_count());
  for (uint32_t b = 0; b < view.block_count() && b < kMaxBlocks; ++b) {
    const std::span<const std::byte> block = view.block_bytes(b);
    const Status s = fast[0].decode_block(b, block, reference);
    for (size_t i = 1; i < isas.size(); ++i) {
      if (fast[i].decode_block(b, block, other) != s) return "instruction sets disagree on a block's status";
      if (s == Status::Ok && !same_values(tracks, reference, other, 0, view.block_frames(b)))
        return "instruction sets disagree on a block's values";
    }
    if (inspect::block_rates(fast[0], b, block, rates) != s) return "block_rates and decode_block disagree on the status";
    if (s == Status::Ok)
      for (uint8_t r : rates)
        if (r >= format::kRateCount) return "block_rates gives an impossible rate";
    // A checksum can only add a mismatch.
    const Status c = checked.decode_block(b, block, other);
    if (c != s && c != Status::ChecksumMismatch) return "checksums on and off disagree beyond a mismatch";
    if (c == Status::Ok && !same_values(tracks, reference, other, 0, view.block_frames(b)))
      return "checksums on and off decode different values";
    if (s != Status::Ok) {
      ++out.blocks_failed;
      continue;
    }
    ++out.blocks_ok;
    for (uint32_t count = 1; count <= 2; ++count)
      for (uint32_t f = 0; f + count <= view.block_frames(b); ++f) {
        frames.clear();
        if (fast[0].decode_frames(b, block, f, count, frames) != Status::Ok)
          return "decode_frames fails on a block decode_block decodes";
        if (!same_values(tracks, reference, frames, f, f + count)) return "decode_frames and decode_block disagree";
      }
  }
  return nullptr;
}

// Playback and seeks at awkward times, both loopings, every rounding. Returns a broken promise or nullptr.
inline const char* play(const ClipView& view, bool verify, std::span<const std::byte> bytes, Outcome& out) {
  const uint32_t joints = view.joint_count();
  ClipSampler sampler;
  Status init = sampler.init(view, {verify, Isa::Auto});
  std::vector<Transform> rest;
  if (init == Status::NoRestPose) {  // no skeleton section: give the rest pose an engine would
    rest.assign(joints, Transform{});
    init = sampler.init(view, {verify, Isa::Auto}, rest);
  }
  if (init != Status::Ok)
    return init == Status::BadArgument && view.size() < view.file_size() ? nullptr : "ClipSampler::init failed";
  std::vector<Transform> pose(joints), sought(joints);
  for (double t : awkward_times(view, bytes))
    for (Looping l : {Looping::Clamp, Looping::Wrap})
      for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
        const Status a = sampler.sample(t, l, r, pose);
        const Status b = sampler.seek(t, l, r, sought);
        if (a != b) return "sample and seek disagree on the status";
        if (a != Status::Ok) {
          if (a == Status::BadArgument) return "sample refuses a valid time";
          ++out.samples_failed;
          continue;
        }
        ++out.samples_ok;
        if (!pose.empty() && std::memcmp(pose.data(), sought.data(), pose.size() * sizeof(Transform)) != 0)
          return "sample and seek give different poses";
        if (r != Rounding::None || joints == 0) continue;  // a clip of scalar tracks only has no joint to sample
        uint64_t tb;
        std::memcpy(&tb, &t, 8);
        const uint32_t j = uint32_t(tb % joints);
        Transform one;
        if (sampler.sample_joint(t, l, j, one) != Status::Ok) return "sample_joint fails where sample succeeds";
        if (std::memcmp(&one, &pose[j], sizeof(Transform)) != 0) return "sample_joint differs from sample";
      }
  return nullptr;
}

inline Outcome run_view(std::span<const std::byte> bytes) {
  Outcome out;
  ClipView view;
  out.open = ClipView::open(bytes, view);
  if (out.open != Status::Ok) return out;

  // Every accessor of a view that opened must be safe.
  const uint32_t joints = view.joint_count();
  volatile float sink = 0.0f;
  (void)inspect::section_sizes(view);
  (void)view.duration();
  for (uint32_t j = 0; j < joints && j < kMaxJoints; ++j) {
    for (uint32_t s = 0; s < 3; ++s) (void)view.kind(j, s);
    sink = sink + view.rest(j).translation.x + float(view.parent(j)) + float(view.joint_name(j).size());
  }
  std::vector<inspect::AnimatedTrack> tracks(view.animated_count());
  if (inspect::animated_tracks(view, tracks) != Status::Ok) {
    out.violation = "animated_tracks fails on an open view";
    return out;
  }
  for (const inspect::AnimatedTrack& t : tracks)
    for (uint32_t c = 0; c < t.range_components; ++c) {
      float mn = 0, ext = 0;
      inspect::clip_range(view, t.clip_range + c, mn, ext);
      sink = sink + mn + ext;
    }
  std::vector<Transform> pose(joints);
  if (view.apply_constants(pose) != Status::Ok) {
    out.violation = "apply_constants fails on an open view";
    return out;
  }
  for (uint32_t b = 0; b <= view.block_count() && b < kMaxBlocks; ++b) {
    const BlockRange r = view.block_range(b);
    sink = sink + float(r.size) + float(view.block_frames(b)) + float(view.block_bytes(b).size());
  }
  if ((out.violation = detail::decode_blocks(view, tracks, out))) return out;
  if (view.block_count() > kMaxBlocks || joints > kMaxJoints) return out;
  for (bool verify : {true, false})
    if ((out.violation = detail::play(view, verify, bytes, out))) return out;
  out.violation = detail::play_scalars(view, bytes, out.scalars_ok, out.scalars_failed);
  return out;
}

}  // namespace detail

// The input as it is, then, when it does not open and has a header, with its metadata checksum recomputed.
// The outcome of the resealed run is returned unless the first run broke a promise.
inline Outcome run(std::span<const std::byte> bytes) {
  const Outcome raw = detail::run_view(bytes);
  std::vector<std::byte> sealed;
  if (raw.violation || raw.open == Status::Ok || !reseal(bytes, sealed)) return raw;
  return detail::run_view(sealed);
}

}  // namespace animz::fuzz
