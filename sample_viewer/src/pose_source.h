// animz-view: where a pose comes from. The viewer compares a "lossy" source (a compressed clip, decoded by the
// runtime) against the raw clip; both sit behind this interface so the renderer, the error overlay and the
// stats never care which codec, file or streamer produced the pose.
// (Not animz::offline::PoseSource from error.h, a std::function for measure_error; as_function() adapts to it.)
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/error.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace animz::view {

using namespace animz::offline;

// Streaming figures, when the source reads blocks through a streamer.
struct StreamStats {
  bool streamed = false;
  uint32_t resident_blocks = 0;
  uint32_t total_blocks = 0;
  uint64_t misses = 0;
};

struct PoseSource {
  virtual ~PoseSource() = default;
  // Local pose at t seconds, clamped to the clip, into local[joint_count].
  virtual void sample(double t, Transform* local) = 0;
  // What to call it in the panel: "raw", "animz 0.1 mm", a file name.
  virtual std::string label() const = 0;
  // Bytes the clip takes in this form.
  virtual uint64_t size_bytes() const = 0;
  // Mean stored bits per animated component per frame, one value per block of block_frames() frames; empty
  // when the source has no blocks.
  virtual std::vector<float> block_bit_rates() const { return {}; }
  // Frames per block of the clip's file (the clip says: ClipView::block_frames()); 0 when it has no blocks.
  virtual uint32_t block_frames() const { return 0; }
  virtual StreamStats stream_stats() const { return {}; }
  // What whole-clip analyses (the error strip) sample: this source, or for a streamed clip the same bytes
  // decoded directly, which gives the same poses without disturbing playback.
  virtual PoseSource& analysis() { return *this; }
  // The clip's scalar tracks at t seconds (clamped), in the clip's order (Clip::scalars, components in order):
  // scalar_value_count(clip) floats into out. Nothing for a clip without scalar tracks.
  virtual void sample_scalars(double t, float* out) = 0;
};

// Floats in a clip's scalar values: the sum of its tracks' components.
inline uint32_t scalar_value_count(const Clip& clip) {
  uint32_t n = 0;
  for (const ScalarTrack& t : clip.scalars) n += t.components;
  return n;
}

// The raw scalar values at t seconds (clamped), linear between frames as the runtime plays them.
inline void sample_raw_scalars(const Clip& clip, double t, float* out) {
  if (clip.frame_count == 0) return;
  const double f = std::clamp(t * double(clip.sample_rate), 0.0, double(clip.frame_count - 1));
  const uint32_t a = uint32_t(f), b = std::min(a + 1, clip.frame_count - 1);
  const float alpha = float(f - double(a));
  for (const ScalarTrack& track : clip.scalars)
    for (uint32_t c = 0; c < track.components; ++c) {
      const float va = track.values[size_t(a) * track.components + c], vb = track.values[size_t(b) * track.components + c];
      *out++ = va + (vb - va) * alpha;
    }
}

// The clip as imported: linear interpolation between frames (animz::offline::sample_local), 40 bytes per joint-frame.
class RawPoseSource final : public PoseSource {
 public:
  explicit RawPoseSource(const Clip& clip) : clip_(clip) {}
  void sample(double t, Transform* local) override { sample_local(clip_, t, Wrap::Clamp, local); }
  std::string label() const override { return "raw"; }
  uint64_t size_bytes() const override { return clip_.raw_bytes(); }
  void sample_scalars(double t, float* out) override { sample_raw_scalars(clip_, t, out); }

 private:
  const Clip& clip_;
};

// For animz::offline::measure_error and friends. The source must outlive the function.
inline animz::offline::PoseSource as_function(PoseSource& source) {
  return [&source](double t, Transform* out) { source.sample(t, out); };
}

}  // namespace animz::view
