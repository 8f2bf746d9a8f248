#include <animz/compression/metric.h>

#include <algorithm>
#include <cmath>

#include "metric_eval.h"

namespace animz::offline {

using codec::DTransform;

const char* metric_name(MetricKind kind) {
  switch (kind) {
    case MetricKind::Auto: return "auto";
    case MetricKind::Joint: return "joint";
    case MetricKind::Vertex: return "vertex";
    case MetricKind::Mesh: return "mesh";
  }
  return "?";
}

namespace {

using Point = Metric::Point;

void add_shell(std::vector<Point>& out, double dx, double dy, double dz) {
  out.push_back({dx, 0, 0, 1});
  out.push_back({0, dy, 0, 1});
  out.push_back({0, 0, dz, 1});
}

// The rest pose's accumulated scale per joint, to turn object-space shell distances into joint-local ones.
std::vector<qmath::DVec3> rest_scale(const Skeleton& s) {
  std::vector<DTransform> object(s.joint_count());
  codec::compose_all(s.parents, [&](uint32_t k) { return qmath::widen(s.rest[k]); }, object.data(), true);
  std::vector<qmath::DVec3> out(object.size());
  for (size_t j = 0; j < object.size(); ++j) out[j] = object[j].s;
  return out;
}

double local_distance(double d, double scale) { return std::fabs(scale) > 1e-12 ? d / std::fabs(scale) : d; }

// The search's subset of one joint's points: extreme along 26 directions (the cube's faces, edges and corners)
// and the farthest from the joint, each with the joint's largest factor. |(A - B) p| is convex in p, so its
// maximum over the points lies on their hull; these are hull points spread around it.
void reduce(std::span<const Point> pts, std::vector<Point>& out) {
  if (pts.size() <= 27) {
    out.insert(out.end(), pts.begin(), pts.end());
    return;
  }
  double factor = 0.0;
  for (const Point& p : pts) factor = std::max(factor, p.factor);
  std::vector<size_t> pick;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        if (!dx && !dy && !dz) continue;
        size_t best = 0;
        double top = -INFINITY;
        for (size_t i = 0; i < pts.size(); ++i) {
          const double d = dx * pts[i].x + dy * pts[i].y + dz * pts[i].z;
          if (d > top) top = d, best = i;
        }
        pick.push_back(best);
      }
  size_t far = 0;
  double top = -1.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double d = pts[i].x * pts[i].x + pts[i].y * pts[i].y + pts[i].z * pts[i].z;
    if (d > top) top = d, far = i;
  }
  pick.push_back(far);
  std::sort(pick.begin(), pick.end());
  pick.erase(std::unique(pick.begin(), pick.end()), pick.end());
  for (size_t i : pick) out.push_back({pts[i].x, pts[i].y, pts[i].z, factor});
}

}  // namespace

void validate(const SkinnedMesh& m, const Skeleton& skeleton, const std::string& what) {
  const uint32_t n = skeleton.joint_count();
  const size_t v_count = m.positions.size();
  if (m.inverse_bind.size() != n)
    throw Error(what + ": the mesh has inverse bind matrices for " + std::to_string(m.inverse_bind.size()) +
                " joints, the skeleton has " + std::to_string(n));
  if (m.joints.size() != v_count || m.weights.size() != v_count)
    throw Error(what + ": the mesh has " + std::to_string(v_count) + " positions but " +
                std::to_string(m.joints.size()) + " joint and " + std::to_string(m.weights.size()) + " weight sets");
  for (uint32_t j = 0; j < n; ++j)
    for (float x : m.inverse_bind[j])
      if (!std::isfinite(x))
        throw Error(what + ": the inverse bind matrix of joint '" + skeleton.names[j] + "' is not finite");
  if (!m.influence_first.empty()) {
    if (m.influence_first.size() != v_count + 1 || m.influence_first[0] != 0 ||
        m.influence_first.back() != m.influences.size())
      throw Error(what + ": the mesh's influence list does not cover its " + std::to_string(v_count) + " vertices");
    for (size_t v = 0; v < v_count; ++v)
      if (m.influence_first[v + 1] < m.influence_first[v])
        throw Error(what + ": vertex " + std::to_string(v) + " has a negative count of influences");
  } else if (!m.influences.empty()) {
    throw Error(what + ": the mesh has influences but no influence_first");
  }
  for (size_t v = 0; v < v_count; ++v) {
    const Vec3& p = m.positions[v];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw Error(what + ": vertex " + std::to_string(v) + " has a position that is not finite");
    auto check = [&](uint16_t joint, float w) {
      if (!(w >= 0.0f && w <= 1.0001f))
        throw Error(what + ": vertex " + std::to_string(v) + " has weight " + std::to_string(w) +
                    " (weights must be in [0, 1])");
      if (w > 0.0f && joint >= n)
        throw Error(what + ": vertex " + std::to_string(v) + " is skinned to joint " + std::to_string(joint) +
                    ", the skeleton has " + std::to_string(n) + " joints");
    };
    for (size_t i = 0; i < 4; ++i) check(m.joints[v][i], m.weights[v][i]);
    m.for_each_influence(v, check);
  }
}

SkinnedMesh fit_mesh(const SkinnedMesh& mesh, const Skeleton& from, const Skeleton& to, const std::string& what) {
  validate(mesh, from, what);
  if (from.names == to.names && from.parents == to.parents) return mesh;
  std::vector<int32_t> map(from.joint_count(), -1);
  bool any = false;
  for (uint32_t j = 0; j < from.joint_count(); ++j) {
    map[j] = to.find(from.names[j]);
    any |= map[j] >= 0;
  }
  if (!any) throw Error(what + ": no joint of the mesh's skeleton has a name in the clip's skeleton");
  SkinnedMesh out = mesh;
  out.inverse_bind.assign(to.joint_count(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
  for (uint32_t j = 0; j < from.joint_count(); ++j)
    if (map[j] >= 0) out.inverse_bind[size_t(map[j])] = mesh.inverse_bind[j];
  auto mapped = [&](uint16_t joint, float weight, size_t v) -> uint16_t {
    if (weight == 0.0f) return 0;
    const int32_t k = map[joint];
    if (k < 0)
      throw Error(what + ": joint '" + from.names[joint] + "' skins vertex " + std::to_string(v) +
                  " but the clip's skeleton has no joint of that name");
    return uint16_t(k);
  };
  for (size_t v = 0; v < mesh.joints.size(); ++v) {
    for (size_t i = 0; i < 4; ++i) out.joints[v][i] = mapped(mesh.joints[v][i], mesh.weights[v][i], v);
    if (!mesh.influence_first.empty())
      for (uint32_t k = mesh.influence_first[v]; k < mesh.influence_first[v + 1]; ++k)
        out.influences[k].joint = mapped(mesh.influences[k].joint, mesh.influences[k].weight, v);
  }
  return out;
}

Metric::Metric(const Skeleton& skeleton, const std::vector<JointError>& settings, MetricKind kind,
               const SkinnedMesh* mesh, const std::string& what) {
  const uint32_t n = skeleton.joint_count();
  if (settings.size() != n)
    throw Error(what + ": " + std::to_string(settings.size()) + " joint error settings for " + std::to_string(n) +
                " joints");
  if (kind == MetricKind::Auto) kind = mesh ? MetricKind::Mesh : MetricKind::Joint;
  if (kind == MetricKind::Mesh && !mesh) throw Error(what + ": the mesh metric needs a mesh");
  kind_ = kind;
  threshold_.resize(n);
  for (uint32_t j = 0; j < n; ++j) threshold_[j] = settings[j].threshold;

  std::vector<std::vector<Point>> per(n);
  const std::vector<qmath::DVec3> scale = kind == MetricKind::Joint ? std::vector<qmath::DVec3>() : rest_scale(skeleton);
  // The virtual vertices at joint j's shell distance in object-space metres.
  auto object_shell = [&](uint32_t j) {
    const double d = settings[j].shell_distance;
    add_shell(per[j], local_distance(d, scale[j].x), local_distance(d, scale[j].y), local_distance(d, scale[j].z));
  };
  for (uint32_t j = 0; j < n; ++j) {
    const double d = settings[j].shell_distance;
    if (kind == MetricKind::Joint)
      add_shell(per[j], d, d, d);
    else if (kind == MetricKind::Vertex || settings[j].shell_distance == kHighAccuracyShellDistance)
      object_shell(j);
  }
  if (kind == MetricKind::Mesh) {
    const SkinnedMesh& m = *mesh;
    validate(m, skeleton, what);
    const size_t v_count = m.positions.size();
    std::vector<std::vector<Point>> mesh_points(n);
    for (size_t v = 0; v < v_count; ++v) {
      const Vec3& p = m.positions[v];
      double total = 0.0;
      m.for_each_influence(v, [&](uint16_t, float w) { total += w; });
      // A vertex without weight skins to the origin in every pose: it never moves.
      if (total == 0.0) continue;
      m.for_each_influence(v, [&](uint16_t joint, float w) {
        if (w == 0.0f) return;
        const auto& b = m.inverse_bind[joint];
        const double x = p.x, y = p.y, z = p.z;
        mesh_points[joint].push_back({b[0] * x + b[4] * y + b[8] * z + b[12], b[1] * x + b[5] * y + b[9] * z + b[13],
                                      b[2] * x + b[6] * y + b[10] * z + b[14], total});
      });
    }
    // A joint that skins nothing moves no vertex, yet an engine may attach a prop to it or solve IK from it (rig
    // controls, poles, sockets): it keeps the vertex metric's shell, so it is held as the vertex metric holds it
    // rather than not at all. Its children's points would mostly hold a parent of skinning joints, but not always
    // (points on a line through it, or children whose errors cancel its own); on the characters docs/codec.md
    // measures, those shells cost no byte.
    for (uint32_t j = 0; j < n; ++j)
      if (mesh_points[j].empty() && per[j].empty()) object_shell(j);  // high-accuracy joints have theirs already
    for (uint32_t j = 0; j < n; ++j) {
      std::vector<Point>& pts = mesh_points[j];
      // One point per position (seams and shared corners repeat them), with the largest factor.
      std::sort(pts.begin(), pts.end(), [](const Point& a, const Point& b) {
        return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z != b.z ? a.z < b.z : a.factor > b.factor;
      });
      pts.erase(std::unique(pts.begin(), pts.end(),
                            [](const Point& a, const Point& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }),
                pts.end());
      per[j].insert(per[j].end(), pts.begin(), pts.end());
    }
  }
  for (uint32_t j = 0; j < n; ++j) {
    all_.insert(all_.end(), per[j].begin(), per[j].end());
    all_first_.push_back(all_.size());
    reduce(per[j], search_);
    search_first_.push_back(search_.size());
  }
}

void Metric::pose_error(const Skeleton& skeleton, const Transform* raw_local, const Transform* lossy_local,
                        double* errors) const {
  const uint32_t n = skeleton.joint_count();
  std::vector<DTransform> a(n), b(n);
  codec::compose_all(skeleton.parents, [&](uint32_t k) { return qmath::widen(raw_local[k]); }, a.data(), true);
  codec::compose_all(skeleton.parents, [&](uint32_t k) { return qmath::widen(lossy_local[k]); }, b.data(), true);
  for (uint32_t j = 0; j < n; ++j) errors[j] = std::sqrt(codec::max_error_sq(a[j], b[j], points(j)));
}

double Metric::joint_error(uint32_t joint, const Transform& raw_object, const Transform& lossy_object) const {
  return std::sqrt(codec::max_error_sq(qmath::widen(raw_object), qmath::widen(lossy_object), points(joint)));
}

}  // namespace animz::offline
