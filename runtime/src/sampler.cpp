#include <animz/runtime/sampler.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace animz {

using namespace format;

SamplePoint locate(uint32_t frame_count, float sample_rate, double t, Looping looping, Rounding rounding) {
  SamplePoint p;
  if (frame_count == 0 || !(sample_rate > 0.0f)) return p;
  double frame = std::isnan(t) ? 0.0 : t * double(sample_rate);
  if (looping == Looping::Wrap) {
    const double period = double(frame_count);
    if (!std::isfinite(frame)) frame = 0.0;
    frame = std::fmod(frame, period);
    if (frame < 0.0) frame += period;
    if (frame >= period) frame = 0.0;  // fmod of a tiny negative number can round up to the period
    p.frame_a = std::min(uint32_t(frame), frame_count - 1);
    p.frame_b = p.frame_a + 1 == frame_count ? 0 : p.frame_a + 1;
  } else {
    frame = std::clamp(frame, 0.0, double(frame_count - 1));
    p.frame_a = std::min(uint32_t(frame), frame_count - 1);
    p.frame_b = std::min(p.frame_a + 1, frame_count - 1);
  }
  p.alpha = float(frame - double(p.frame_a));
  switch (rounding) {
    case Rounding::None: break;
    case Rounding::Floor: p.alpha = 0.0f; break;
    case Rounding::Ceil: p.alpha = p.alpha > 0.0f ? 1.0f : 0.0f; break;
    case Rounding::Nearest: p.alpha = p.alpha >= 0.5f ? 1.0f : 0.0f; break;
  }
  // A pose exactly on a frame needs only that frame's block.
  if (p.alpha == 1.0f) p = {p.frame_b, p.frame_b, 0.0f};
  if (p.alpha == 0.0f) p.frame_b = p.frame_a;
  return p;
}

Status Sampler::init(const ClipView& clip, std::span<const Transform> rest_pose) {
  const uint32_t n = clip.joint_count();
  if (!rest_pose.empty() && rest_pose.size() != n) return Status::BadArgument;
  base_.assign(n, Transform{});
  bool needs_rest = false;
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t s = 0; s < 3; ++s) needs_rest |= clip.kind(j, s) == kDefault;
  if (!rest_pose.empty())
    std::copy(rest_pose.begin(), rest_pose.end(), base_.begin());
  else if (clip.has_skeleton())
    for (uint32_t j = 0; j < n; ++j) base_[j] = clip.rest(j);
  else if (needs_rest)
    return Status::NoRestPose;
  if (Status s = clip.apply_constants(base_); s != Status::Ok) return s;
  tracks_.resize(clip.animated_count());
  if (Status s = clip.animated_tracks(tracks_); s != Status::Ok) return s;
  joint_tracks_.assign(n, 0);
  for (uint32_t i = uint32_t(tracks_.size()); i-- > 0;) {
    const uint32_t j = tracks_[i].joint;
    joint_tracks_[j] = i | (((joint_tracks_[j] >> 24) + 1) << 24);
  }
  return Status::Ok;
}

namespace {

inline void blend(const AnimatedTrack& t, const float* va, const float* vb, uint32_t fa, uint32_t fb, float alpha,
                  Transform& out) {
  if (t.sub_track == kRotation) {
    float ax = va[fa], ay = va[16 + fa], az = va[32 + fa], aw = va[48 + fa];
    float bx = vb[fb], by = vb[16 + fb], bz = vb[32 + fb], bw = vb[48 + fb];
    // Shortest path: flip b into a's hemisphere.
    const float sign = ax * bx + ay * by + az * bz + aw * bw < 0.0f ? -1.0f : 1.0f;
    bx *= sign, by *= sign, bz *= sign, bw *= sign;
    const float x = ax + (bx - ax) * alpha, y = ay + (by - ay) * alpha, z = az + (bz - az) * alpha,
                w = aw + (bw - aw) * alpha;
    const float inv = 1.0f / std::sqrt(x * x + y * y + z * z + w * w);
    out.rotation = {x * inv, y * inv, z * inv, w * inv};
  } else {
    const Vec3 v{va[fa] + (vb[fb] - va[fa]) * alpha, va[16 + fa] + (vb[16 + fb] - va[16 + fa]) * alpha,
                 va[32 + fa] + (vb[32 + fb] - va[32 + fa]) * alpha};
    (t.sub_track == kTranslation ? out.translation : out.scale) = v;
  }
}

bool ready(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b) {
  return a.holds(p.frame_a) && b.holds(p.frame_b);
}

}  // namespace

Status Sampler::sample(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, std::span<Transform> out) const {
  if (out.size() != base_.size() || !ready(p, a, b)) return Status::BadArgument;
  std::memcpy(out.data(), base_.data(), base_.size() * sizeof(Transform));
  const uint32_t fa = p.frame_a - a.first_frame(), fb = p.frame_b - b.first_frame();
  for (uint32_t i = 0; i < tracks_.size(); ++i)
    blend(tracks_[i], a.track(i), b.track(i), fa, fb, p.alpha, out[tracks_[i].joint]);
  return Status::Ok;
}

Status Sampler::sample_joint(const SamplePoint& p, const BlockBuffer& a, const BlockBuffer& b, uint32_t joint,
                             Transform& out) const {
  if (joint >= base_.size() || !ready(p, a, b)) return Status::BadArgument;
  out = base_[joint];
  const uint32_t first = joint_tracks_[joint] & 0xffffffu, count = joint_tracks_[joint] >> 24;
  const uint32_t fa = p.frame_a - a.first_frame(), fb = p.frame_b - b.first_frame();
  for (uint32_t i = first; i < first + count; ++i) blend(tracks_[i], a.track(i), b.track(i), fa, fb, p.alpha, out);
  return Status::Ok;
}

}  // namespace animz
