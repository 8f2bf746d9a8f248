// How a clip's animated sub-tracks map to SIMD lanes, shared by the block buffer, the decoder and the sampler.
// Lane i holds animated sub-track i in file order (rotations, translations and scales as the file interleaves
// them), grouped by 8, the last group padded. A block stores its header fields and samples in that order, so
// the fields of a lane vector are neighbours in the block and a header parse reads them with plain loads. A
// block buffer row holds one frame of a group: component-major, 8 lanes per component. Rotation lanes blend
// with an nlerp, the others with a lerp, by a per-lane mask (Layout::rotation).
#pragma once

#include <animz/runtime/inspect.h>

#include <cstdint>
#include <vector>

namespace animz::lanes {

inline constexpr uint32_t kWidth = 8;                 // lanes per group
inline constexpr uint32_t kRowFloats = 4 * kWidth;    // one frame of one group: x, y, z, w of 8 lanes
inline constexpr uint32_t kNoTrack = 0xffffffffu;
// The per-lane tables round the lane count up to this, as block headers are parsed 16 lanes at a time.
inline constexpr uint32_t kParseWidth = 16;

// Entries per row of a per-lane table for `groups` groups.
inline uint32_t table_width(uint32_t groups) {
  return (groups * kWidth + kParseWidth - 1) / kParseWidth * kParseWidth;
}

struct Layout {
  uint32_t lanes = 0;   // animated sub-tracks
  uint32_t groups = 0;  // ceil(lanes / 8)
  std::vector<inspect::AnimatedTrack> tracks;  // file order = lane order
  std::vector<uint32_t> rotation;  // table_width(groups) entries: ~0 for the lanes holding rotations, else 0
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
