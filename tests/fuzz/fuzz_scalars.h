// The scalar-track checks both fuzz harnesses share (fuzz_harness.h: ScalarTracks over the whole file;
// fuzz_streaming_harness.h: Player::sample(pose, scalars) against ScalarTracks), and the awkward times both sample
// at. What ScalarTracks promises for any input it accepts (init Ok), and what is checked here:
// - the track table is consistent: 1 to 4 components, kinds default/constant/animated, a finite positive
//   precision, each track's first value right after the previous track's, value_count() their sum;
// - sample() only returns Ok or Corrupt for a right-sized call on a whole file (BadArgument is for wrong spans,
//   which it must refuse: an output one float too long, a block one byte short);
// - a default track samples to +0.0f and a constant track to one finite value at every time (init checks the
//   stored values are finite); an animated track's values carry no finiteness promise: raw float32 samples may be
//   anything, and min + extent may overflow;
// - the same time gives the same bits however it is asked (by time, by SamplePoint over the file's block bytes,
//   by SamplePoint over copies of them as the streaming player holds), and Player::sample's scalars are
//   ScalarTracks::sample's bit for bit.
#pragma once

#include <animz/runtime/clip_view.h>
#include <animz/runtime/sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

namespace animz::fuzz::detail {

// Times that reach every branch of locate() and the block logic: 0, inside the first frame, both sides of the first
// block boundary, mid-clip, the last frame and the duration, past it, negative, huge, NaN, infinity, and a double
// taken from the input's last 8 bytes.
inline std::array<double, 17> awkward_times(const ClipView& view, std::span<const std::byte> bytes) {
  const double d = view.duration(), step = 1.0 / double(view.sample_rate()), edge = view.block_frames();
  std::array<double, 17> times = {0.0, 0.5 * step, 0.3 * step, (edge - 0.5) * step, (edge + 0.5) * step, d * 0.5,
                                  d - 0.5 * step, d, d + 0.5 * step, d + 1.0, -1.0, -0.25 * step, 1e300, -1e300,
                                  std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                  0.0};
  if (bytes.size() >= 8) std::memcpy(&times.back(), bytes.data() + bytes.size() - 8, 8);  // any double
  return times;
}

inline bool same_bits(std::span<const float> a, std::span<const float> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

// The track table of an initialised ScalarTracks. Returns a broken promise or nullptr.
inline const char* check_scalar_table(const ScalarTracks& st) {
  uint32_t first = 0;
  for (uint32_t i = 0; i < st.track_count(); ++i) {
    const ScalarTrackInfo& t = st.track(i);
    if (t.components < 1 || t.components > format::kMaxScalarComponents) return "a scalar track has 0 or > 4 components";
    if (t.kind > format::kAnimated) return "a scalar track has an impossible kind";
    if (!(t.precision > 0.0f) || !std::isfinite(t.precision)) return "a scalar track has an impossible precision";
    if (t.first != first) return "a scalar track's first value is not after the previous track's";
    first += t.components;
  }
  return first == st.value_count() ? nullptr : "value_count is not the sum of the tracks' components";
}

// Values of default and constant tracks, which must not change with time: the first Ok sample's are kept.
class ScalarConstants {
 public:
  explicit ScalarConstants(const ScalarTracks& st) : st_(st) {}
  const char* check(std::span<const float> v) {
    if (!have_) {
      kept_.assign(v.begin(), v.end());
      have_ = true;
    }
    for (uint32_t i = 0; i < st_.track_count(); ++i) {
      const ScalarTrackInfo& t = st_.track(i);
      if (t.kind == format::kAnimated) continue;
      for (uint32_t c = t.first; c < t.first + t.components; ++c) {
        if (t.kind == format::kDefault && std::memcmp(&v[c], &kZero, 4) != 0) return "a default scalar track is not 0";
        if (!std::isfinite(v[c])) return "a constant scalar track is not finite";
        if (std::memcmp(&v[c], &kept_[c], 4) != 0) return "a constant scalar track changes with time";
      }
    }
    return nullptr;
  }

 private:
  static constexpr float kZero = 0.0f;
  const ScalarTracks& st_;
  std::vector<float> kept_;
  bool have_ = false;
};

// ScalarTracks over a view of the whole file at the awkward times, both loopings, every rounding. Returns a broken
// promise or nullptr; counts Ok and failed samples.
inline const char* play_scalars(const ClipView& view, std::span<const std::byte> bytes, uint32_t& ok, uint32_t& failed) {
  ScalarTracks st;
  const Status init = st.init(view);
  if (init != Status::Ok) return init == Status::Corrupt ? nullptr : "ScalarTracks::init fails other than Corrupt";
  if (const char* v = check_scalar_table(st)) return v;
  if (st.track_count() == 0) return nullptr;
  if (view.size() < view.file_size()) return nullptr;  // blocks missing: sample by time is a BadArgument
  const uint32_t n = st.value_count();
  std::vector<float> by_time(n), by_point(n), by_copy(n), longer(n + 1);
  std::vector<std::byte> copy_a, copy_b;
  ScalarConstants constants(st);
  for (double t : awkward_times(view, bytes))
    for (Looping l : {Looping::Clamp, Looping::Wrap})
      for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
        const Status s = st.sample(t, l, r, by_time);
        if (s != Status::Ok && s != Status::Corrupt) return "ScalarTracks::sample fails other than Corrupt";
        if (st.sample(t, l, r, longer) != Status::BadArgument) return "ScalarTracks::sample takes a wrong-sized output";
        const SamplePoint p = locate(view.frame_count(), view.sample_rate(), t, l, r);
        const std::span<const std::byte> a = view.block_bytes(view.block_of(p.frame_a));
        const std::span<const std::byte> b = view.block_bytes(view.block_of(p.frame_b));
        if (st.sample(p, a, b, by_point) != s) return "ScalarTracks::sample by time and by point disagree on the status";
        copy_a.assign(a.begin(), a.end());
        copy_b.assign(b.begin(), b.end());
        if (st.sample(p, copy_a, copy_b, by_copy) != s) return "ScalarTracks::sample over copied blocks differs";
        if (!a.empty() && st.sample(p, a.first(a.size() - 1), b, by_copy) != Status::BadArgument)
          return "ScalarTracks::sample takes a block one byte short";
        if (s != Status::Ok) {
          ++failed;
          continue;
        }
        ++ok;
        if (st.sample(p, copy_a, copy_b, by_copy) != Status::Ok) return "ScalarTracks::sample is not repeatable";
        if (!same_bits(by_time, by_point) || !same_bits(by_time, by_copy))
          return "ScalarTracks::sample gives different values for the same time";
        if (const char* v = constants.check(by_time)) return v;
      }
  return nullptr;
}

}  // namespace animz::fuzz::detail
