// animz compression: the error metric. A joint's error is the largest object-space displacement of three
// virtual vertices placed at its shell distance along its local x, y and z axes (ACL's published metric). It
// sees the whole hierarchy and scale. All arithmetic is double.
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/import.h>

#include <cstdint>
#include <functional>

namespace animz {

// Error in metres of one joint, given its raw and lossy object-space transforms. Cost: a few dozen flops.
double joint_error(const Transform& raw_object, const Transform& lossy_object, float shell_distance);

// Per-joint errors (metres) of a lossy local pose against a raw one; errors must hold joint_count values.
// Cost: O(joints).
void pose_error(const Skeleton& skeleton, const std::vector<JointError>& settings, const Transform* raw_local,
                const Transform* lossy_local, double* errors);

struct ErrorReport {
  double max = 0.0;            // metres
  double p99 = 0.0;            // metres, nearest rank over every joint-sample
  double pct_within = 100.0;   // share of joint-samples at or below their joint's threshold
  uint32_t worst_joint = 0;
  double worst_time = 0.0;     // seconds
  bool worst_at_midpoint = false;
  uint64_t joint_samples = 0;
  bool bound_held = true;      // every joint-sample at or below its threshold
};

// Lossy pose at time t (seconds), local space, into out (joint_count transforms).
using PoseSource = std::function<void(double t, Transform* out)>;

// Measures lossy against raw at every frame and, when midpoints is set, halfway between adjacent frames (raw
// interpolated as playback does). Cost: O(frames x joints), one PoseSource call per time.
ErrorReport measure_error(const Clip& raw, const PoseSource& lossy, bool midpoints);

// Largest displacement (metres) of any vertex of the mesh skinned (linear blend) by the raw and the lossy pose.
// Cost: O(vertices x 4 + joints).
double mesh_error(const SkinnedMesh& mesh, const Skeleton& skeleton, const Transform* raw_local,
                  const Transform* lossy_local);

}  // namespace animz
