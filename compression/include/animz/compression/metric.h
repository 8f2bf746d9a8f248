// animz compression: the error metric. One object answers "how far did this joint's points move" for the
// classification, the bit-rate search, the compressor's verification, `animz verify` and every report.
//
// Every metric is a set of points per joint, fixed in the joint's local space (its bind space for a mesh). A
// joint's error is the largest object-space displacement of its points between the raw and the lossy pose,
// each point's displacement multiplied by its factor (the total skin weight of its vertex, 1 for virtual
// vertices). All arithmetic is double.
//
// Why a mesh metric bounds the mesh: linear blend skinning moves a vertex v by sum_i w_i (A_i - B_i) p_i, where
// p_i is v in joint i's bind space and A_i, B_i are that joint's raw and lossy object transforms. Its length is at
// most sum_i w_i |(A_i - B_i) p_i|, which is at most the total weight times the largest of the joints' errors.
// So when every joint's error is within the threshold, every vertex is.
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/mesh.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace animz::offline {

enum class MetricKind : uint8_t {
  Auto,    // Mesh when a mesh is given, otherwise Joint
  Joint,   // ACL's metric: three virtual vertices at each joint's shell distance along its local x, y and z axes, in
           // the joint's own units (multiplied by its accumulated scale). The default without a mesh.
  Vertex,  // the same three virtual vertices, with the shell distance in object-space metres whatever the joints'
           // scales (the rest pose's accumulated scale is divided out)
  Mesh,    // every skinned vertex of the mesh, in the bind space of each joint that moves it. Joints that skin
           // nothing (rig controls, IK poles, sockets) keep the Vertex metric's virtual vertices instead;
           // high-accuracy joints (shell kHighAccuracyShellDistance) also keep virtual vertices at 1 m in object
           // space.
};

// "joint", "vertex", "mesh" ("auto" for Auto).
const char* metric_name(MetricKind kind);

// Checks a mesh against the skeleton it skins: one inverse bind matrix per joint, finite; as many joint and
// weight sets as positions; finite positions; weights finite and in [0, 1]; joints of weighted influences in the
// skeleton. Throws Error naming `what` (the mesh's file) and the vertex. Safe for untrusted input; O(vertices).
void validate(const SkinnedMesh& mesh, const Skeleton& skeleton, const std::string& what);

// The mesh of one skeleton (`from`, e.g. a glTF character's) for another with the same joint names (`to`, e.g. a
// BVH or sjson of that character): joint indices and inverse bind matrices follow the names. Joints of `to` that
// `from` lacks get identity matrices and skin nothing. Validates the mesh against `from`; throws Error naming
// `what` if a joint that skins a vertex is missing from `to`, or if no name matches. Cost: O(vertices + joints).
SkinnedMesh fit_mesh(const SkinnedMesh& mesh, const Skeleton& from, const Skeleton& to, const std::string& what);

class Metric {
 public:
  struct Point {
    double x = 0, y = 0, z = 0;  // joint-local (bind) space
    double factor = 1;           // the displacement counts this many times (a vertex's total weight)
  };

  Metric() = default;
  // Builds the metric for a skeleton: thresholds and shell distances from settings (one per joint). A mesh is
  // required for Mesh and selects it under Auto. Checks the mesh against the skeleton (inverse_bind per joint,
  // joint indices, finite positions and matrices, weights finite and in [0, 1]) and throws Error naming `what`
  // (the mesh's file) and the vertex. Cost: O(vertices x 4 log) once; memory 32 bytes per (vertex, influence).
  Metric(const Skeleton& skeleton, const std::vector<JointError>& settings, MetricKind kind = MetricKind::Auto,
         const SkinnedMesh* mesh = nullptr, const std::string& what = "mesh");

  MetricKind kind() const { return kind_; }
  uint32_t joint_count() const { return uint32_t(threshold_.size()); }
  // Metres.
  double threshold(uint32_t joint) const { return threshold_[joint]; }
  // Every point of a joint (a mesh joint: one per distinct vertex it moves), for verification.
  std::span<const Point> points(uint32_t joint) const {
    return {all_.data() + all_first_[joint], all_first_[joint + 1] - all_first_[joint]};
  }
  // The few points the bit-rate search measures: the joint's extreme points along 26 directions and its farthest
  // point (at most 27, all of them when fewer), with the largest factor. They bound every point to within a small
  // margin that the compressor's verification over points() closes (docs/codec.md measures it).
  std::span<const Point> search_points(uint32_t joint) const {
    return {search_.data() + search_first_[joint], search_first_[joint + 1] - search_first_[joint]};
  }
  size_t point_count() const { return all_.size(); }
  size_t search_point_count() const { return search_.size(); }

  // Per-joint errors (metres, over points()) of a lossy local pose against a raw one, both composed to object
  // space in double. errors holds joint_count values. Cost: O(joints + points).
  void pose_error(const Skeleton& skeleton, const Transform* raw_local, const Transform* lossy_local,
                  double* errors) const;
  // Error (metres, over points()) of one joint given its raw and lossy object transforms. Cost: O(its points).
  double joint_error(uint32_t joint, const Transform& raw_object, const Transform& lossy_object) const;

 private:
  MetricKind kind_ = MetricKind::Joint;
  std::vector<double> threshold_;
  std::vector<Point> all_, search_;
  std::vector<size_t> all_first_{0}, search_first_{0};
};

}  // namespace animz::offline
