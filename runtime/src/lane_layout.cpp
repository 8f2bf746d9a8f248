#include "lane_layout.h"

namespace animz::lanes {

Status layout(const ClipView& clip, Layout& out) {
  out.lanes = clip.animated_count();
  out.groups = (out.lanes + kWidth - 1) / kWidth;
  out.tracks.resize(out.lanes);
  if (Status s = inspect::animated_tracks(clip, out.tracks); s != Status::Ok) return s;
  out.rotation.assign(table_width(out.groups), 0);
  for (uint32_t i = 0; i < out.lanes; ++i)
    if (out.tracks[i].sub_track == format::kRotation) out.rotation[i] = ~0u;
  return Status::Ok;
}

}  // namespace animz::lanes
