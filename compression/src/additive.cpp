#include <animz/compression/additive.h>

#include <cmath>

#include "quat_math.h"

namespace animz::offline {

void check_same_skeleton(const Skeleton& clip, const Skeleton& base, const std::string& what) {
  if (clip.joint_count() != base.joint_count())
    throw Error(what + ": the base has " + std::to_string(base.joint_count()) + " joints, the clip " +
                std::to_string(clip.joint_count()) + ": an additive base must have the clip's skeleton");
  for (uint32_t j = 0; j < clip.joint_count(); ++j)
    if (clip.names[j] != base.names[j] || clip.parents[j] != base.parents[j])
      throw Error(what + ": joint " + std::to_string(j) + " of the base is '" + base.names[j] + "' (parent " +
                  std::to_string(base.parents[j]) + "), the clip's is '" + clip.names[j] + "' (parent " +
                  std::to_string(clip.parents[j]) + "): an additive base must have the clip's skeleton");
}

std::vector<Transform> base_pose(const Clip& base, double t, const std::string& what) {
  if (!std::isfinite(t)) throw Error(what + ": the base time is not a finite number of seconds");
  std::vector<Transform> pose(base.joint_count());
  sample_local(base, t, Wrap::Clamp, pose.data());
  return pose;
}

Clip make_additive(const Clip& clip, std::span<const Transform> base, const std::string& what) {
  const uint32_t n = clip.joint_count();
  if (base.size() != n)
    throw Error(what + ": the base pose has " + std::to_string(base.size()) + " transforms, the clip " +
                std::to_string(n) + " joints");
  std::vector<qmath::DTransform> inverse(n);
  for (uint32_t j = 0; j < n; ++j) {
    const Transform& b = base[j];
    const float v[10] = {b.rotation.x, b.rotation.y, b.rotation.z, b.rotation.w, b.translation.x,
                         b.translation.y, b.translation.z, b.scale.x, b.scale.y, b.scale.z};
    for (float x : v)
      if (!std::isfinite(x)) throw Error(what + ": joint '" + clip.skeleton.names[j] + "' of the base is NaN or infinite");
    if (b.scale.x == 0.0f || b.scale.y == 0.0f || b.scale.z == 0.0f)
      throw Error(what + ": joint '" + clip.skeleton.names[j] +
                  "' of the base has a zero scale: no scale ratio can reach the clip's");
    const qmath::DTransform d = qmath::widen(b);
    const double len = std::sqrt(d.q.x * d.q.x + d.q.y * d.q.y + d.q.z * d.q.z + d.q.w * d.q.w);
    inverse[j].q = {-d.q.x / len, -d.q.y / len, -d.q.z / len, d.q.w / len};
    inverse[j].t = d.t;
    inverse[j].s = d.s;
  }
  Clip out = clip;
  out.additive = true;
  for (uint32_t f = 0; f < clip.frame_count; ++f)
    for (uint32_t j = 0; j < n; ++j) {
      const qmath::DTransform c = qmath::widen(clip.at(f, j));
      const qmath::DTransform& b = inverse[j];
      qmath::DTransform d;
      d.q = qmath::normalize(qmath::mul(b.q, c.q));
      d.t = {c.t.x - b.t.x, c.t.y - b.t.y, c.t.z - b.t.z};
      d.s = {c.s.x / b.s.x, c.s.y / b.s.y, c.s.z / b.s.z};
      out.at(f, j) = qmath::narrow(d);
    }
  return out;
}

}  // namespace animz::offline
