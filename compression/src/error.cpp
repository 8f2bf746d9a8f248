#include <animz/compression/error.h>

#include <algorithm>
#include <cmath>

#include "quat_math.h"

namespace animz {

using qmath::DTransform;
using qmath::DVec3;

namespace {

DVec3 point(const DTransform& x, const DVec3& v) {
  const DVec3 r = qmath::rotate(x.q, {x.s.x * v.x, x.s.y * v.y, x.s.z * v.z});
  return {r.x + x.t.x, r.y + x.t.y, r.z + x.t.z};
}

double vertex_error(const DTransform& a, const DTransform& b, double d) {
  double e = 0.0;
  const DVec3 axes[3] = {{d, 0, 0}, {0, d, 0}, {0, 0, d}};
  for (const DVec3& v : axes) {
    const DVec3 p = point(a, v), q = point(b, v);
    e = std::max(e, std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z)));
  }
  return e;
}

void to_object(const Skeleton& s, const Transform* local, std::vector<DTransform>& out) {
  out.resize(s.joint_count());
  for (uint32_t j = 0; j < s.joint_count(); ++j) {
    const int32_t p = s.parents[j];
    out[j] = p < 0 ? qmath::widen(local[j]) : qmath::compose(out[size_t(p)], qmath::widen(local[j]));
  }
}

}  // namespace

double joint_error(const Transform& raw_object, const Transform& lossy_object, float shell_distance) {
  return vertex_error(qmath::widen(raw_object), qmath::widen(lossy_object), shell_distance);
}

void pose_error(const Skeleton& skeleton, const std::vector<JointError>& settings, const Transform* raw_local,
                const Transform* lossy_local, double* errors) {
  std::vector<DTransform> a, b;
  to_object(skeleton, raw_local, a);
  to_object(skeleton, lossy_local, b);
  for (uint32_t j = 0; j < skeleton.joint_count(); ++j) errors[j] = vertex_error(a[j], b[j], settings[j].shell_distance);
}

ErrorReport measure_error(const Clip& raw, const PoseSource& lossy, bool midpoints) {
  const uint32_t n = raw.joint_count();
  ErrorReport r;
  std::vector<double> all;
  std::vector<Transform> raw_pose(n), lossy_pose(n);
  std::vector<double> errors(n);
  uint64_t within = 0;
  const uint32_t steps = midpoints && raw.frame_count > 1 ? 2 * raw.frame_count - 1 : raw.frame_count;
  all.reserve(size_t(steps) * n);
  for (uint32_t i = 0; i < steps; ++i) {
    const bool mid = midpoints && (i & 1u);
    const double frame = midpoints ? i * 0.5 : double(i);
    const double t = frame / raw.sample_rate;
    if (mid)
      sample_local(raw, t, Wrap::Clamp, raw_pose.data());
    else
      std::copy_n(&raw.at(uint32_t(frame), 0), n, raw_pose.data());
    lossy(t, lossy_pose.data());
    pose_error(raw.skeleton, raw.joint_error, raw_pose.data(), lossy_pose.data(), errors.data());
    for (uint32_t j = 0; j < n; ++j) {
      const double e = errors[j];
      all.push_back(e);
      if (e <= raw.joint_error[j].threshold) ++within;
      if (e > r.max || all.size() == 1) {
        r.max = e;
        r.worst_joint = j;
        r.worst_time = t;
        r.worst_at_midpoint = mid;
      }
    }
  }
  r.joint_samples = all.size();
  if (!all.empty()) {
    const size_t rank = size_t(std::ceil(0.99 * double(all.size())));
    std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(rank - 1), all.end());
    r.p99 = all[rank - 1];
    r.pct_within = 100.0 * double(within) / double(all.size());
  }
  r.bound_held = within == r.joint_samples;
  return r;
}

double mesh_error(const SkinnedMesh& mesh, const Skeleton& skeleton, const Transform* raw_local,
                  const Transform* lossy_local) {
  std::vector<DTransform> a, b;
  to_object(skeleton, raw_local, a);
  to_object(skeleton, lossy_local, b);
  // Skinning matrix per joint: object transform (as a 3x4 matrix) times inverse bind.
  auto skin = [&](const std::vector<DTransform>& obj, std::vector<double>& m) {
    m.assign(size_t(skeleton.joint_count()) * 12, 0.0);
    for (uint32_t j = 0; j < skeleton.joint_count(); ++j) {
      const DTransform& x = obj[j];
      double w[12];  // columns of the joint's object matrix, then its translation
      const DVec3 cx = qmath::rotate(x.q, {x.s.x, 0, 0}), cy = qmath::rotate(x.q, {0, x.s.y, 0}),
                  cz = qmath::rotate(x.q, {0, 0, x.s.z});
      const DVec3 cols[4] = {cx, cy, cz, x.t};
      for (int c = 0; c < 4; ++c) w[c * 3] = cols[c].x, w[c * 3 + 1] = cols[c].y, w[c * 3 + 2] = cols[c].z;
      const auto& ib = mesh.inverse_bind[j];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) {
          double v = 0.0;
          for (int k = 0; k < 4; ++k) v += w[k * 3 + r] * ib[size_t(c * 4 + k)];
          m[size_t(j) * 12 + size_t(c * 3 + r)] = v;
        }
    }
  };
  std::vector<double> ma, mb;
  skin(a, ma);
  skin(b, mb);
  double worst = 0.0;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3& p = mesh.positions[v];
    double pa[3] = {0, 0, 0}, pb[3] = {0, 0, 0};
    for (int i = 0; i < 4; ++i) {
      const float wt = mesh.weights[v][size_t(i)];
      if (wt == 0.0f) continue;
      const double* A = &ma[size_t(mesh.joints[v][size_t(i)]) * 12];
      const double* B = &mb[size_t(mesh.joints[v][size_t(i)]) * 12];
      for (int r = 0; r < 3; ++r) {
        pa[r] += wt * (A[r] * p.x + A[3 + r] * p.y + A[6 + r] * p.z + A[9 + r]);
        pb[r] += wt * (B[r] * p.x + B[3 + r] * p.y + B[6 + r] * p.z + B[9 + r]);
      }
    }
    worst = std::max(worst, std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                                      (pa[2] - pb[2]) * (pa[2] - pb[2])));
  }
  return worst;
}

}  // namespace animz
