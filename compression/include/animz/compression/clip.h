// animz compression: the clip model every importer produces and the codec consumes.
// Units are metres and seconds; rotations are unit quaternions; joints are listed parents first.
#pragma once

#include <animz/runtime/format.h>
#include <animz/runtime/transform.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace animz::offline {

// Thrown by importers, validation and the compressor. The message names the file (or clip), where, and what
// is wrong, e.g. "walk.bvh:12: expected OFFSET, found 'CHANNELS'".
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Joint names, parents and rest pose. parents[i] < i, or -1 for a root.
struct Skeleton {
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  std::vector<Transform> rest;  // local rest (bind) pose

  uint32_t joint_count() const { return static_cast<uint32_t>(names.size()); }
  // Index of the joint with that name, or -1.
  int32_t find(const std::string& name) const;
};

// How accurately one joint must be reproduced: the object-space displacement of virtual vertices placed at
// shell_distance along the joint's local x, y and z axes may not exceed threshold.
struct JointError {
  float shell_distance = 0.03f;  // metres: 3 cm, the size of a typical bone's skin
  float threshold = 0.0001f;     // metres: 0.1 mm
};
inline constexpr float kHighAccuracyShellDistance = 1.0f;  // metres: joints that carry cameras, weapons, props

// A float curve of 1 to 4 components sampled at the clip's frames (a morph-target weight, an IK or material
// parameter; docs/scalar_tracks.md). Its default value is 0 in every component.
struct ScalarTrack {
  std::string name;            // glTF morph weights: "<node>/<target name>" (extras.targetNames) or "<node>/<index>"
  uint32_t components = 1;     // 1 to format::kMaxScalarComponents
  float precision = 0.001f;    // the largest error allowed per component, in the track's own units (> 0)
  std::vector<float> values;   // frame-major: values[frame * components + c]
};

// A clip sampled uniformly: frame_count frames at sample_rate Hz (duration (frame_count - 1) / sample_rate).
struct Clip {
  std::string name;
  std::string source;      // the file the clip was imported from (a file name, as the importer was given it)
  double start_time = 0.0;  // seconds: where frame 0 lies on the source's timeline
  bool additive = false;   // an additive clip: sub-tracks equal to the identity are dropped (not the rest pose)
  Skeleton skeleton;
  float sample_rate = 30.0f;
  uint32_t frame_count = 0;
  std::vector<Transform> samples;      // frame-major: samples[frame * joint_count + joint], local space
  std::vector<JointError> joint_error;  // one per joint
  std::vector<ScalarTrack> scalars;     // float curves beside the joints (a clip may have no joint at all)

  uint32_t joint_count() const { return skeleton.joint_count(); }
  float duration() const { return frame_count > 1 ? float(frame_count - 1) / sample_rate : 0.0f; }
  const Transform& at(uint32_t frame, uint32_t joint) const { return samples[size_t(frame) * joint_count() + joint]; }
  Transform& at(uint32_t frame, uint32_t joint) { return samples[size_t(frame) * joint_count() + joint]; }
  // ACL's convention for raw size: 10 float32 per joint per frame, and a float32 per scalar component per frame.
  uint64_t raw_bytes() const {
    uint64_t scalar = 0;
    for (const ScalarTrack& t : scalars) scalar += t.components;
    return uint64_t(frame_count) * (uint64_t(joint_count()) * 40u + scalar * 4u);
  }
};

// Default error settings for every joint, with joints named in high_accuracy at a 1 m shell.
// Throws Error naming any high_accuracy joint the skeleton lacks.
std::vector<JointError> default_joint_error(const Skeleton& skeleton, const std::vector<std::string>& high_accuracy = {});

// The sample rates and durations every importer and validate(Clip) accept: a rate within [kMinSampleRate,
// kMaxSampleRate] Hz and at most kMaxDuration seconds from the first frame to the last (one day). A glTF at
// 1e-30 Hz would otherwise play for 1e30 s. The lowest rate is about one frame per day: two keyframes 2000 s
// apart stay two frames.
inline constexpr double kMinSampleRate = format::kMinSampleRate;
inline constexpr double kMaxSampleRate = format::kMaxSampleRate;
inline constexpr double kMaxDuration = 86400.0;

// Empty when rate (Hz) is within bounds, else the reason, e.g. "sample rate 1e-30 Hz is outside [0.001, 10000] Hz".
std::string sample_rate_problem(double rate);
// Empty when seconds is at most kMaxDuration, else "a duration of 1e+30 s is more than the limit of 86400 s (one day)".
std::string duration_problem(double seconds);

// Checks the skeleton (parents before children, no cycles, unique names, finite unit rest rotations), the rate
// and duration (sample_rate_problem, duration_problem) and every sample (finite, unit quaternions within
// format::kUnitTolerance). Throws Error naming `what` (a file or clip), the joint and frame.
void validate(const Clip& clip, const std::string& what);
void validate(const Skeleton& skeleton, const std::string& what);

enum class Wrap { Clamp, Loop };

// Local pose at time t seconds, linear between frames (nlerp on the shortest path for rotations).
// Loop wraps t into [0, duration + 1/sample_rate) and interpolates the last frame back to the first.
// out must hold joint_count transforms. Cost: O(joints).
void sample_local(const Clip& clip, double t, Wrap wrap, Transform* out);

// Object-space transforms (qvv composition: rotation and translation compose, scale multiplies per axis, as
// ACL's error metric does) from local ones. out may not alias local. Cost: O(joints).
void local_to_object(const Skeleton& skeleton, const Transform* local, Transform* out);

}  // namespace animz::offline
