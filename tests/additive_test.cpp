// Additive clips end to end (docs/additive.md): made from real characters (the CGE knight's Attack relative to
// its Idle's first frame; CMU 01_03 relative to its own first frame), compressed with the error bounded over the
// base, decoded, and applied by the runtime's AdditiveJob over the base they were made from (within 0.1 mm,
// joint metric and the knight's mesh), at weights 0, 0.5 and 1, and over another clip (Walk, 01_01); bad input.
#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/compression/import.h>
#include <animz/runtime/additive.h>
#include <animz/runtime/clip_sampler.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "codec_test_util.h"

using namespace animz;
using namespace animz::offline;
using namespace animz::test;

namespace {

constexpr double kBound = 0.0001;  // metres: the default threshold, 0.1 mm

const Clip& knight(const char* name) {
  for (const Clip& c : clips_of(kKnight))
    if (c.name == name) return c;
  FAIL("the knight has no clip " << name);
  return clips_of(kKnight)[0];
}

// An additive clip compressed over `base`, with its decoder.
struct Compressed {
  std::vector<std::byte> bytes;
  ClipView view;
  ClipSampler sampler;
  CompressStats stats;
  Compressed(const Clip& additive, std::span<const Transform> base, const SkinnedMesh* mesh = nullptr) {
    CompressSettings s;
    s.additive_base = base;
    s.mesh = mesh;
    bytes = compress(additive, s, &stats);
    REQUIRE(ClipView::open(bytes, view) == Status::Ok);
    REQUIRE(view.additive());
    REQUIRE(sampler.init(view) == Status::Ok);
  }
  // The decoded additive pose at t, applied over under(t) with weight w.
  PoseSource over(std::function<void(double, Transform*)> under, float w) {
    return [this, under, w](double t, Transform* out) {
      const uint32_t n = view.joint_count();
      std::vector<Transform> add(n), base(n);
      REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, add) == Status::Ok);
      under(t, base.data());
      REQUIRE(AdditiveJob{base, add, w, std::span<Transform>(out, n)}.run() == Status::Ok);
    };
  }
};

// The raw additive clip applied over under(t) with weight w, at every frame of `additive`: the clip a player
// would see with no compression at all.
Clip applied_raw(const Clip& additive, const std::function<void(double, Transform*)>& under, float w) {
  Clip out = additive;
  out.additive = false;
  const uint32_t n = additive.joint_count();
  std::vector<Transform> base(n);
  for (uint32_t f = 0; f < additive.frame_count; ++f) {
    under(f / double(additive.sample_rate), base.data());
    const std::span<Transform> frame(&out.at(f, 0), n);
    REQUIRE(AdditiveJob{base, std::span<const Transform>(&additive.at(f, 0), n), w, frame}.run() == Status::Ok);
  }
  return out;
}

std::function<void(double, Transform*)> still(const std::vector<Transform>& pose) {
  return [&pose](double, Transform* out) { std::copy(pose.begin(), pose.end(), out); };
}

std::function<void(double, Transform*)> playing(const Clip& clip) {
  return [&clip](double t, Transform* out) { sample_local(clip, t, Wrap::Loop, out); };
}

}  // namespace

TEST_CASE("AdditiveJob: weight 0 is the base, weight 1 is base * additive, in place, bad arguments refused") {
  const Clip& walk = knight("Walk");
  const uint32_t n = walk.joint_count();
  const std::span<const Transform> base(&walk.at(3, 0), n), add(&walk.at(20, 0), n);
  std::vector<Transform> out(n);
  REQUIRE(AdditiveJob{base, add, 0.0f, out}.run() == Status::Ok);
  for (uint32_t j = 0; j < n; ++j) {
    CHECK(out[j].rotation.x == base[j].rotation.x);
    CHECK(out[j].rotation.w == base[j].rotation.w);
    CHECK(out[j].translation.y == base[j].translation.y);
    CHECK(out[j].scale.z == base[j].scale.z);
  }
  REQUIRE(AdditiveJob{base, add, 1.0f, out}.run() == Status::Ok);
  for (uint32_t j = 0; j < n; ++j) {
    // base.r * additive.r (Hamilton product), translations added, scales multiplied.
    const Quat& a = base[j].rotation;
    Quat b = add[j].rotation;  // the job turns by the unit rotation (importers allow a little off unit length)
    const double len = std::sqrt(double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z + double(b.w) * b.w);
    b = {float(b.x / len), float(b.y / len), float(b.z / len), float(b.w / len)};
    const double x = double(a.w) * b.x + double(a.x) * b.w + double(a.y) * b.z - double(a.z) * b.y;
    const double w = double(a.w) * b.w - double(a.x) * b.x - double(a.y) * b.y - double(a.z) * b.z;
    const double sign = b.w < 0 ? -1.0 : 1.0;  // the job takes the shortest path
    CHECK(std::fabs(out[j].rotation.x - sign * x) < 1e-6);
    CHECK(std::fabs(out[j].rotation.w - sign * w) < 1e-6);
    CHECK(out[j].translation.x == doctest::Approx(double(base[j].translation.x) + add[j].translation.x).epsilon(1e-6));
    CHECK(out[j].scale.y == doctest::Approx(double(base[j].scale.y) * add[j].scale.y).epsilon(1e-6));
  }
  // Half weight turns half way: the angle of the applied delta is half the full one.
  std::vector<Transform> half(n), identity(n);
  REQUIRE(AdditiveJob{identity, add, 0.5f, half}.run() == Status::Ok);
  for (uint32_t j = 0; j < n; ++j) {
    const double full = 2 * std::acos(std::min(1.0, std::fabs(double(add[j].rotation.w))));
    const double got = 2 * std::acos(std::min(1.0, std::fabs(double(half[j].rotation.w))));
    CHECK(got == doctest::Approx(full / 2).epsilon(1e-3).scale(1e-3));
  }
  // In place over the base gives what a separate output gets.
  std::vector<Transform> in_place(base.begin(), base.end());
  REQUIRE(AdditiveJob{in_place, add, 1.0f, in_place}.run() == Status::Ok);
  CHECK(std::memcmp(in_place.data(), out.data(), n * sizeof(Transform)) == 0);

  const std::vector<Transform> before = out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float w : {nan, -0.01f, 1.01f, std::numeric_limits<float>::infinity()}) {
    CAPTURE(w);
    CHECK(AdditiveJob{base, add, w, out}.validate() == Status::BadArgument);
    CHECK(AdditiveJob{base, add, w, out}.run() == Status::BadArgument);
  }
  CHECK(AdditiveJob{base, add.first(n - 1), 1.0f, out}.run() == Status::BadArgument);
  CHECK(AdditiveJob{base, add, 1.0f, std::span<Transform>(out).first(n - 1)}.run() == Status::BadArgument);
  CHECK(AdditiveJob{{}, {}, 1.0f, {}}.run() == Status::BadArgument);
  // An output shifted by one joint over an input would read what it has already written.
  std::vector<Transform> shifted(n + 1);
  CHECK(AdditiveJob{std::span<const Transform>(shifted).first(n), add, 1.0f, std::span<Transform>(shifted).last(n)}.run() ==
        Status::BadArgument);
  CHECK(std::memcmp(before.data(), out.data(), n * sizeof(Transform)) == 0);  // untouched on failure
}

TEST_CASE("knight: Attack relative to Idle's first frame, over Idle, within 0.1 mm (joint metric and mesh)") {
  const Clip& attack = knight("Attack");
  const Clip& idle = knight("Idle");
  check_same_skeleton(attack.skeleton, idle.skeleton, "Idle");
  const std::vector<Transform> base = base_pose(idle, 0.0, "Idle@0");
  const Clip additive = make_additive(attack, base, "Idle@0");
  REQUIRE(additive.additive);

  // Applied exactly (no compression), the additive reproduces the clip.
  const Clip exact = applied_raw(additive, still(base), 1.0f);
  double worst = 0;
  for (size_t i = 0; i < exact.samples.size(); ++i) {
    const Quat& q = attack.samples[i].rotation;
    const double len = std::sqrt(double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z + double(q.w) * q.w);
    const double dot = (exact.samples[i].rotation.x * q.x + exact.samples[i].rotation.y * q.y +
                        exact.samples[i].rotation.z * q.z + exact.samples[i].rotation.w * q.w) / len;
    worst = std::max(worst, 1.0 - std::fabs(dot));  // the same rotation up to sign and length
    worst = std::max(worst, double(std::fabs(exact.samples[i].translation.x - attack.samples[i].translation.x)));
    worst = std::max(worst, double(std::fabs(exact.samples[i].scale.z - attack.samples[i].scale.z)));
  }
  CHECK(worst < 1e-6);

  {
    // Measured as a pose of its own (no base given), the additive is bounded in the wrong space.
    Compressed alone(additive, {});
    const Metric metric(attack.skeleton, attack.joint_error, MetricKind::Joint);
    const ErrorReport r = measure_error(attack, metric, alone.over(still(base), 1.0f), true, nullptr);
    MESSAGE("knight Attack additive bounded on its own, applied over Idle@0: max " << r.max * 1000 << " mm");
    CHECK(r.max > kBound);  // why CompressSettings::additive_base exists (1.7 mm measured)
  }
  const std::optional<SkinnedMesh>& mesh = import_file(kKnight).mesh;
  REQUIRE(mesh.has_value());
  for (bool on_mesh : {false, true}) {
    CAPTURE(on_mesh);
    Compressed c(additive, base, on_mesh ? &*mesh : nullptr);
    CHECK(c.stats.max_error <= kBound);
    const Metric metric(attack.skeleton, attack.joint_error, on_mesh ? MetricKind::Mesh : MetricKind::Joint,
                        on_mesh ? &*mesh : nullptr);
    // Against the original Attack itself, at every frame and midpoint.
    const ErrorReport r = measure_error(attack, metric, c.over(still(base), 1.0f), true, on_mesh ? &*mesh : nullptr);
    MESSAGE("knight Attack over Idle@0 (" << std::string(on_mesh ? "mesh" : "joint") << " metric): " << c.bytes.size()
                                          << " bytes, max " << r.max * 1000 << " mm, mesh " << r.mesh_max * 1000 << " mm");
    CHECK(r.max <= kBound);
    CHECK(r.bound_held);
    if (on_mesh) CHECK(r.mesh_max <= kBound);

    // Weight 0 is the base itself at every time.
    std::vector<Transform> pose(base.size());
    c.over(still(base), 0.0f)(0.4, pose.data());
    for (size_t j = 0; j < base.size(); ++j) CHECK(pose[j].rotation.y == base[j].rotation.y);
    // Half weight: the decoded additive against the raw one, both applied at 0.5.
    const Clip half = applied_raw(additive, still(base), 0.5f);
    const ErrorReport h = measure_error(half, metric, c.over(still(base), 0.5f), false, nullptr);
    MESSAGE("  at weight 0.5: max " << h.max * 1000 << " mm");
    CHECK(h.max <= kBound);
  }
}

TEST_CASE("knight: the Attack additive over Walk (a base it was not made from) and the plain clip's size") {
  const Clip& attack = knight("Attack");
  const Clip& walk = knight("Walk");
  const std::vector<Transform> base = base_pose(knight("Idle"), 0.0, "Idle@0");
  const Clip additive = make_additive(attack, base, "Idle@0");
  Compressed c(additive, base);
  const std::vector<std::byte> plain = compress(attack);
  MESSAGE("knight Attack: additive " << c.bytes.size() << " bytes, plain " << plain.size() << " bytes");
  const Metric metric(attack.skeleton, attack.joint_error, MetricKind::Joint);
  for (float w : {0.5f, 1.0f}) {
    CAPTURE(w);
    const Clip raw = applied_raw(additive, playing(walk), w);
    const ErrorReport r = measure_error(raw, metric, c.over(playing(walk), w), false, nullptr);
    MESSAGE("  over Walk at weight " << w << ": max " << r.max * 1000 << " mm (joint " << r.worst_joint << ")");
    // Not bounded by construction (the bound is for the base it was made over); it stays within a few times it.
    CHECK(r.max <= 4 * kBound);
  }
}

TEST_CASE("CMU 01_03 relative to its own first frame, over it and over 01_01") {
  const Clip clip = frames(clip_of(kBvh0103), 0, kSanitized ? 120 : 600);
  const Clip& other = clip_of(kBvh0101);
  check_same_skeleton(clip.skeleton, other.skeleton, "01_01");  // one subject: the same skeleton
  const std::vector<Transform> base = base_pose(clip, 0.0, "01_03@0");
  const Clip additive = make_additive(clip, base, "01_03@0");
  Compressed c(additive, base);
  const std::vector<std::byte> plain = compress(clip);
  const Metric metric(clip.skeleton, clip.joint_error, MetricKind::Joint);
  const ErrorReport r = measure_error(clip, metric, c.over(still(base), 1.0f), true, nullptr);
  MESSAGE("CMU 01_03 (" << clip.frame_count << " frames) over its frame 0: additive " << c.bytes.size()
                        << " bytes, plain " << plain.size() << ", max " << r.max * 1000 << " mm");
  CHECK(r.max <= kBound);
  const Clip raw = applied_raw(additive, playing(other), 1.0f);
  const ErrorReport o = measure_error(raw, metric, c.over(playing(other), 1.0f), false, nullptr);
  MESSAGE("  over 01_01: max " << o.max * 1000 << " mm");
  CHECK(o.max <= 4 * kBound);
}

TEST_CASE("additive bad input: another skeleton, a zero-scale base, a base of the wrong size, no additive flag") {
  const Clip& attack = knight("Attack");
  const Clip& cmu = clip_of(kBvh0101);
  CHECK_THROWS_WITH_AS(check_same_skeleton(attack.skeleton, cmu.skeleton, "01_01.bvh"),
                       doctest::Contains("01_01.bvh: the base has 31 joints, the clip 51"), Error);
  Skeleton renamed = attack.skeleton;
  renamed.names[7] = "not_" + renamed.names[7];
  CHECK_THROWS_WITH_AS(check_same_skeleton(attack.skeleton, renamed, "other.gltf"),
                       doctest::Contains("other.gltf: joint 7 of the base is 'not_"), Error);
  std::vector<Transform> base = base_pose(knight("Idle"), 0.0, "Idle");
  CHECK_THROWS_WITH_AS(make_additive(attack, std::span<const Transform>(base).first(50), "Idle"),
                       doctest::Contains("50 transforms, the clip 51 joints"), Error);
  std::vector<Transform> flat = base;
  flat[4].scale.y = 0.0f;
  CHECK_THROWS_WITH_AS(make_additive(attack, flat, "Idle"), doctest::Contains("zero scale"), Error);
  flat[4].scale.y = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH_AS(make_additive(attack, flat, "Idle"), doctest::Contains("NaN or infinite"), Error);
  CHECK_THROWS_WITH_AS(base_pose(knight("Idle"), std::nan(""), "Idle@nan"), doctest::Contains("not a finite"), Error);

  CompressSettings s;
  s.additive_base = base;
  CHECK_THROWS_WITH_AS(compress(attack, s), doctest::Contains("not additive"), Error);
  const Clip additive = make_additive(attack, base, "Idle");
  s.additive_base = std::span<const Transform>(base).first(10);
  CHECK_THROWS_WITH_AS(compress(additive, s), doctest::Contains("10 transforms"), Error);
  std::vector<Transform> nan_base = base;
  nan_base[2].rotation.x = std::numeric_limits<float>::quiet_NaN();
  s.additive_base = nan_base;
  CHECK_THROWS_WITH_AS(compress(additive, s), doctest::Contains("additive base"), Error);
}
