// animz runtime: applying an additive pose (sampled from an additive clip, ClipView::additive()) onto a pose.
// The formulation, and how the compressor bounds the error of the result, are in docs/additive.md.
#pragma once

#include <animz/runtime/status.h>
#include <animz/runtime/transform.h>

#include <span>

namespace animz {

// Local-space additive blending, per joint j, with w = weight:
//   rotation    out.r = base.r * nlerp(identity, additive.r, w)   (the delta turns the joint in its own frame)
//   translation out.t = base.t + w * additive.t                   (a difference, in the parent's frame)
//   scale       out.s = base.s * ((1 - w) + w * additive.s)        (a ratio per axis; 1 is no change)
// The additive pose is what a Sampler gives for an additive clip (its default sub-tracks are the identity).
// With a finite additive pose, w = 0 gives the base pose exactly; w = 1 gives base * additive, which for a clip made by the codec's
// make_additive(clip, base) reproduces the clip over that base. All float, no FMA, the same bits on every CPU.
struct AdditiveJob {
  std::span<const Transform> base;      // the pose underneath, local space, one per joint
  std::span<const Transform> additive;  // the additive pose, local space, as many as base
  float weight = 1.0f;                  // 0 to 1 (inclusive); NaN and other values are refused
  std::span<Transform> out;             // as many as base; may be base or additive itself (in place), not a
                                        // shifted overlap of either

  // BadArgument when the spans are empty or differ in size, out overlaps an input other than exactly, or the
  // weight is not within [0, 1] (NaN included); else Ok. Reads no pose data. Cost: O(1).
  Status validate() const;
  // validate(), then writes out (left untouched on failure). Cost: about 40 flops and one square root per
  // joint (measured ns in docs/additive.md); no allocation, no lock, safe for any thread.
  Status run() const;
};

}  // namespace animz
