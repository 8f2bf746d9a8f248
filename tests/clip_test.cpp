// The clip model (clip.h): skeleton look-up, default error settings, validation, sampling and the hierarchy.
#include <animz/compression/clip.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "test_data.h"

using namespace animz;
using namespace animz::offline;

namespace {

constexpr double kPi = 3.14159265358979323846;

Quat axis_angle(double x, double y, double z, double angle) {
  const double n = std::sqrt(x * x + y * y + z * z), s = std::sin(angle / 2) / n;
  return {float(x * s), float(y * s), float(z * s), float(std::cos(angle / 2))};
}

Transform tr(Quat q, Vec3 t, Vec3 s = {1, 1, 1}) { return {q, t, s}; }

// A 3-joint chain root -> mid -> tip, 4 frames at 10 Hz, every value distinct.
Clip chain_clip() {
  Clip c;
  c.name = "chain";
  c.skeleton.names = {"root", "mid", "tip"};
  c.skeleton.parents = {-1, 0, 1};
  c.skeleton.rest = {tr({}, {0, 1, 0}), tr({}, {0.5f, 0, 0}), tr({}, {0.25f, 0, 0})};
  c.sample_rate = 10.0f;
  c.frame_count = 4;
  for (uint32_t f = 0; f < c.frame_count; ++f)
    for (uint32_t j = 0; j < 3; ++j)
      c.samples.push_back(tr(axis_angle(0, 0, 1, 0.1 * (f + 1) * (j + 1)), {float(f), float(j), 0.5f * float(f)},
                             {1, 1, 1}));
  c.joint_error = default_joint_error(c.skeleton);
  return c;
}

// Runs validate() and returns the message it threw ("" when it did not throw).
std::string validate_message(const Clip& c) {
  try {
    validate(c, "test.clip");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

void check_near(const Vec3& a, const Vec3& b, double eps = 1e-6) {
  CHECK(a.x == doctest::Approx(b.x).epsilon(eps).scale(1.0));
  CHECK(a.y == doctest::Approx(b.y).epsilon(eps).scale(1.0));
  CHECK(a.z == doctest::Approx(b.z).epsilon(eps).scale(1.0));
}

// q and -q are the same rotation.
void check_near(const Quat& a, const Quat& b, double eps = 1e-6) {
  const double dot = double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z + double(a.w) * b.w;
  CHECK(std::fabs(dot) == doctest::Approx(1.0).epsilon(eps));
}

}  // namespace

TEST_CASE("Skeleton::find and joint_count") {
  const Clip c = chain_clip();
  CHECK(c.skeleton.joint_count() == 3);
  CHECK(c.joint_count() == 3);
  CHECK(c.skeleton.find("root") == 0);
  CHECK(c.skeleton.find("tip") == 2);
  CHECK(c.skeleton.find("Tip") == -1);
  CHECK(c.skeleton.find("") == -1);
  CHECK(Skeleton{}.find("root") == -1);
}

TEST_CASE("Clip::duration, at and raw_bytes") {
  Clip c = chain_clip();
  CHECK(c.duration() == doctest::Approx(0.3));
  CHECK(c.raw_bytes() == 4u * 3u * 40u);
  CHECK(c.at(2, 1).translation.x == 2.0f);
  CHECK(c.at(2, 1).translation.y == 1.0f);
  c.at(3, 2).translation.z = 9.0f;
  CHECK(c.samples[3 * 3 + 2].translation.z == 9.0f);
  c.frame_count = 1;
  CHECK(c.duration() == 0.0f);
  c.frame_count = 0;
  CHECK(c.duration() == 0.0f);
  CHECK(c.raw_bytes() == 0);
}

TEST_CASE("default_joint_error: defaults, high-accuracy joints and unknown names") {
  const Clip c = chain_clip();
  const std::vector<JointError> d = default_joint_error(c.skeleton);
  REQUIRE(d.size() == 3);
  for (const JointError& e : d) {
    CHECK(e.shell_distance == 0.03f);
    CHECK(e.threshold == 0.0001f);
  }
  const std::vector<JointError> h = default_joint_error(c.skeleton, {"tip"});
  CHECK(h[0].shell_distance == 0.03f);
  CHECK(h[1].shell_distance == 0.03f);
  CHECK(h[2].shell_distance == kHighAccuracyShellDistance);
  CHECK(h[2].threshold == 0.0001f);
  try {
    default_joint_error(c.skeleton, {"mid", "sword"});
    FAIL("an unknown high-accuracy joint must throw");
  } catch (const Error& e) {
    CHECK(contains(e.what(), "sword"));
  }
}

TEST_CASE("validate accepts a good clip and skeleton") {
  const Clip c = chain_clip();
  CHECK_NOTHROW(validate(c, "chain"));
  CHECK_NOTHROW(validate(c.skeleton, "chain"));
  // A rotation within the 1e-3 tolerance of unit length passes; so does a 1-frame clip.
  Clip d = c;
  d.at(1, 1).rotation = {0, 0, 0, 1.0009f};
  CHECK(validate_message(d).empty());
  d.frame_count = 1;
  d.samples.resize(3);
  CHECK(validate_message(d).empty());
}

TEST_CASE("validate rejects a bad skeleton, naming the clip and the joint") {
  SUBCASE("no joints") {
    Clip c = chain_clip();
    c.skeleton = Skeleton{};
    c.samples.clear();
    c.joint_error.clear();
    CHECK(contains(validate_message(c), "test.clip"));
    CHECK_THROWS_AS(validate(Skeleton{}, "s"), Error);
  }
  SUBCASE("arrays disagree") {
    Clip c = chain_clip();
    c.skeleton.parents.pop_back();
    CHECK(contains(validate_message(c), "test.clip"));
    Clip d = chain_clip();
    d.skeleton.rest.push_back({});
    CHECK(!validate_message(d).empty());
  }
  SUBCASE("a parent listed after its child, a self-parent and a parent below -1") {
    Clip c = chain_clip();
    c.skeleton.parents = {-1, 2, 0};
    const std::string m = validate_message(c);
    CHECK(contains(m, "mid"));
    CHECK(contains(m, "test.clip"));
    c.skeleton.parents = {-1, 1, 1};
    CHECK(contains(validate_message(c), "mid"));
    c.skeleton.parents = {-1, 0, -2};
    CHECK(contains(validate_message(c), "tip"));
    c.skeleton.parents = {0, 0, 1};  // the first joint cannot have a parent
    CHECK(contains(validate_message(c), "root"));
  }
  SUBCASE("several roots are allowed") {
    Clip c = chain_clip();
    c.skeleton.parents = {-1, -1, 0};
    CHECK(validate_message(c).empty());
  }
  SUBCASE("a duplicate name") {
    Clip c = chain_clip();
    c.skeleton.names[2] = "root";
    CHECK(contains(validate_message(c), "root"));
  }
  SUBCASE("a non-finite or non-unit rest pose") {
    Clip c = chain_clip();
    c.skeleton.rest[1].translation.y = std::numeric_limits<float>::quiet_NaN();
    CHECK(contains(validate_message(c), "mid"));
    c = chain_clip();
    c.skeleton.rest[2].scale.z = std::numeric_limits<float>::infinity();
    CHECK(contains(validate_message(c), "tip"));
    c = chain_clip();
    c.skeleton.rest[2].rotation = {0, 0, 0, 0.9f};
    CHECK(contains(validate_message(c), "tip"));
    c = chain_clip();
    c.skeleton.rest[0].rotation = {0, 0, 0, 0};
    CHECK(contains(validate_message(c), "root"));
  }
}

TEST_CASE("validate rejects bad clip settings and samples, naming the joint and frame") {
  SUBCASE("sample rate") {
    for (float rate : {0.0f, -30.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
      Clip c = chain_clip();
      c.sample_rate = rate;
      CAPTURE(rate);
      CHECK(contains(validate_message(c), "test.clip"));
    }
  }
  SUBCASE("no frames") {
    Clip c = chain_clip();
    c.frame_count = 0;
    c.samples.clear();
    CHECK(!validate_message(c).empty());
  }
  SUBCASE("sample count") {
    Clip c = chain_clip();
    c.samples.pop_back();
    CHECK(!validate_message(c).empty());
    c = chain_clip();
    c.frame_count = 5;
    CHECK(!validate_message(c).empty());
  }
  SUBCASE("error settings") {
    Clip c = chain_clip();
    c.joint_error.pop_back();
    CHECK(!validate_message(c).empty());
    for (float bad : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
      CAPTURE(bad);
      c = chain_clip();
      c.joint_error[1].threshold = bad;
      CHECK(contains(validate_message(c), "mid"));
      c = chain_clip();
      c.joint_error[2].shell_distance = bad;
      CHECK(contains(validate_message(c), "tip"));
    }
  }
  SUBCASE("a NaN or infinite sample") {
    Clip c = chain_clip();
    c.at(2, 1).translation.x = std::numeric_limits<float>::quiet_NaN();
    std::string m = validate_message(c);
    CHECK(contains(m, "mid"));
    CHECK(contains(m, "frame 2"));
    c = chain_clip();
    c.at(3, 0).scale.y = -std::numeric_limits<float>::infinity();
    m = validate_message(c);
    CHECK(contains(m, "root"));
    CHECK(contains(m, "frame 3"));
    c = chain_clip();
    c.at(0, 2).rotation.w = std::numeric_limits<float>::quiet_NaN();
    CHECK(contains(validate_message(c), "frame 0"));
  }
  SUBCASE("a non-unit sample rotation") {
    Clip c = chain_clip();
    c.at(1, 2).rotation = {0, 0, 0.5f, 0.5f};
    const std::string m = validate_message(c);
    CHECK(contains(m, "tip"));
    CHECK(contains(m, "frame 1"));
    c = chain_clip();
    c.at(1, 2).rotation = {0, 0, 0, 1.01f};
    CHECK(!validate_message(c).empty());
  }
}

TEST_CASE("sample_local: exact frames, linear blends and clamping") {
  const Clip c = chain_clip();
  std::vector<Transform> out(3);
  for (uint32_t f = 0; f < c.frame_count; ++f) {
    sample_local(c, f / 10.0, Wrap::Clamp, out.data());
    for (uint32_t j = 0; j < 3; ++j) {
      check_near(out[j].translation, c.at(f, j).translation);
      check_near(out[j].rotation, c.at(f, j).rotation);
    }
  }
  // A quarter of the way from frame 1 to frame 2: translation lerps; rotation about one axis nlerps to an angle
  // close to the lerped angle (nlerp of a 0.1 rad step is within 1e-4 rad of slerp).
  sample_local(c, 0.125, Wrap::Clamp, out.data());
  check_near(out[1].translation, {1.25f, 1.0f, 0.625f});
  const double angle = 2 * std::atan2(double(out[2].rotation.z), double(out[2].rotation.w));
  CHECK(angle == doctest::Approx(0.1 * 2.25 * 3).epsilon(1e-4));
  // Before the start and after the end: the first and the last frame.
  sample_local(c, -1.0, Wrap::Clamp, out.data());
  check_near(out[0].translation, c.at(0, 0).translation);
  sample_local(c, 100.0, Wrap::Clamp, out.data());
  check_near(out[2].translation, c.at(3, 2).translation);
  sample_local(c, c.duration(), Wrap::Clamp, out.data());
  check_near(out[2].translation, c.at(3, 2).translation);
}

TEST_CASE("sample_local: Loop wraps and blends the last frame into the first") {
  const Clip c = chain_clip();
  std::vector<Transform> out(3);
  // Period = frame_count / rate = 0.4 s. Halfway between frame 3 (t = 0.3) and frame 0 (t = 0.4).
  sample_local(c, 0.35, Wrap::Loop, out.data());
  check_near(out[0].translation, {1.5f, 0.0f, 0.75f});
  // A whole period later or earlier is the same pose.
  std::vector<Transform> again(3);
  sample_local(c, 0.35 + 0.4 * 3, Wrap::Loop, again.data());
  check_near(again[0].translation, out[0].translation, 1e-5);
  sample_local(c, 0.35 - 0.4 * 2, Wrap::Loop, again.data());
  check_near(again[0].translation, out[0].translation, 1e-5);
  // t = period is frame 0.
  sample_local(c, 0.4, Wrap::Loop, out.data());
  check_near(out[1].translation, c.at(0, 1).translation);
  sample_local(c, -0.1, Wrap::Loop, out.data());  // = t 0.3: the last frame
  check_near(out[1].translation, c.at(3, 1).translation, 1e-5);
}

TEST_CASE("sample_local: rotations blend on the shortest path") {
  Clip c = chain_clip();
  // Frame 1 of the root holds the negated quaternion of frame 0's rotation turned 0.2 rad further: the blend must
  // not pass through the long way round (where the halfway point would be ~180 degrees off).
  const Quat a = axis_angle(0, 1, 0, 0.3), b = axis_angle(0, 1, 0, 0.5);
  c.at(0, 0).rotation = a;
  c.at(1, 0).rotation = {-b.x, -b.y, -b.z, -b.w};
  std::vector<Transform> out(3);
  sample_local(c, 0.05, Wrap::Clamp, out.data());
  check_near(out[0].rotation, axis_angle(0, 1, 0, 0.4), 1e-6);
  const Quat& r = out[0].rotation;
  CHECK(double(r.x) * r.x + double(r.y) * r.y + double(r.z) * r.z + double(r.w) * r.w == doctest::Approx(1.0));
}

TEST_CASE("local_to_object: qvv composition of rotation, translation and scale") {
  Skeleton s;
  s.names = {"root", "child", "grandchild", "other_root"};
  s.parents = {-1, 0, 1, -1};
  s.rest.resize(4);
  std::vector<Transform> local(4), object(4);
  // Root: at (1, 2, 3), turned 90 degrees about z, scaled (2, 3, 4).
  local[0] = tr(axis_angle(0, 0, 1, kPi / 2), {1, 2, 3}, {2, 3, 4});
  // Child: (1, 0, 0) from the root, turned 90 degrees about x, scale 0.5.
  local[1] = tr(axis_angle(1, 0, 0, kPi / 2), {1, 0, 0}, {0.5f, 0.5f, 0.5f});
  // Grandchild: (0, 1, 0) from the child, no rotation.
  local[2] = tr({}, {0, 1, 0});
  local[3] = tr(axis_angle(0, 1, 0, 1.0), {7, 8, 9}, {1, 2, 1});
  local_to_object(s, local.data(), object.data());

  // Roots are their own local transform.
  check_near(object[0].translation, {1, 2, 3});
  check_near(object[3].translation, {7, 8, 9});
  check_near(object[3].rotation, local[3].rotation);
  check_near(object[3].scale, {1, 2, 1});
  // child.t = root.t + Rz90(root.s * (1, 0, 0)) = (1, 2, 3) + Rz90(2, 0, 0) = (1, 4, 3).
  check_near(object[1].translation, {1, 4, 3});
  // Rotations compose (Rz90 * Rx90); scales multiply per axis, whatever the rotations.
  {
    const Quat p = local[0].rotation, q = local[1].rotation;
    const Quat pq{p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y, p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x,
                  p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w, p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z};
    check_near(object[1].rotation, pq);
  }
  check_near(object[1].scale, {1.0f, 1.5f, 2.0f});
  // grandchild.t = child.t + R_child(child.s * (0, 1, 0)) with R_child = Rz90 Rx90, child.s = (1, 1.5, 2):
  // (0, 1.5, 0) -Rx90-> (0, 0, 1.5) -Rz90-> (0, 0, 1.5); so (1, 4, 4.5).
  check_near(object[2].translation, {1, 4, 4.5f});
  check_near(object[2].scale, {1.0f, 1.5f, 2.0f});
}
