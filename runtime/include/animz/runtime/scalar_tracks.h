// animz runtime: scalar tracks (float curves of 1 to 4 components: morph-target weights, IK or material
// parameters) decoded beside the pose (docs/scalar_tracks.md; the bytes are in docs/FORMAT.md, record 7).
#pragma once

#include <animz/runtime/clip_view.h>
#include <animz/runtime/sampler.h>

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace animz {

struct ScalarTrackInfo {
  std::string_view name;   // UTF-8 (not checked), points into the clip's bytes
  uint32_t components = 1;  // 1 to format::kMaxScalarComponents
  format::TrackKind kind = format::kDefault;  // default (0 in every component), constant or animated
  float precision = 0.0f;   // the error the compressor allowed, in the track's own units
  uint32_t first = 0;       // index of its first component in sample()'s output
};

// The scalar tracks of a clip, and their decoding. Read-only after init(): share it between threads.
class ScalarTracks {
 public:
  // Reads and validates the clip's scalar-track record (none: Ok with no tracks). The view must outlive this.
  // Corrupt for a malformed record (counts, lengths, components outside 1 to 4, kinds, non-finite or negative
  // ranges, block offsets past a block). Safe for untrusted input. Allocates O(tracks).
  Status init(const ClipView& clip);

  uint32_t track_count() const { return uint32_t(tracks_.size()); }
  const ScalarTrackInfo& track(uint32_t i) const { return tracks_[i]; }
  // Floats sample() writes: the sum of every track's components.
  uint32_t value_count() const { return values_; }

  // The values at p (linear between p.frame_a and p.frame_b) into out (value_count() floats, track by track in
  // their order, components in order). block_a and block_b are the bytes of the blocks holding p.frame_a and
  // p.frame_b (ClipView::block_range; the same span twice when one block holds both). Block checksums are not
  // verified here (the Decoder verifies them when it decodes the block's transforms). BadArgument for an out of
  // the wrong size or blocks that are not the frames' (by size); Corrupt when the block's scalar part does not fit
  // in it. Scalar code, the same bits on every CPU; no allocation. Cost: O(scalar tracks) to read each block's
  // rates, then two frames of samples (measured ns in docs/scalar_tracks.md).
  Status sample(const SamplePoint& p, std::span<const std::byte> block_a, std::span<const std::byte> block_b,
                std::span<float> out) const;
  // The same at t seconds for a view holding the whole file (ClipView::block_bytes). BadArgument otherwise.
  Status sample(double t, Looping looping, Rounding rounding, std::span<float> out) const;

 private:
  // Values of frame (within block b, whose bytes are given) into out, one per value; with blend, blended into out
  // (out + (value - out) * alpha) instead.
  Status decode_frame(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, float* out, bool blend,
                      float alpha) const;

  const ClipView* clip_ = nullptr;
  std::vector<ScalarTrackInfo> tracks_;
  std::vector<float> ranges_;    // per animated track component: min, extent; per constant component: value
  std::vector<uint32_t> range_first_;  // per track: its first float in ranges_
  uint32_t animated_ = 0, animated_components_ = 0, values_ = 0;
  uint32_t block_offsets_ = 0;  // offset in the record of the blocks' scalar part offsets (u32 each)
};

}  // namespace animz
