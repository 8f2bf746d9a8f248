// animz compression: additive clips, made from a clip and the base pose it is stored relative to
// (docs/additive.md). The runtime applies them with AdditiveJob (animz/runtime/additive.h).
#pragma once

#include <animz/compression/clip.h>

#include <span>
#include <string>
#include <vector>

namespace animz::offline {

// Throws Error "what: ..." unless `base` has the clip skeleton's joints: the same count, names and parents
// (rest poses may differ: a pose is all that is taken from the base). Cost: O(joints).
void check_same_skeleton(const Skeleton& clip, const Skeleton& base, const std::string& what);

// The base pose of `base` at t seconds from its first frame (clamped to the clip; linear between frames, as
// sample_local). Throws Error naming `what` if t is not finite. Cost: O(joints).
std::vector<Transform> base_pose(const Clip& base, double t, const std::string& what);

// The additive clip of `clip` relative to `base` (one local transform per joint, the clip's skeleton), per
// joint per frame, computed in double and rounded to float:
//   rotation    d.r = inverse(base.r) * clip.r   (so base.r * d.r = clip.r)
//   translation d.t = clip.t - base.t
//   scale       d.s = clip.s / base.s, per axis
// The result has additive = true, the clip's name, source, rate, frames, skeleton and error settings.
// Throws Error naming `what` if base is not one transform per joint, a base scale component is 0 (no ratio
// reaches the clip's scale), or a base value is not finite. Cost: O(frames x joints).
Clip make_additive(const Clip& clip, std::span<const Transform> base, const std::string& what);

}  // namespace animz::offline
