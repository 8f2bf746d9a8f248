// The error metric (error.h) against hand-computed cases: virtual vertices at the shell distance, the whole
// hierarchy, scale, the report's statistics, and skinned-mesh displacement.
#include <animz/compression/error.h>

#include <cmath>
#include <vector>

#include "test_data.h"

using namespace animz;
using namespace animz::offline;

namespace {

constexpr double kPi = 3.14159265358979323846;

Quat about_z(double angle) { return {0.0f, 0.0f, float(std::sin(angle / 2)), float(std::cos(angle / 2))}; }
Quat about_x(double angle) { return {float(std::sin(angle / 2)), 0.0f, 0.0f, float(std::cos(angle / 2))}; }

// The angle of a float quaternion about z, as the metric sees it (double arithmetic on the stored floats).
double angle_of(const Quat& q) { return 2.0 * std::atan2(double(q.z), double(q.w)); }

// root -> child at (L, 0, 0), both at the rest pose in the raw clip.
constexpr float kL = 0.4f;
Skeleton chain() {
  Skeleton s;
  s.names = {"root", "child"};
  s.parents = {-1, 0};
  s.rest = {Transform{}, Transform{{}, {kL, 0, 0}, {1, 1, 1}}};
  return s;
}

// A 1-joint clip of `frames` frames at 10 Hz whose translation x is `x(frame)`.
template <typename F>
Clip line_clip(uint32_t frames, F x) {
  Clip c;
  c.name = "line";
  c.skeleton.names = {"j"};
  c.skeleton.parents = {-1};
  c.skeleton.rest = {Transform{}};
  c.sample_rate = 10.0f;
  c.frame_count = frames;
  for (uint32_t f = 0; f < frames; ++f) c.samples.push_back(Transform{{}, {float(x(f)), 0, 0}, {1, 1, 1}});
  c.joint_error = default_joint_error(c.skeleton);
  return c;
}

}  // namespace

TEST_CASE("joint_error: identical transforms have no error") {
  const Transform t{about_x(0.7), {1, -2, 3}, {1.5f, 0.5f, 2.0f}};
  CHECK(joint_error(t, t, 0.03f) == 0.0);
  CHECK(joint_error(Transform{}, Transform{}, 1.0f) == 0.0);
}

TEST_CASE("joint_error: a translation moves every vertex by its length") {
  const Transform raw{about_x(0.3), {1, 1, 1}, {1, 1, 1}};
  Transform lossy = raw;
  lossy.translation = {1.0f, 1.003f, 0.996f};  // (0, 0.003, -0.004): 5 mm
  const double expect = std::hypot(double(1.003f) - 1.0, double(0.996f) - 1.0);
  CHECK(joint_error(raw, lossy, 0.03f) == doctest::Approx(expect).epsilon(1e-9));
  CHECK(joint_error(raw, lossy, 1.0f) == doctest::Approx(expect).epsilon(1e-9));
}

TEST_CASE("joint_error: a rotation error of theta moves the shell vertices by 2 d sin(theta / 2)") {
  // About z, the x and y vertices move by the chord 2 d sin(theta / 2); the z vertex stays on the axis.
  for (double theta : {1e-4, 0.01, 0.5, kPi / 2, kPi}) {
    for (float d : {0.03f, 1.0f}) {
      CAPTURE(theta);
      CAPTURE(d);
      const Transform raw{}, lossy{about_z(theta), {}, {1, 1, 1}};
      const double expect = 2.0 * double(d) * std::sin(angle_of(lossy.rotation) / 2);
      CHECK(joint_error(raw, lossy, d) == doctest::Approx(expect).epsilon(1e-7));
    }
  }
  // q and -q are the same rotation: no error.
  const Quat q = about_x(1.0);
  const Transform a{q, {}, {1, 1, 1}}, b{{-q.x, -q.y, -q.z, -q.w}, {}, {1, 1, 1}};
  CHECK(joint_error(a, b, 0.03f) == doctest::Approx(0.0).scale(1e-12).epsilon(1e-12));
}

TEST_CASE("joint_error: scale moves the vertices along their axes") {
  const Transform raw{};
  // x scale 1.1 against 1: the x vertex moves by 0.1 d, the others not at all.
  Transform lossy{};
  lossy.scale = {1.1f, 1.0f, 1.0f};
  CHECK(joint_error(raw, lossy, 0.5f) == doctest::Approx(0.5 * (double(1.1f) - 1.0)).epsilon(1e-9));
  // The largest axis wins: z scale 0.7 moves the z vertex by 0.3 d.
  lossy.scale = {1.1f, 1.0f, 0.7f};
  CHECK(joint_error(raw, lossy, 0.5f) == doctest::Approx(0.5 * (1.0 - double(0.7f))).epsilon(1e-9));
  // Scale on a rotated joint: the vertices move along the rotated axes, by the same amounts.
  const Transform rraw{about_z(0.8), {3, 0, 0}, {1, 1, 1}};
  Transform rlossy = rraw;
  rlossy.scale = {1.0f, 1.2f, 1.0f};
  CHECK(joint_error(rraw, rlossy, 0.1f) == doctest::Approx(0.1 * (double(1.2f) - 1.0)).epsilon(1e-7));
}

TEST_CASE("pose_error: a root rotation error moves the child by its distance from the root") {
  const Skeleton s = chain();
  std::vector<JointError> settings(2);
  settings[0].shell_distance = 0.03f;
  settings[1].shell_distance = 0.05f;
  const double theta = 0.01;  // rad
  const Transform raw[2] = {s.rest[0], s.rest[1]};
  const Transform lossy[2] = {Transform{about_z(theta), {}, {1, 1, 1}}, s.rest[1]};
  double errors[2] = {-1, -1};
  pose_error(s, settings, raw, lossy, errors);
  const double chord = 2.0 * std::sin(angle_of(lossy[0].rotation) / 2);
  // Root: its own shell (3 cm) swings by the chord.
  CHECK(errors[0] == doctest::Approx(0.03 * chord).epsilon(1e-6));
  // Child: its x vertex at (L + d, 0, 0) is the farthest from the rotation axis: (L + d) * chord.
  CHECK(errors[1] == doctest::Approx((double(kL) + 0.05) * chord).epsilon(1e-6));
  // The same error in the child itself only moves the child's shell.
  const Transform lossy2[2] = {s.rest[0], Transform{about_z(theta), {kL, 0, 0}, {1, 1, 1}}};
  pose_error(s, settings, raw, lossy2, errors);
  CHECK(errors[0] == 0.0);
  CHECK(errors[1] == doctest::Approx(0.05 * chord).epsilon(1e-6));
}

TEST_CASE("pose_error: a root translation error moves every joint by the same amount") {
  const Skeleton s = chain();
  const std::vector<JointError> settings(2);
  const Transform raw[2] = {s.rest[0], s.rest[1]};
  const Transform lossy[2] = {Transform{{}, {0, 0.0002f, 0}, {1, 1, 1}}, s.rest[1]};
  double errors[2];
  pose_error(s, settings, raw, lossy, errors);
  CHECK(errors[0] == doctest::Approx(double(0.0002f)).epsilon(1e-9));
  CHECK(errors[1] == doctest::Approx(double(0.0002f)).epsilon(1e-9));
}

TEST_CASE("pose_error: a parent's scale scales the child's offset and shell") {
  const Skeleton s = chain();
  std::vector<JointError> settings(2);
  settings[0].shell_distance = 0.1f;
  settings[1].shell_distance = 0.1f;
  const Transform raw[2] = {s.rest[0], s.rest[1]};
  // Root scale 2: the child's origin moves from L to 2L, and its shell doubles: the x vertex goes from
  // L + d to 2 (L + d). The root's own x vertex moves by d.
  const Transform lossy[2] = {Transform{{}, {}, {2, 2, 2}}, s.rest[1]};
  double errors[2];
  pose_error(s, settings, raw, lossy, errors);
  CHECK(errors[0] == doctest::Approx(0.1).epsilon(1e-7));
  CHECK(errors[1] == doctest::Approx(double(kL) + 0.1).epsilon(1e-7));
  // Non-uniform scale (1, 3, 1) on the root: the child lies along x, so its origin does not move; its y vertex
  // goes from d to 3d.
  const Transform lossy_y[2] = {Transform{{}, {}, {1, 3, 1}}, s.rest[1]};
  pose_error(s, settings, raw, lossy_y, errors);
  CHECK(errors[0] == doctest::Approx(0.2).epsilon(1e-7));
  CHECK(errors[1] == doctest::Approx(0.2).epsilon(1e-7));
  // The same scale with the root turned 90 degrees about z in both poses: qvv scales the local offset before
  // rotating it, so the child's offset (L, 0, 0) stays along the root's unscaled local x and its origin does
  // not move; the error is again its y vertex, d -> 3d.
  const Transform raw_r[2] = {Transform{about_z(kPi / 2), {}, {1, 1, 1}}, s.rest[1]};
  const Transform lossy_r[2] = {Transform{about_z(kPi / 2), {}, {1, 3, 1}}, s.rest[1]};
  pose_error(s, settings, raw_r, lossy_r, errors);
  CHECK(errors[1] == doctest::Approx(0.2).epsilon(1e-6));
}

TEST_CASE("measure_error: a perfect source") {
  const Clip c = line_clip(5, [](uint32_t f) { return 0.1 * f; });
  const PoseSource exact = [&](double t, Transform* out) { sample_local(c, t, Wrap::Clamp, out); };
  const ErrorReport r = measure_error(c, exact, true);
  CHECK(r.max == 0.0);
  CHECK(r.p99 == 0.0);
  CHECK(r.pct_within == 100.0);
  CHECK(r.bound_held);
  CHECK(r.joint_samples == 9);  // 5 frames + 4 midpoints
  const ErrorReport r2 = measure_error(c, exact, false);
  CHECK(r2.joint_samples == 5);
  CHECK(r2.bound_held);
}

TEST_CASE("measure_error: max, p99 (nearest rank), share within, worst joint and time") {
  // Frame f's lossy pose is off by f x 0.01 mm: errors 0, 0.01, ..., 1.00 mm over 101 frames.
  const Clip c = line_clip(101, [](uint32_t) { return 0.0; });
  std::vector<double> times;
  const PoseSource off = [&](double t, Transform* out) {
    times.push_back(t);
    const double frame = std::round(t * 10.0);
    out[0] = Transform{{}, {float(frame * 1e-5), 0, 0}, {1, 1, 1}};
  };
  const ErrorReport r = measure_error(c, off, false);
  REQUIRE(times.size() == 101);
  for (size_t i = 0; i < times.size(); ++i) CHECK(times[i] == doctest::Approx(double(i) / 10.0));
  CHECK(r.joint_samples == 101);
  CHECK(r.max == doctest::Approx(100e-5).epsilon(1e-6));
  CHECK(r.worst_joint == 0);
  CHECK(r.worst_time == doctest::Approx(10.0));
  CHECK_FALSE(r.worst_at_midpoint);
  // Nearest rank: ceil(0.99 x 101) = 100th smallest of 0..100 -> 99 x 0.01 mm.
  CHECK(r.p99 == doctest::Approx(99e-5).epsilon(1e-6));
  // At or below the 0.1 mm threshold: frames 0 to 9 for sure (frame 10 is 1e-4 in float, on the edge).
  CHECK(r.pct_within >= 100.0 * 10 / 101 - 1e-9);
  CHECK(r.pct_within <= 100.0 * 11 / 101 + 1e-9);
  CHECK_FALSE(r.bound_held);

  // A looser threshold holds the bound.
  Clip loose = c;
  loose.joint_error[0].threshold = 0.0011f;
  const ErrorReport r2 = measure_error(loose, off, false);
  CHECK(r2.bound_held);
  CHECK(r2.pct_within == 100.0);
}

TEST_CASE("measure_error: midpoints compare against the raw clip interpolated, as playback does") {
  // Raw translation 0 -> 1 m -> 0 over 3 frames. A source that holds the previous frame (no interpolation) is
  // right at every frame and 0.5 m off at both midpoints.
  const Clip c = line_clip(3, [](uint32_t f) { return f == 1 ? 1.0 : 0.0; });
  const PoseSource step = [&](double t, Transform* out) {
    const uint32_t frame = std::min(uint32_t(std::floor(t * 10.0 + 1e-9)), 2u);
    out[0] = c.at(frame, 0);
  };
  const ErrorReport r = measure_error(c, step, true);
  CHECK(r.joint_samples == 5);
  CHECK(r.max == doctest::Approx(0.5));
  CHECK(r.worst_at_midpoint);
  CHECK(r.worst_time == doctest::Approx(0.05));  // the first of the two equal maxima
  CHECK(r.pct_within == doctest::Approx(60.0));
  CHECK_FALSE(r.bound_held);
  // Without midpoints the same source is perfect.
  const ErrorReport r2 = measure_error(c, step, false);
  CHECK(r2.max == 0.0);
  CHECK(r2.bound_held);
}

TEST_CASE("measure_error: every joint has its own threshold") {
  Clip c;
  c.skeleton = chain();
  c.sample_rate = 30.0f;
  c.frame_count = 2;
  c.samples = {c.skeleton.rest[0], c.skeleton.rest[1], c.skeleton.rest[0], c.skeleton.rest[1]};
  c.joint_error = default_joint_error(c.skeleton);
  c.joint_error[0].threshold = 0.01f;  // 1 cm on the root, 0.1 mm on the child
  // A 0.5 mm root translation error: within the root's bound, over the child's.
  const PoseSource off = [&](double, Transform* out) {
    out[0] = Transform{{}, {0.0005f, 0, 0}, {1, 1, 1}};
    out[1] = c.skeleton.rest[1];
  };
  const ErrorReport r = measure_error(c, off, true);
  CHECK(r.joint_samples == 6);
  CHECK(r.pct_within == doctest::Approx(50.0));
  CHECK_FALSE(r.bound_held);
  CHECK(r.max == doctest::Approx(double(0.0005f)).epsilon(1e-9));
}

TEST_CASE("mesh_error: a hand-made two-bone mesh") {
  const Skeleton s = chain();
  SkinnedMesh m;
  // v0 on the root only at (0, 1, 0); v1 on the child only at (L + 1, 0, 0); v2 half and half at (L, 1, 0).
  m.positions = {{0, 1, 0}, {kL + 1, 0, 0}, {kL, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.joints = {{0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}};
  m.weights = {{1, 0, 0, 0}, {1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}};
  m.indices = {0, 1, 2};
  std::array<float, 16> identity{};
  identity[0] = identity[5] = identity[10] = identity[15] = 1.0f;
  std::array<float, 16> child_bind = identity;
  child_bind[12] = -kL;  // column-major: translation in the last column
  m.inverse_bind = {identity, child_bind};

  const Transform raw[2] = {s.rest[0], s.rest[1]};
  CHECK(mesh_error(m, s, raw, raw) == 0.0);

  SUBCASE("a root rotation swings each vertex by its distance from the axis") {
    const Transform lossy[2] = {Transform{about_z(0.02), {}, {1, 1, 1}}, s.rest[1]};
    const double chord = 2.0 * std::sin(angle_of(lossy[0].rotation) / 2);
    // v1 is the farthest from the z axis: L + 1.
    CHECK(mesh_error(m, s, raw, lossy) == doctest::Approx((double(kL) + 1.0) * chord).epsilon(1e-6));
  }
  SUBCASE("a child rotation moves only the vertices it skins, by their weight") {
    const double phi = 0.1;
    const Transform lossy[2] = {s.rest[0], Transform{about_z(phi), {kL, 0, 0}, {1, 1, 1}}};
    // v1 is 1 m from the child's origin: chord 2 sin(phi / 2). v2 is 1 m from it with half weight: sin(phi / 2).
    const double chord = 2.0 * std::sin(angle_of(lossy[1].rotation) / 2);
    CHECK(mesh_error(m, s, raw, lossy) == doctest::Approx(chord).epsilon(1e-6));
    // Without v1, the half-weighted v2 is the worst.
    SkinnedMesh m2 = m;
    m2.weights[1] = {0, 0, 0, 0};
    m2.weights[1][0] = 1.0f;
    m2.joints[1] = {0, 0, 0, 0};
    CHECK(mesh_error(m2, s, raw, lossy) == doctest::Approx(chord / 2).epsilon(1e-6));
  }
  SUBCASE("a root translation moves every vertex by its length (weights sum to 1)") {
    const Transform lossy[2] = {Transform{{}, {0, 0, 0.001f}, {1, 1, 1}}, s.rest[1]};
    CHECK(mesh_error(m, s, raw, lossy) == doctest::Approx(double(0.001f)).epsilon(1e-9));
  }
  SUBCASE("a root scale error") {
    // Scale 1.5 on the root: v1 goes from L + 1 to 1.5 (L + 1) along x.
    const Transform lossy[2] = {Transform{{}, {}, {1.5f, 1.5f, 1.5f}}, s.rest[1]};
    CHECK(mesh_error(m, s, raw, lossy) == doctest::Approx(0.5 * (double(kL) + 1.0)).epsilon(1e-6));
  }
}
