#include <animz/runtime/inspect.h>

#include <animz/runtime/detail/quantize.h>

#include "block_kernels.h"
#include "byte_io.h"
#include "lane_layout.h"

namespace animz::inspect {

using namespace format;
using io::load;

// The one friend of ClipView, BlockBuffer and Decoder the functions below go through.
struct Access {
  static Status animated_tracks(const ClipView& v, std::span<AnimatedTrack> out) {
    if (out.size() != v.animated_count_) return Status::BadArgument;
    // Version 1 lists every range in file order; version 2 the rotations' first (rotation_pairs_ of them).
    uint32_t i = 0, rotation_range = 0, range = v.version_ >= 2 ? v.rotation_pairs_ : 0;
    for (uint32_t j = 0; j < v.joint_count_; ++j)
      for (uint32_t s = 0; s < 3; ++s)
        if (v.kind(j, s) == kAnimated) {
          const uint32_t n = clip_range_components(v.flags_, s);
          uint32_t& next = v.version_ >= 2 && s == kRotation ? rotation_range : range;
          out[i++] = {uint16_t(j), uint8_t(s), uint8_t(n), next};
          next += n;
        }
    return Status::Ok;
  }

  static void clip_range(const ClipView& v, uint32_t i, float& min, float& extent) {
    const std::byte* ranges = v.bytes_ + v.ranges_offset_;
    if (i < v.rotation_pairs_) {
      min = detail::rotation_range_min(load<uint16_t>(ranges + i * 4));
      extent = detail::rotation_range_extent(load<uint16_t>(ranges + i * 4 + 2));
      return;
    }
    const std::byte* at = ranges + v.rotation_pairs_ * 4 + (i - v.rotation_pairs_) * 8;
    min = load<float>(at);
    extent = load<float>(at + 4);
  }

  static SectionSizes section_sizes(const ClipView& v) {
    // The skeleton with version 1's 4-byte padding, not page padding.
    const uint32_t skeleton_end = v.version_ == 1 ? io::align4(v.skeleton_end_) : v.skeleton_end_;
    return {v.header_size_,
            v.records_end_ - v.header_size_,
            v.const_index_offset_ - v.kinds_offset_,
            v.ranges_offset_ - v.const_index_offset_,
            v.block_index_offset_ - v.ranges_offset_,
            v.block_index_end_ - v.block_index_offset_,
            v.has_skeleton() ? skeleton_end - v.skeleton_offset_ : 0};
  }

  static float value(const BlockBuffer& buf, uint32_t track, uint32_t c, uint32_t f) {
    if (track >= buf.tracks_ || c > 3 || f >= buf.frames_) return 0.0f;
    return buf.rows()[lanes::at(buf.groups_, track, c, f)];
  }

  static Status block_rates(Decoder& d, uint32_t b, std::span<const std::byte> bytes, std::span<uint8_t> rates) {
    if (rates.size() != d.track_count_) return Status::BadArgument;
    if (Status s = d.parse(b, bytes); s != Status::Ok) return s;
    const uint32_t* rate = d.lane_block().rate;
    for (uint32_t i = 0; i < rates.size(); ++i) rates[i] = uint8_t(rate[i]);
    return Status::Ok;
  }
};

Status animated_tracks(const ClipView& clip, std::span<AnimatedTrack> out) { return Access::animated_tracks(clip, out); }
void clip_range(const ClipView& clip, uint32_t i, float& min, float& extent) { Access::clip_range(clip, i, min, extent); }
SectionSizes section_sizes(const ClipView& clip) { return Access::section_sizes(clip); }
float value(const BlockBuffer& buffer, uint32_t track, uint32_t c, uint32_t f) {
  return Access::value(buffer, track, c, f);
}
Status block_rates(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, std::span<uint8_t> rates) {
  return Access::block_rates(decoder, b, bytes, rates);
}

}  // namespace animz::inspect
