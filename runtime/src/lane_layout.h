// How a clip's animated sub-tracks map to SIMD lanes, shared by the block buffer, the decoder and the sampler.
// Rotations come first, then translations, then scales, each in file order; lanes are grouped by 8, and the
// last group is padded. A group of rotations blends with one nlerp for all 8, and a block buffer row holds one
// frame of a group: component-major, 8 lanes per component.
#pragma once

#include <animz/runtime/inspect.h>

#include <cstdint>
#include <vector>

namespace animz::lanes {

inline constexpr uint32_t kWidth = 8;                 // lanes per group
inline constexpr uint32_t kRowFloats = 4 * kWidth;    // one frame of one group: x, y, z, w of 8 lanes
inline constexpr uint32_t kNoTrack = 0xffffffffu;
// The decoder's per-lane tables round the lane count up to this, as block headers are parsed 16 lanes at a time.
inline constexpr uint32_t kParseWidth = 16;

struct Layout {
  uint32_t lanes = 0;      // animated sub-tracks
  uint32_t rotations = 0;  // lanes [0, rotations) hold rotations
  uint32_t groups = 0;     // ceil(lanes / 8)
  std::vector<inspect::AnimatedTrack> tracks;     // file order
  std::vector<uint32_t> lane_of_track;   // file order -> lane
  std::vector<uint32_t> track_of_lane;   // groups * 8 entries, kNoTrack for padding
};

// The layout of a clip. Allocates O(animated sub-tracks).
Status layout(const ClipView& clip, Layout& out);

// Floats of block buffer memory for a clip with `groups` lane groups and blocks of `frames` frames.
inline size_t buffer_floats(uint32_t groups, uint32_t frames) { return size_t(groups) * kRowFloats * frames; }

// Index of lane `lane`'s component c at frame f (relative to the block).
inline size_t at(uint32_t groups, uint32_t lane, uint32_t c, uint32_t f) {
  return (size_t(f) * groups + lane / kWidth) * kRowFloats + c * kWidth + lane % kWidth;
}

}  // namespace animz::lanes
