// animz runtime: introspection for tools and tests (`animz info`, the viewer's panels, the fuzzers): what a clip
// stores and where, and single decoded values. An engine playing clips needs none of it.
#pragma once

#include <animz/runtime/block_decoder.h>
#include <animz/runtime/clip_view.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace animz::inspect {

// An animated sub-track, in file order.
struct AnimatedTrack {
  uint16_t joint;
  uint8_t sub_track;         // format::SubTrack
  uint8_t range_components;  // clip range components: 3, or 4 for drop-largest rotations
  uint32_t clip_range;       // index of its first (min, extent) pair, for clip_range()
};

// Fills out (clip.animated_count() entries, else BadArgument) with the animated sub-tracks in file order.
// Cost: O(joints).
Status animated_tracks(const ClipView& clip, std::span<AnimatedTrack> out);

// Clip range pair i (see AnimatedTrack::clip_range, below the sum of every animated sub-track's
// range_components): component minimum and extent (version 2 rotations: decoded from their u16 codes).
// Unchecked: i must be in bounds. Cost: O(1).
void clip_range(const ClipView& clip, uint32_t i, float& min, float& extent);

// Sizes of a clip's metadata sections in bytes, as docs/FORMAT.md names them. header is the fixed header;
// records the version-2 metadata records (name, source, start time, skeleton hash, and any a later writer
// added).
struct SectionSizes {
  uint32_t header, records, kinds, constants, clip_ranges, block_index, skeleton;
};
SectionSizes section_sizes(const ClipView& clip);

// Component c (0..3: x, y, z, w) of animated sub-track `track` (file order) at frame f of the block the buffer
// holds; 0 when any index is out of range. The sampler reads the rows directly. Cost: O(1).
float value(const BlockBuffer& buffer, uint32_t track, uint32_t c, uint32_t f);

// The 4-bit rate index (format::kBitRates) of every animated sub-track (file order) in block b of the
// decoder's clip, from the block's bytes. rates holds clip.animated_count() entries, else BadArgument; fails
// as Decoder::decode_block does. Cost: the block's header parse (and checksum on first use).
Status block_rates(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, std::span<uint8_t> rates);

}  // namespace animz::inspect
