// animz runtime: poses at any time from decoded blocks.
#pragma once

#include <animz/runtime/block_decoder.h>

#include <cstdint>
#include <span>
#include <vector>

namespace animz {

enum class Looping : uint8_t {
  Clamp,  // times before 0 or after the duration hold the first or last frame
  Wrap,   // the clip repeats with period frame_count / sample_rate; the last frame blends back into the first
};

enum class Rounding : uint8_t {
  None,     // interpolate between the two frames around t
  Floor,    // the frame at or before t
  Ceil,     // the frame at or after t
  Nearest,  // the closer of the two
};

// Two frames and the blend between them: pose = lerp(frame_a, frame_b, alpha).
struct SamplePoint {
  uint32_t frame_a = 0;
  uint32_t frame_b = 0;
  float alpha = 0.0f;
};

// Where time t (seconds) falls in a clip of frame_count frames at sample_rate Hz. NaN counts as 0. Cost: O(1).
SamplePoint locate(uint32_t frame_count, float sample_rate, double t, Looping looping, Rounding rounding = Rounding::None);

// Which sub-tracks of a pose the sampler writes.
enum class PoseWrite : uint8_t {
  // Every sub-track of every joint: the ones the clip does not store (format::kDefault) from the rest pose given
  // to Sampler::init (or the clip's skeleton; the identity for an additive clip).
  All,
  // Only the sub-tracks the clip stores: ClipView::kind() is kConstant or kAnimated. The others are left as
  // they are in the output, which the engine fills once with its bind pose (the identity for an additive clip)
  // and keeps; so no rest pose is needed at init. A clip with nothing animated then costs a few stores per
  // constant sub-track per pose, and a clip whose sub-tracks are all at the bind pose costs nothing.
  Stored,
};

// Interpolates poses from block buffers: nlerp on the shortest path for rotations, lerp for translation and
// scale. Sub-tracks the clip stores as constant or rest pose come from a base pose built once at init().
class Sampler {
 public:
  // Builds the base pose from the clip's constants and rest pose: rest_pose (joint_count transforms, e.g. the
  // engine's bind pose) if given, else the clip's embedded skeleton; for an additive clip (ClipView::additive())
  // the identity, whatever rest_pose says. Fails with NoRestPose when a clip that is not additive drops
  // rest-pose sub-tracks and has neither. `isa` picks the blending code (all give the same bits).
  // Allocates O(joints). With write = PoseWrite::Stored, rest_pose is not used and NoRestPose never returned.
  Status init(const ClipView& clip, std::span<const Transform> rest_pose = {}, Isa isa = Isa::Auto,
              PoseWrite write = PoseWrite::All);

  // Writes the pose at p into out (joint_count transforms, local space; with PoseWrite::Stored only the stored
  // sub-tracks). `a` must hold frame p.frame_a and `b`
  // frame p.frame_b (pass the same buffer twice when one block holds both); else BadArgument and out is left
  // untouched. Cost: a copy of the base pose (O(joints)) plus O(animated sub-tracks) for the blend; no
  // allocation (docs/performance.md has the measured figures).
  Status sample(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, std::span<Transform> out) const;

  // A clip with nothing animated (ClipView::animated_count() == 0) has one pose at every time: this writes it
  // with no block at all (BadArgument for a clip with animated sub-tracks or a wrong-sized out). Cost: the
  // base-pose copy (PoseWrite::Stored: the constant sub-tracks only, nothing when there are none).
  Status sample_still(std::span<Transform> out) const;
  // The same for one joint.
  Status sample_still_joint(uint32_t joint, Transform& out) const;

  // One joint only (with PoseWrite::Stored, only its stored sub-tracks). Cost: O(1).
  Status sample_joint(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, uint32_t joint,
                      Transform& out) const;

  // Random access without a block buffer: parses block b (its bytes, as for Decoder::decode_block), decodes
  // frames p.frame_a and p.frame_b, which must both lie in it, and blends them straight into out. `decoder`
  // must be bound to the same clip. Fails as decode_frames does, or with BadArgument. Cost: the block header
  // (O(animated sub-tracks)), then two frames and the blend; no allocation.
  Status sample_block(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p,
                      std::span<Transform> out) const;
  // The same for one joint: the block header, then only that joint's sub-tracks.
  Status sample_block_joint(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p,
                            uint32_t joint, Transform& out) const;

  // The pose every call starts from: rest pose (or identity) with the constants applied.
  std::span<const Transform> base_pose() const { return base_; }
  PoseWrite pose_write() const { return write_; }
  // Heap bytes the sampler holds after init(): 52 per joint, 4 per animated sub-track, and with
  // PoseWrite::Stored 8 per run of neighbouring constant sub-tracks.
  size_t bytes() const {
    return base_.size() * sizeof(Transform) + (offsets_.size() + joint_lanes_.size()) * sizeof(uint32_t) +
           runs_.size() * sizeof(Run);
  }

 private:
  friend class ClipSampler;  // blend(): its buffers are reserved for the clip, which init() checked once
  bool ready(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b) const;
  // sample() without its checks: a must hold frame_a and b frame_b, both reserved for this clip, and out must
  // have joint_count transforms. By value: a SamplePoint passed by reference is read back from the stack.
  void blend(uint32_t frame_a, uint32_t frame_b, float alpha, const BlockBuffer& a, const BlockBuffer& b,
             std::span<Transform> out) const;
  // Writes what the pose takes from base_: all of it, or (PoseWrite::Stored) the runs of constant sub-tracks.
  void write_base(std::span<Transform> out) const;
  // The joint's value from base_ (PoseWrite::Stored: its constant sub-tracks only).
  void write_base_joint(uint32_t joint, Transform& out) const;

  // Bytes [offset, offset + size) of a pose: neighbouring constant sub-tracks, copied from base_ as one piece.
  struct Run {
    uint32_t offset, size;
  };
  // Parses block b for sample_block: the frames of p within it, or BadArgument.
  Status parse(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p, uint32_t& fa,
               uint32_t& fb) const;

  std::vector<Transform> base_;
  std::vector<uint32_t> offsets_;      // per lane: byte offset of its value in a pose
  std::vector<uint32_t> joint_lanes_;  // per joint: the lanes of its rotation, translation and scale, or ~0
  std::vector<Run> runs_;              // PoseWrite::Stored: the constant sub-tracks, merged where neighbours
  std::vector<uint8_t> joint_constants_;  // PoseWrite::Stored, per joint: bit s set when sub-track s is constant
  std::vector<uint32_t> rotation_;     // per lane (padded to the kernels' tables): ~0 for rotations
  uint32_t lanes_ = 0, groups_ = 0, block_frames_ = 0;
  Isa isa_ = Isa::Scalar;
  PoseWrite write_ = PoseWrite::All;
};

}  // namespace animz
