#include <animz/runtime/sampler.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "block_kernels.h"
#include "lane_layout.h"

namespace animz {

using namespace format;

// The fields are kept in registers and the result built once at the end, frame_a and frame_b as one 8-byte
// value: assigned one by one, g++ returned them through two 4-byte stores and an 8-byte load, a
// store-forwarding stall on every pose (perf annotate; docs/performance.md, "Short clips").
SamplePoint locate(uint32_t frame_count, float sample_rate, double t, Looping looping, Rounding rounding) {
  if (frame_count == 0 || !(sample_rate > 0.0f)) return {};
  double frame = std::isnan(t) ? 0.0 : t * double(sample_rate);
  uint32_t a, b;
  if (looping == Looping::Wrap) {
    const double period = double(frame_count);
    if (!std::isfinite(frame)) frame = 0.0;
    // fmod(frame, period) is frame itself in [0, period) (and -0 for -0): no call for the first period.
    if (!(frame >= 0.0 && frame < period)) {
      frame = std::fmod(frame, period);
      if (frame < 0.0) frame += period;
      if (frame >= period) frame = 0.0;  // fmod of a tiny negative number can round up to the period
    }
    a = std::min(uint32_t(frame), frame_count - 1);
    b = a + 1 == frame_count ? 0 : a + 1;
  } else {
    frame = std::clamp(frame, 0.0, double(frame_count - 1));
    a = std::min(uint32_t(frame), frame_count - 1);
    b = std::min(a + 1, frame_count - 1);
  }
  float alpha = float(frame - double(a));
  switch (rounding) {
    case Rounding::None: break;
    case Rounding::Floor: alpha = 0.0f; break;
    case Rounding::Ceil: alpha = alpha > 0.0f ? 1.0f : 0.0f; break;
    case Rounding::Nearest: alpha = alpha >= 0.5f ? 1.0f : 0.0f; break;
  }
  // A pose exactly on a frame needs only that frame's block (alpha kept, not 0.0f: a -0 stays -0, as it was).
  if (alpha == 1.0f) a = b, alpha = 0.0f;
  if (alpha == 0.0f) b = a;
  static_assert(offsetof(SamplePoint, frame_b) == offsetof(SamplePoint, frame_a) + 4);
  SamplePoint p;
  const uint64_t ab = uint64_t(a) | uint64_t(b) << 32;  // little-endian: frame_a in the low half
  std::memcpy(&p.frame_a, &ab, 8);
  p.alpha = alpha;
  return p;
}

Status Sampler::init(const ClipView& clip, std::span<const Transform> rest_pose, Isa isa, PoseWrite write) {
  if (Status s = resolve_isa(isa, isa_); s != Status::Ok) return s;
  const uint32_t n = clip.joint_count();
  if (!rest_pose.empty() && rest_pose.size() != n) return Status::BadArgument;
  write_ = write;
  base_.assign(n, Transform{});
  bool needs_rest = false;
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t s = 0; s < 3; ++s) needs_rest |= clip.kind(j, s) == kDefault;
  constexpr uint32_t kSubOffset[3] = {offsetof(Transform, rotation), offsetof(Transform, translation),
                                      offsetof(Transform, scale)};
  constexpr uint32_t kSubSize[3] = {sizeof(Quat), sizeof(Vec3), sizeof(Vec3)};
  static_assert(offsetof(Transform, translation) == sizeof(Quat) &&
                    offsetof(Transform, scale) == sizeof(Quat) + sizeof(Vec3) &&
                    sizeof(Transform) == sizeof(Quat) + 2 * sizeof(Vec3),
                "a pose's sub-tracks lie back to back, so neighbouring ones copy as one piece");
  runs_.clear();
  joint_constants_.assign(write == PoseWrite::Stored ? n : 0, 0);
  if (write == PoseWrite::Stored)
    for (uint32_t j = 0; j < n; ++j)
      for (uint32_t s = 0; s < 3; ++s) {
        if (clip.kind(j, s) != kConstant) continue;
        joint_constants_[j] |= uint8_t(1u << s);
        const uint32_t at = uint32_t(j * sizeof(Transform) + kSubOffset[s]);
        if (!runs_.empty() && runs_.back().offset + runs_.back().size == at)
          runs_.back().size += kSubSize[s];
        else
          runs_.push_back({at, kSubSize[s]});
      }
  if (clip.additive() || write == PoseWrite::Stored)
    ;  // default sub-tracks of an additive clip are the identity, which base_ already holds
  else if (!rest_pose.empty())
    std::copy(rest_pose.begin(), rest_pose.end(), base_.begin());
  else if (clip.has_skeleton())
    for (uint32_t j = 0; j < n; ++j) base_[j] = clip.rest(j);
  else if (needs_rest)
    return Status::NoRestPose;
  if (Status s = clip.apply_constants(base_); s != Status::Ok) return s;
  lanes::Layout l;
  if (Status s = lanes::layout(clip, l); s != Status::Ok) return s;
  lanes_ = l.lanes;
  rotation_ = std::move(l.rotation);
  groups_ = l.groups;
  block_frames_ = clip.block_frames();
  offsets_.assign(l.lanes, 0);
  joint_lanes_.assign(size_t(n) * 3, lanes::kNoTrack);
  for (uint32_t lane = 0; lane < l.lanes; ++lane) {
    const inspect::AnimatedTrack& t = l.tracks[lane];
    offsets_[lane] = uint32_t(t.joint * sizeof(Transform) + kSubOffset[t.sub_track]);
    joint_lanes_[size_t(t.joint) * 3 + t.sub_track] = lane;
  }
  return Status::Ok;
}

bool Sampler::ready(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b) const {
  return a.groups() == groups_ && b.groups() == groups_ && a.tracks() == lanes_ && b.tracks() == lanes_ &&
         a.block_frames() == block_frames_ && b.block_frames() == block_frames_ && a.holds(p.frame_a) && b.holds(p.frame_b);
}

namespace {

// Copies n bytes (12 <= n, a multiple of 4: one or more neighbouring sub-tracks) with fixed-size moves, two
// overlapping ones for the tail: a run is too short for a memcpy call to pay.
inline void copy_run(std::byte* to, const std::byte* from, uint32_t n) {
  uint32_t i = 0;
  for (; i + 16 <= n; i += 16) std::memcpy(to + i, from + i, 16);
  if (i == n) return;
  if (n >= 16) {
    std::memcpy(to + n - 16, from + n - 16, 16);
  } else {  // 12 bytes
    std::memcpy(to, from, 8);
    std::memcpy(to + n - 8, from + n - 8, 8);
  }
}

}  // namespace

void Sampler::write_base(std::span<Transform> out) const {
  if (write_ == PoseWrite::All) {
    // A clip of scalar tracks only has no joint: memcpy may not be given its null pointers, even for 0 bytes.
    if (!base_.empty()) std::memcpy(out.data(), base_.data(), base_.size() * sizeof(Transform));
    return;
  }
  const auto* from = reinterpret_cast<const std::byte*>(base_.data());
  auto* to = reinterpret_cast<std::byte*>(out.data());
  for (const Run& r : runs_) copy_run(to + r.offset, from + r.offset, r.size);
}

void Sampler::write_base_joint(uint32_t joint, Transform& out) const {
  if (write_ == PoseWrite::All) {
    out = base_[joint];
    return;
  }
  const uint8_t c = joint_constants_[joint];
  if (c & (1u << kRotation)) out.rotation = base_[joint].rotation;
  if (c & (1u << kTranslation)) out.translation = base_[joint].translation;
  if (c & (1u << kScale)) out.scale = base_[joint].scale;
}

Status Sampler::sample_still(std::span<Transform> out) const {
  if (lanes_ != 0 || out.size() != base_.size()) return Status::BadArgument;
  write_base(out);
  return Status::Ok;
}

Status Sampler::sample_still_joint(uint32_t joint, Transform& out) const {
  if (lanes_ != 0 || joint >= base_.size()) return Status::BadArgument;
  write_base_joint(joint, out);
  return Status::Ok;
}

void Sampler::blend(uint32_t frame_a, uint32_t frame_b, float alpha, const BlockBuffer& a, const BlockBuffer& b,
                    std::span<Transform> out) const {
  write_base(out);
  if (lanes_ == 0) return;
  const kernels::SampleArgs args{a.row(frame_a - a.first_frame()), b.row(frame_b - b.first_frame()), alpha,
                                 groups_, lanes_, rotation_.data(), offsets_.data(),
                                 reinterpret_cast<std::byte*>(out.data())};
  kernels::kernels(isa_).sample(args);
}

Status Sampler::sample(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, std::span<Transform> out) const {
  if (out.size() != base_.size() || !ready(p, a, b)) return Status::BadArgument;
  blend(p.frame_a, p.frame_b, p.alpha, a, b, out);
  return Status::Ok;
}

namespace {

// One lane's value (sample_lane, seek_lane) into its sub-track of a transform.
void write_lane(uint32_t sub_track, const float v[4], Transform& out) {
  if (sub_track == kRotation)
    out.rotation = {v[0], v[1], v[2], v[3]};
  else
    (sub_track == kTranslation ? out.translation : out.scale) = {v[0], v[1], v[2]};
}

}  // namespace

Status Sampler::parse(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p,
                      uint32_t& fa, uint32_t& fb) const {
  const ClipView& clip = decoder.clip_;
  if (decoder.track_count_ != lanes_ || decoder.groups_ != groups_ || clip.joint_count() != base_.size() ||
      b >= clip.block_count())
    return Status::BadArgument;
  const uint32_t first = clip.block_first_frame(b), frames = clip.block_frames(b);
  if (p.frame_a < first || p.frame_b < p.frame_a || p.frame_b - p.frame_a > 1 || p.frame_b - first >= frames)
    return Status::BadArgument;
  fa = p.frame_a - first, fb = p.frame_b - first;
  return decoder.parse(b, bytes);
}

Status Sampler::sample_block(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p,
                             std::span<Transform> out) const {
  if (out.size() != base_.size()) return Status::BadArgument;
  uint32_t fa = 0, fb = 0;
  if (Status s = parse(decoder, b, bytes, p, fa, fb); s != Status::Ok) return s;
  write_base(out);
  if (lanes_ == 0) return Status::Ok;
  const kernels::SampleArgs args{nullptr, nullptr, p.alpha, groups_, lanes_, rotation_.data(), offsets_.data(),
                                 reinterpret_cast<std::byte*>(out.data())};
  kernels::kernels(isa_).seek({reinterpret_cast<const uint8_t*>(bytes.data()), uint32_t(bytes.size())},
                              decoder.lane_block(), args, fa, fb);
  return Status::Ok;
}

Status Sampler::sample_block_joint(Decoder& decoder, uint32_t b, std::span<const std::byte> bytes, const SamplePoint& p,
                                   uint32_t joint, Transform& out) const {
  if (joint >= base_.size()) return Status::BadArgument;
  uint32_t fa = 0, fb = 0;
  if (Status s = parse(decoder, b, bytes, p, fa, fb); s != Status::Ok) return s;
  write_base_joint(joint, out);
  const kernels::BlockBytes bb{reinterpret_cast<const uint8_t*>(bytes.data()), uint32_t(bytes.size())};
  const kernels::LaneBlock blk = decoder.lane_block();
  for (uint32_t s = 0; s < 3; ++s) {
    const uint32_t lane = joint_lanes_[size_t(joint) * 3 + s];
    if (lane == lanes::kNoTrack) continue;
    float v[4];
    kernels::seek_lane(bb, blk, lane, fa, fb, p.alpha, rotation_.data(), v);
    write_lane(s, v, out);
  }
  return Status::Ok;
}

Status Sampler::sample_joint(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, uint32_t joint,
                             Transform& out) const {
  if (joint >= base_.size() || !ready(p, a, b)) return Status::BadArgument;
  write_base_joint(joint, out);
  const float* ra = a.row(p.frame_a - a.first_frame());
  const float* rb = b.row(p.frame_b - b.first_frame());
  for (uint32_t s = 0; s < 3; ++s) {
    const uint32_t lane = joint_lanes_[size_t(joint) * 3 + s];
    if (lane == lanes::kNoTrack) continue;
    float v[4];
    kernels::sample_lane(ra, rb, p.alpha, lane, rotation_.data(), v);
    write_lane(s, v, out);
  }
  return Status::Ok;
}

}  // namespace animz
