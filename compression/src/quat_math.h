// Small quaternion and transform helpers shared by the compression sources (not part of the public API).
#pragma once

#include <animz/runtime/transform.h>

#include <algorithm>
#include <cmath>

namespace animz::offline::qmath {

// Double-precision transform for the error metric: object-space positions of a clip several metres from the
// origin lose 0.01 mm in float32, a tenth of the bound being measured.
struct DQuat {
  double x = 0, y = 0, z = 0, w = 1;
};
struct DVec3 {
  double x = 0, y = 0, z = 0;
};
struct DTransform {
  DQuat q;
  DVec3 t;
  DVec3 s{1, 1, 1};
};

inline DTransform widen(const Transform& t) {
  return {{t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w},
          {t.translation.x, t.translation.y, t.translation.z},
          {t.scale.x, t.scale.y, t.scale.z}};
}

inline DQuat mul(const DQuat& a, const DQuat& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

inline DVec3 rotate(const DQuat& q, const DVec3& v) {
  const double tx = 2.0 * (q.y * v.z - q.z * v.y), ty = 2.0 * (q.z * v.x - q.x * v.z), tz = 2.0 * (q.x * v.y - q.y * v.x);
  return {v.x + q.w * tx + (q.y * tz - q.z * ty), v.y + q.w * ty + (q.z * tx - q.x * tz),
          v.z + q.w * tz + (q.x * ty - q.y * tx)};
}

inline DQuat normalize(const DQuat& q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}

// parent * local with qvv semantics: p = t + R (s * p_local); scales multiply per axis.
inline DTransform compose(const DTransform& parent, const DTransform& local) {
  DTransform o;
  o.q = normalize(mul(parent.q, local.q));
  const DVec3 st{parent.s.x * local.t.x, parent.s.y * local.t.y, parent.s.z * local.t.z};
  const DVec3 r = rotate(parent.q, st);
  o.t = {parent.t.x + r.x, parent.t.y + r.y, parent.t.z + r.z};
  o.s = {parent.s.x * local.s.x, parent.s.y * local.s.y, parent.s.z * local.s.z};
  return o;
}

// compose() without renormalising the rotation, for the compressor's searches: the product of unit
// quaternions drifts from unit length by ~1e-16, far below what the search resolves; final measurements
// use compose().
inline DTransform compose_unnormalized(const DTransform& parent, const DTransform& local) {
  DTransform o;
  o.q = mul(parent.q, local.q);
  const DVec3 r = rotate(parent.q, {parent.s.x * local.t.x, parent.s.y * local.t.y, parent.s.z * local.t.z});
  o.t = {parent.t.x + r.x, parent.t.y + r.y, parent.t.z + r.z};
  o.s = {parent.s.x * local.s.x, parent.s.y * local.s.y, parent.s.z * local.s.z};
  return o;
}

inline Transform narrow(const DTransform& t) {
  return {{float(t.q.x), float(t.q.y), float(t.q.z), float(t.q.w)},
          {float(t.t.x), float(t.t.y), float(t.t.z)},
          {float(t.s.x), float(t.s.y), float(t.s.z)}};
}

inline Transform compose(const Transform& parent, const Transform& local) {
  return narrow(compose(widen(parent), widen(local)));
}

// Interpolation as playback does it: nlerp on the shortest path, lerp for translation and scale.
inline Transform lerp(const Transform& a, const Transform& b, float t) {
  if (t == 0.0f) return a;
  const Quat& p = a.rotation;
  Quat q = b.rotation;
  if (p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w < 0.0f) q = {-q.x, -q.y, -q.z, -q.w};
  Quat r{p.x + (q.x - p.x) * t, p.y + (q.y - p.y) * t, p.z + (q.z - p.z) * t, p.w + (q.w - p.w) * t};
  const float n = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w);
  r = {r.x / n, r.y / n, r.z / n, r.w / n};
  auto mix = [t](const Vec3& u, const Vec3& v) {
    return Vec3{u.x + (v.x - u.x) * t, u.y + (v.y - u.y) * t, u.z + (v.z - u.z) * t};
  };
  return {r, mix(a.translation, b.translation), mix(a.scale, b.scale)};
}

}  // namespace animz::offline::qmath
