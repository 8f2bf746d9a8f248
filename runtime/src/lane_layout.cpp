#include "lane_layout.h"

namespace animz::lanes {

Status layout(const ClipView& clip, Layout& out) {
  out.lanes = clip.animated_count();
  out.groups = (out.lanes + kWidth - 1) / kWidth;
  out.tracks.resize(out.lanes);
  if (Status s = inspect::animated_tracks(clip, out.tracks); s != Status::Ok) return s;
  out.lane_of_track.assign(out.lanes, 0);
  out.track_of_lane.assign(size_t(out.groups) * kWidth, kNoTrack);
  uint32_t lane = 0;
  for (uint32_t sub = format::kRotation; sub <= format::kScale; ++sub) {
    for (uint32_t i = 0; i < out.lanes; ++i)
      if (out.tracks[i].sub_track == sub) {
        out.lane_of_track[i] = lane;
        out.track_of_lane[lane++] = i;
      }
    if (sub == format::kRotation) out.rotations = lane;
  }
  return Status::Ok;
}

}  // namespace animz::lanes
