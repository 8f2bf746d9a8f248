// The metric's arithmetic on double transforms, and the one local-to-object composition, shared by the
// classification, the bit-rate search and every measurement (not part of the public API).
#pragma once

#include <animz/compression/metric.h>

#include <cstdint>
#include <span>
#include <vector>

#include "quat_math.h"

namespace animz::offline::codec {

using qmath::DTransform;
using qmath::DVec3;

// x as p -> t + R (s * p): the rotation matrix's columns (m[c * 3 + r]) and the translation.
struct Placement {
  double m[9];
  DVec3 s, t;
};

inline Placement placement(const DTransform& x) {
  const double qx = x.q.x, qy = x.q.y, qz = x.q.z, qw = x.q.w;
  const double xx = qx * qx, yy = qy * qy, zz = qz * qz, xy = qx * qy, xz = qx * qz, yz = qy * qz;
  const double wx = qw * qx, wy = qw * qy, wz = qw * qz;
  return {{1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy), 2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx),
           2 * (xz + wy), 2 * (yz - wx), 1 - 2 * (xx + yy)},
          x.s,
          x.t};
}

// Object-space position of a joint-local point.
inline DVec3 place(const Placement& x, const Metric::Point& p) {
  const double a = x.s.x * p.x, b = x.s.y * p.y, c = x.s.z * p.z;
  return {x.t.x + (x.m[0] * a + x.m[3] * b + x.m[6] * c), x.t.y + (x.m[1] * a + x.m[4] * b + x.m[7] * c),
          x.t.z + (x.m[2] * a + x.m[5] * b + x.m[8] * c)};
}

inline double distance_sq(const DVec3& a, const DVec3& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

// Largest squared, factor-weighted displacement of points between raw and lossy; `worst` gets its index.
inline double max_error_sq(const DTransform& raw, const DTransform& lossy, std::span<const Metric::Point> points,
                           size_t* worst = nullptr) {
  if (points.empty()) return 0.0;
  const Placement a = placement(raw), b = placement(lossy);
  double e = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = points[i].factor * points[i].factor * distance_sq(place(a, points[i]), place(b, points[i]));
    if (d > e || i == 0) {
      e = d;
      if (worst) *worst = i;
    }
  }
  return e;
}

// parent * local, or local for a root. normalize: renormalise the rotation (measurements); the searches skip it
// (the product of unit quaternions drifts by ~1e-16, far below what they resolve).
inline DTransform compose(const DTransform* parent, const DTransform& local, bool normalize) {
  if (!parent) return local;
  return normalize ? qmath::compose(*parent, local) : qmath::compose_unnormalized(*parent, local);
}

// What the metric measures of joint k's local transform x: x itself, or for an additive clip compressed over a
// base pose, the base with x applied (AdditiveJob's formulation at weight 1, in double; docs/additive.md).
inline DTransform over_base(const std::vector<DTransform>& base, uint32_t k, const DTransform& x) {
  if (base.empty()) return x;
  const DTransform& b = base[k];
  return {qmath::mul(b.q, x.q), {b.t.x + x.t.x, b.t.y + x.t.y, b.t.z + x.t.z}, {b.s.x * x.s.x, b.s.y * x.s.y, b.s.z * x.s.z}};
}

// The local-to-object loop: object[k] for every k of `joints` (parents listed before children; a parent outside
// the list must already be in object), from local(k).
template <typename Local>
void compose_joints(const std::vector<int32_t>& parents, std::span<const uint32_t> joints, const Local& local,
                    DTransform* object, bool normalize) {
  for (uint32_t k : joints) {
    const int32_t p = parents[k];
    object[k] = compose(p < 0 ? nullptr : &object[size_t(p)], local(k), normalize);
  }
}

// The same over a whole skeleton (joints 0 .. parents.size() - 1).
template <typename Local>
void compose_all(const std::vector<int32_t>& parents, const Local& local, DTransform* object, bool normalize) {
  for (uint32_t k = 0; k < parents.size(); ++k) {
    const int32_t p = parents[k];
    object[k] = compose(p < 0 ? nullptr : &object[size_t(p)], local(k), normalize);
  }
}

// mesh_error (error.h) from object poses already composed (the verification has them): the largest skinned
// vertex displacement, worst_vertex its index. scratch is reused across calls (skinning matrices).
double mesh_error_object(const SkinnedMesh& mesh, const DTransform* raw_object, const DTransform* lossy_object,
                         uint32_t n, uint32_t* worst_vertex, std::vector<double>& scratch);

// The hierarchy in depth-first order, so every joint's subtree is one contiguous run (parents first). Memory
// O(joints) whatever the shape; a list per joint of its subtree would be O(joints x depth).
struct Hierarchy {
  std::vector<uint32_t> order;        // depth-first, children in index order
  std::vector<uint32_t> begin, size;  // per joint: its subtree is order[begin, begin + size)
  uint64_t depth_sum = 0;             // sum over joints of (ancestors + 1): the cost of composing every subtree

  explicit Hierarchy(const std::vector<int32_t>& parents) {
    const uint32_t n = uint32_t(parents.size());
    order.resize(n), begin.resize(n), size.assign(n, 1);
    for (uint32_t j = n; j-- > 0;)
      if (parents[j] >= 0) size[size_t(parents[j])] += size[j];
    std::vector<uint32_t> next(n);
    std::vector<uint32_t> depth(n, 1);
    uint32_t roots = 0;
    for (uint32_t j = 0; j < n; ++j) {
      const int32_t p = parents[j];
      if (p < 0) {
        begin[j] = roots, roots += size[j];
      } else {
        begin[j] = next[size_t(p)], next[size_t(p)] += size[j];
        depth[j] = depth[size_t(p)] + 1;
      }
      next[j] = begin[j] + 1;
      order[begin[j]] = j;
      depth_sum += depth[j];
    }
  }
  std::span<const uint32_t> subtree(uint32_t j) const { return {order.data() + begin[j], size[j]}; }
};

}  // namespace animz::offline::codec
