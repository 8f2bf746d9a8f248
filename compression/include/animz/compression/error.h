// animz compression: measuring a lossy clip against its raw one with the error metric (metric.h), and the true
// displacement of a skinned mesh's vertices. All arithmetic is double.
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/mesh.h>
#include <animz/compression/metric.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace animz::offline {

// ACL's metric for one joint (MetricKind::Joint): the largest displacement (metres) of three virtual vertices at
// shell_distance along its local axes, given its raw and lossy object-space transforms. Cost: a few dozen flops.
double joint_error(const Transform& raw_object, const Transform& lossy_object, float shell_distance);

// Per-joint errors (metres) with MetricKind::Joint from settings, of a lossy local pose against a raw one;
// errors must hold joint_count values. Cost: O(joints). (Metric::pose_error does this for any metric.)
void pose_error(const Skeleton& skeleton, const std::vector<JointError>& settings, const Transform* raw_local,
                const Transform* lossy_local, double* errors);

struct ErrorReport {
  MetricKind metric = MetricKind::Joint;
  double max = 0.0;            // metres
  double p99 = 0.0;            // metres, nearest rank over every joint-sample
  double pct_within = 100.0;   // share of joint-samples at or below their joint's threshold
  uint32_t worst_joint = 0;
  double worst_time = 0.0;     // seconds
  bool worst_at_midpoint = false;
  uint64_t joint_samples = 0;
  bool bound_held = true;      // every joint-sample at or below its threshold
  // Metres: the largest joint error at each time measured, in order (every frame, and each midpoint between two
  // when midpoints were measured: step i is at i / (2 * sample_rate) seconds then, else i / sample_rate).
  std::vector<double> step_max;
  // With a mesh: the largest displacement of a skinned vertex (linear blend skinning, every frame and midpoint).
  bool has_mesh = false;
  double mesh_max = 0.0;       // metres
  uint32_t mesh_worst_vertex = 0;
  uint32_t mesh_worst_joint = 0;  // the vertex's most weighted joint
  double mesh_worst_time = 0.0;   // seconds
};

// Lossy pose at time t (seconds), local space, into out (joint_count transforms).
using PoseSource = std::function<void(double t, Transform* out)>;

// Measures lossy against raw with `metric` at every frame and, when midpoints is set, halfway between adjacent
// frames (raw interpolated as playback does); with a mesh, also every vertex's skinned displacement. Cost:
// O(steps x (joints + metric points + mesh vertices)), one PoseSource call per time; memory O(steps x joints).
ErrorReport measure_error(const Clip& raw, const Metric& metric, const PoseSource& lossy, bool midpoints,
                          const SkinnedMesh* mesh = nullptr);
// The same with MetricKind::Joint from raw.joint_error.
ErrorReport measure_error(const Clip& raw, const PoseSource& lossy, bool midpoints);

// Largest displacement (metres) of any vertex of the mesh skinned (linear blend) by the raw and the lossy pose;
// worst_vertex (if given) gets its index. Cost: O(vertices x 4 + joints).
double mesh_error(const SkinnedMesh& mesh, const Skeleton& skeleton, const Transform* raw_local,
                  const Transform* lossy_local, uint32_t* worst_vertex = nullptr);

}  // namespace animz::offline
