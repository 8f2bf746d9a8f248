#include <animz/compression/error.h>

#include <algorithm>
#include <cmath>

#include "metric_eval.h"

namespace animz::offline {

using codec::DTransform;
using codec::DVec3;

double joint_error(const Transform& raw_object, const Transform& lossy_object, float shell_distance) {
  const double d = shell_distance;
  const Metric::Point shell[3] = {{d, 0, 0, 1}, {0, d, 0, 1}, {0, 0, d, 1}};
  return std::sqrt(codec::max_error_sq(qmath::widen(raw_object), qmath::widen(lossy_object), shell));
}

void pose_error(const Skeleton& skeleton, const std::vector<JointError>& settings, const Transform* raw_local,
                const Transform* lossy_local, double* errors) {
  Metric(skeleton, settings, MetricKind::Joint).pose_error(skeleton, raw_local, lossy_local, errors);
}

ErrorReport measure_error(const Clip& raw, const PoseSource& lossy, bool midpoints) {
  return measure_error(raw, Metric(raw.skeleton, raw.joint_error, MetricKind::Joint), lossy, midpoints);
}

ErrorReport measure_error(const Clip& raw, const Metric& metric, const PoseSource& lossy, bool midpoints,
                          const SkinnedMesh* mesh) {
  const uint32_t n = raw.joint_count();
  ErrorReport r;
  r.metric = metric.kind();
  r.has_mesh = mesh != nullptr;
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
    metric.pose_error(raw.skeleton, raw_pose.data(), lossy_pose.data(), errors.data());
    r.step_max.push_back(n ? *std::max_element(errors.begin(), errors.end()) : 0.0);
    for (uint32_t j = 0; j < n; ++j) {
      const double e = errors[j];
      all.push_back(e);
      if (e <= metric.threshold(j)) ++within;
      if (e > r.max || all.size() == 1) {
        r.max = e;
        r.worst_joint = j;
        r.worst_time = t;
        r.worst_at_midpoint = mid;
      }
    }
    if (mesh) {
      uint32_t v = 0;
      const double e = mesh_error(*mesh, raw.skeleton, raw_pose.data(), lossy_pose.data(), &v);
      if (e > r.mesh_max || i == 0) {
        r.mesh_max = e;
        r.mesh_worst_vertex = v;
        r.mesh_worst_time = t;
        if (v < mesh->positions.size()) r.mesh_worst_joint = mesh->main_joint(v);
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
                  const Transform* lossy_local, uint32_t* worst_vertex) {
  const uint32_t n = skeleton.joint_count();
  std::vector<DTransform> a(n), b(n);
  codec::compose_all(skeleton.parents, [&](uint32_t k) { return qmath::widen(raw_local[k]); }, a.data(), true);
  codec::compose_all(skeleton.parents, [&](uint32_t k) { return qmath::widen(lossy_local[k]); }, b.data(), true);
  std::vector<double> scratch;
  return codec::mesh_error_object(mesh, a.data(), b.data(), n, worst_vertex, scratch);
}

namespace codec {

double mesh_error_object(const SkinnedMesh& mesh, const DTransform* raw_object, const DTransform* lossy_object,
                         uint32_t n, uint32_t* worst_vertex, std::vector<double>& scratch) {
  // Skinning matrix per joint: object transform (as a 3x4 matrix) times inverse bind; raw's in the first half of
  // scratch, lossy's in the second, then their difference (all a vertex's displacement needs) over raw's.
  scratch.resize(size_t(n) * 24);
  double* const ma = scratch.data();
  double* const mb = ma + size_t(n) * 12;
  auto skin = [&](const DTransform* obj, double* m) {
    for (uint32_t j = 0; j < n; ++j) {
      const codec::Placement x = codec::placement(obj[j]);
      double w[12];  // columns of the joint's object matrix (rotation times scale), then its translation
      for (int c = 0; c < 3; ++c) {
        const double s = c == 0 ? x.s.x : c == 1 ? x.s.y : x.s.z;
        for (int r = 0; r < 3; ++r) w[c * 3 + r] = x.m[c * 3 + r] * s;
      }
      w[9] = x.t.x, w[10] = x.t.y, w[11] = x.t.z;
      const auto& ib = mesh.inverse_bind[j];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) {
          double v = 0.0;
          for (int k = 0; k < 4; ++k) v += w[k * 3 + r] * ib[size_t(c * 4 + k)];
          m[size_t(j) * 12 + size_t(c * 3 + r)] = v;
        }
    }
  };
  skin(raw_object, ma);
  skin(lossy_object, mb);
  for (size_t i = 0; i < size_t(n) * 12; ++i) ma[i] -= mb[i];
  double worst = 0.0, worst_sq = 0.0;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3& p = mesh.positions[v];
    double d[3] = {0, 0, 0};
    mesh.for_each_influence(v, [&](uint16_t joint, float weight) {
      const double wt = weight;
      if (wt == 0.0 || joint >= n) return;
      const double* D = &ma[size_t(joint) * 12];
      for (int r = 0; r < 3; ++r) d[r] += wt * (D[r] * p.x + D[3 + r] * p.y + D[6 + r] * p.z + D[9 + r]);
    });
    // sqrt is monotonic: a square no larger than the worst's cannot have a larger root, so only a larger one
    // takes the root (the same vertex and figure as comparing roots throughout).
    const double sq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(sq > worst_sq)) continue;
    const double e = std::sqrt(sq);
    if (e > worst) {
      worst = e, worst_sq = sq;
      if (worst_vertex) *worst_vertex = uint32_t(v);
    }
  }
  return worst;
}

}  // namespace codec

}  // namespace animz::offline
