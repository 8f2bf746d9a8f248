// The error metric (metric.h): its point sets, the mesh bound against an independent skinning, and the cost of
// deep hierarchies.
#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/compression/import.h>
#include <animz/compression/metric.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/inspect.h>
#include <animz/runtime/matrix.h>

#include <algorithm>
#include <array>

#include <cmath>
#include <string>
#include <vector>

#include "gltf_builder.h"
#include "skinning.h"
#include "test_data.h"

using namespace animz;
using namespace animz::offline;

namespace {

// N joints 1 cm apart, each turning a little at every frame: a chain (each the child of the last) or a fan.
Clip hierarchy_clip(uint32_t joints, uint32_t frames, bool chain) {
  Clip clip;
  clip.name = chain ? "chain" : "fan";
  clip.frame_count = frames;
  for (uint32_t j = 0; j < joints; ++j) {
    clip.skeleton.names.push_back("j" + std::to_string(j));
    clip.skeleton.parents.push_back(j == 0 ? -1 : chain ? int32_t(j - 1) : 0);
    clip.skeleton.rest.push_back({{0, 0, 0, 1}, {j == 0 ? 0.0f : 0.01f, 0, 0}, {1, 1, 1}});
  }
  clip.joint_error = default_joint_error(clip.skeleton);
  clip.samples.resize(size_t(frames) * joints);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t j = 0; j < joints; ++j) {
      const float a = 0.01f * float(f) * float(1 + j % 7);
      clip.at(f, j) = {{0, 0, std::sin(a * 0.5f), std::cos(a * 0.5f)}, clip.skeleton.rest[j].translation, {1, 1, 1}};
    }
  return clip;
}

ErrorReport decode_and_measure(const Clip& clip, const std::vector<std::byte>& bytes, const Metric& metric,
                               const SkinnedMesh* mesh = nullptr) {
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view, {}, clip.skeleton.rest) == Status::Ok);
  std::vector<Transform> pose(clip.joint_count());
  return measure_error(
      clip, metric,
      [&](double t, Transform* out) {
        REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, pose) == Status::Ok);
        std::copy(pose.begin(), pose.end(), out);
      },
      true, mesh);
}

}  // namespace

TEST_CASE("hierarchy: a chain past the depth limit is refused at once, one within it compresses within its bound") {
  // 65,535 joints in a chain: the sum of depths is 2.1e9, far past kMaxDepthSum.
  const Clip deep = hierarchy_clip(65535, 2, true);
  try {
    (void)compress(deep);
    FAIL("a 65,535-joint chain was not refused");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("too deep") != std::string::npos);
  }
  // A 300-joint chain (a tail, a rope) compresses, and its bound holds on the decoded file.
  const Clip rope = hierarchy_clip(300, 20, true);
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(rope, {}, &stats);
  const ErrorReport r = decode_and_measure(rope, bytes, Metric(rope.skeleton, rope.joint_error));
  CHECK(r.bound_held);
  CHECK(r.max == doctest::Approx(stats.max_error).epsilon(1e-9));
}

TEST_CASE("hierarchy: a wide fan compresses within its bound") {
  const Clip fan = hierarchy_clip(4000, 3, false);
  const std::vector<std::byte> bytes = compress(fan);
  CHECK(decode_and_measure(fan, bytes, Metric(fan.skeleton, fan.joint_error)).bound_held);
}

namespace {

// Independent of the metric's code: linear blend skinning with the runtime's float matrices (matrix.h).
double skinned_displacement(const SkinnedMesh& mesh, const Skeleton& s, const Transform* raw, const Transform* lossy) {
  const size_t n = s.joint_count();
  std::vector<Mat4> a(n), b(n);
  REQUIRE(local_to_object(std::span(raw, n), s.parents, a) == Status::Ok);
  REQUIRE(local_to_object(std::span(lossy, n), s.parents, b) == Status::Ok);
  auto apply = [](const float* m, const double* p, double* out) {  // column-major 4x4 times (p, 1)
    for (int r = 0; r < 4; ++r) out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r] * p[3];
  };
  double worst = 0.0;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const double p[4] = {mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z, 1.0};
    double pa[3] = {0, 0, 0}, pb[3] = {0, 0, 0};
    for (size_t i = 0; i < 4; ++i) {
      const double w = mesh.weights[v][i];
      if (w == 0.0) continue;
      const uint16_t j = mesh.joints[v][i];
      double bind[4], x[4];
      apply(mesh.inverse_bind[j].data(), p, bind);
      apply(a[j].m, bind, x);
      for (int r = 0; r < 3; ++r) pa[r] += w * x[r];
      apply(b[j].m, bind, x);
      for (int r = 0; r < 3; ++r) pb[r] += w * x[r];
    }
    worst = std::max(worst, std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                                      (pa[2] - pb[2]) * (pa[2] - pb[2])));
  }
  return worst;
}

// Largest independent skinned displacement over every frame and midpoint of the compressed clip.
double max_skinned(const Clip& clip, const SkinnedMesh& mesh, const std::vector<std::byte>& bytes) {
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view, {}, clip.skeleton.rest) == Status::Ok);
  std::vector<Transform> raw(clip.joint_count()), lossy(clip.joint_count());
  double worst = 0.0;
  for (uint32_t step = 0; step + 1 < 2 * clip.frame_count; ++step) {
    const double t = step * 0.5 / clip.sample_rate;
    sample_local(clip, t, Wrap::Clamp, raw.data());
    REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, lossy) == Status::Ok);
    worst = std::max(worst, skinned_displacement(mesh, clip.skeleton, raw.data(), lossy.data()));
  }
  return worst;
}

}  // namespace

TEST_CASE("mesh metric: bounds an independent skinning of a real character, which ACL metric does not") {
  test::require_file(test::kKnight);
  Import im = import_file(test::kKnight);
  REQUIRE(im.mesh);
  const Clip* clip = nullptr;
  for (const Clip& c : im.clips)
    if (c.name == "Damaged") clip = &c;
  REQUIRE(clip);
  CompressSettings mesh_settings;
  mesh_settings.mesh = &*im.mesh;
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(*clip, mesh_settings, &stats);
  CHECK(stats.metric == MetricKind::Mesh);
  const double mesh_max = max_skinned(*clip, *im.mesh, bytes);
  CHECK(mesh_max <= 1e-4 * 1.0001);  // float32 skinning in the test adds ~1e-8 m of noise
  CHECK(mesh_max == doctest::Approx(stats.mesh_max_error).epsilon(0.01));
  // Without the mesh the same clip moves the helmet by millimetres: the test would fail if the metric were off.
  CHECK(max_skinned(*clip, *im.mesh, compress(*clip)) > 1e-3);
}

TEST_CASE("mesh metric: a root scale of 0.01 (a centimetre rig) gives the same bound on the mesh") {
  test::require_file(test::kKnight);
  Import im = import_file(test::kKnight);
  REQUIRE(im.mesh);
  Clip clip = im.clips[0];
  SkinnedMesh mesh = *im.mesh;
  // Roots scaled by 0.01, every other translation by 100, and bind spaces scaled to match: the same world mesh.
  auto centimetres = [&](uint32_t j, Transform& t) {
    if (clip.skeleton.parents[j] < 0) {
      t.scale = {t.scale.x * 0.01f, t.scale.y * 0.01f, t.scale.z * 0.01f};
    } else {
      t.translation = {t.translation.x * 100.0f, t.translation.y * 100.0f, t.translation.z * 100.0f};
    }
  };
  for (uint32_t j = 0; j < clip.joint_count(); ++j) {
    centimetres(j, clip.skeleton.rest[j]);
    for (uint32_t f = 0; f < clip.frame_count; ++f) centimetres(j, clip.at(f, j));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) mesh.inverse_bind[j][size_t(c * 4 + r)] *= 100.0f;
  }
  CompressSettings s;
  s.mesh = &mesh;
  CHECK(max_skinned(clip, mesh, compress(clip, s)) <= 1e-4 * 1.0001);
  // ACL's metric at its 3 cm shell in centimetre units is a 0.3 mm shell: far over on the mesh.
  CHECK(max_skinned(clip, mesh, compress(clip)) > 1e-3);
}

TEST_CASE("mesh metric: weights not summing to 1, unweighted vertices, a joint that skins nothing, bad meshes") {
  Skeleton s;
  s.names = {"root", "arm", "unused"};
  s.parents = {-1, 0, 0};
  s.rest = {Transform{}, {{0, 0, 0, 1}, {1, 0, 0}, {1, 1, 1}}, Transform{}};
  SkinnedMesh m;
  const std::array<float, 16> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  m.inverse_bind = {identity, identity, identity};
  m.positions = {{2, 0, 0}, {0, 5, 0}, {7, 7, 7}};
  m.joints = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 0}};
  m.weights = {{0.75f, 0.75f, 0, 0}, {0.25f, 0.25f, 0, 0}, {0, 0, 0, 0}};  // sums 1.5, 0.5 and 0 (unweighted)
  const std::vector<JointError> settings = default_joint_error(s);
  const Metric metric(s, settings, MetricKind::Auto, &m);
  CHECK(metric.kind() == MetricKind::Mesh);
  // Skins nothing: the vertex metric's three virtual vertices at 3 cm (unit scales here).
  REQUIRE(metric.points(2).size() == 3);
  CHECK(metric.points(2)[0].x == doctest::Approx(0.03));
  CHECK(metric.points(0).size() == 2);     // the unweighted vertex adds no point
  CHECK(metric.points(1)[0].factor == doctest::Approx(0.5));
  // A rotation of the arm: the metric bounds the true skinned displacement of every vertex.
  Transform raw[3] = {Transform{}, s.rest[1], Transform{}}, lossy[3] = {raw[0], raw[1], raw[2]};
  lossy[1].rotation = {0, 0, std::sin(0.001f), std::cos(0.001f)};
  double errors[3];
  metric.pose_error(s, raw, lossy, errors);
  const double truth = skinned_displacement(m, s, raw, lossy);
  CHECK(truth > 0.0);
  CHECK(std::max({errors[0], errors[1], errors[2]}) >= truth * 0.9999);
  CHECK(errors[2] == 0.0);  // 'unused' did not move

  auto refused = [&](SkinnedMesh bad, const char* words) {
    try {
      (void)Metric(s, settings, MetricKind::Mesh, &bad, "bad.glb");
      return false;
    } catch (const Error& e) {
      INFO(e.what());
      return std::string(e.what()).find("bad.glb") != std::string::npos &&
             std::string(e.what()).find(words) != std::string::npos;
    }
  };
  SkinnedMesh bad = m;
  bad.inverse_bind.pop_back();
  CHECK(refused(bad, "inverse bind"));
  bad = m;
  bad.positions[1].y = NAN;
  CHECK(refused(bad, "not finite"));
  bad = m;
  bad.weights[0][0] = 1.5f;
  CHECK(refused(bad, "weight"));
  bad = m;
  bad.joints[0][0] = 9;
  CHECK(refused(bad, "joint 9"));
  // A full influence list (more than 4 influences) that does not cover the vertices, or names a joint past them.
  bad = m;
  bad.influences = {{1, 1.0f}, {0, 1.0f}};
  bad.influence_first = {0, 1, 2};
  CHECK(refused(bad, "influence list"));
  bad.influences.push_back({9, 0.5f});
  bad.influence_first.push_back(3);
  CHECK(refused(bad, "joint 9"));
  bad.influences.back() = {2, 1.5f};
  CHECK(refused(bad, "weight"));
}

namespace {

// A rig with controls, as Blender exports it (CGE's knight): hips (skins nothing itself) > spine (skinned) > head
// (skinned), and three joints that skin nothing: a leaf under the skinned spine (a prop socket), an IK pole
// under the root, and a control with a child of its own. Every joint moves by tens of centimetres; the root is
// scaled by 0.1, so a 3 cm shell in object space is 30 cm in the joints' units.
struct ControlRig {
  Clip clip;
  SkinnedMesh mesh;
};

ControlRig control_rig() {
  ControlRig r;
  Clip& c = r.clip;
  c.name = "controls";
  c.frame_count = 24;
  c.sample_rate = 24;
  Skeleton& s = c.skeleton;
  s.names = {"hips", "spine", "head", "socket", "pole", "ctrl", "ctrl_tip"};
  s.parents = {-1, 0, 1, 1, 0, 0, 5};
  const float u = 10.0f;  // joint units per metre under the 0.1 root scale
  s.rest = {{{0, 0, 0, 1}, {0, 1, 0}, {0.1f, 0.1f, 0.1f}}, {{0, 0, 0, 1}, {0, 2 * u / 10, 0}, {1, 1, 1}},
            {{0, 0, 0, 1}, {0, 3 * u / 10, 0}, {1, 1, 1}},  {{0, 0, 0, 1}, {2 * u / 10, 0, 0}, {1, 1, 1}},
            {{0, 0, 0, 1}, {0, 0, 5 * u / 10}, {1, 1, 1}},  {{0, 0, 0, 1}, {-3 * u / 10, 0, 0}, {1, 1, 1}},
            {{0, 0, 0, 1}, {0, -2 * u / 10, 0}, {1, 1, 1}}};
  c.joint_error = default_joint_error(s);
  c.samples.resize(size_t(c.frame_count) * s.joint_count());
  for (uint32_t f = 0; f < c.frame_count; ++f)
    for (uint32_t j = 0; j < s.joint_count(); ++j) {
      const float a = 0.9f * std::sin(0.3f * float(f) + float(j)), h = 0.5f * a;
      Transform t = s.rest[j];
      t.rotation = {std::sin(h) * 0.6f, std::sin(h) * 0.8f, 0, std::cos(h)};
      t.translation = {t.translation.x + 0.4f * u * a, t.translation.y + 0.2f * u * a * a, t.translation.z};
      c.at(f, j) = t;
    }
  // A box around the spine and one around the head, skinned in their bind (rest) spaces; no other joint skins.
  // Rest rotations are identity: joint j's rest object transform is p -> o_j + 0.1 p.
  std::vector<Mat4> object(s.joint_count());
  REQUIRE(local_to_object(s.rest, s.parents, object) == Status::Ok);
  SkinnedMesh& m = r.mesh;
  for (uint32_t j = 0; j < s.joint_count(); ++j) {
    const float* o = object[j].m + 12;
    m.inverse_bind.push_back({10, 0, 0, 0, 0, 10, 0, 0, 0, 0, 10, 0, -10 * o[0], -10 * o[1], -10 * o[2], 1});
  }
  for (uint16_t j : {uint16_t(1), uint16_t(2)})
    for (int k = 0; k < 8; ++k) {
      const float* o = object[j].m + 12;
      m.positions.push_back({o[0] + (k & 1 ? 0.15f : -0.15f), o[1] + (k & 2 ? 0.25f : 0.0f), o[2] + (k & 4 ? 0.1f : -0.1f)});
      m.joints.push_back({j, 0, 0, 0});
      m.weights.push_back({1, 0, 0, 0});
    }
  return r;
}

}  // namespace

TEST_CASE("mesh metric: joints that skin nothing (sockets, IK poles, controls) are held at the vertex metric's shell") {
  const ControlRig rig = control_rig();
  const Clip& clip = rig.clip;
  CompressSettings settings;
  settings.mesh = &rig.mesh;
  settings.threads = 1;
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(clip, settings, &stats);
  CHECK(stats.metric == MetricKind::Mesh);
  CHECK(stats.mesh_max_error <= 1e-4);
  // Measured by the vertex metric (3 cm in object space): every joint within the bound, the joints that skin
  // nothing included. Without their shells they were free to take any rate: centimetres off.
  const Metric vertex(clip.skeleton, clip.joint_error, MetricKind::Vertex);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view, {}, clip.skeleton.rest) == Status::Ok);
  std::vector<Transform> raw(clip.joint_count()), lossy(clip.joint_count());
  std::vector<double> worst(clip.joint_count(), 0.0), errors(clip.joint_count());
  for (uint32_t step = 0; step + 1 < 2 * clip.frame_count; ++step) {
    const double t = step * 0.5 / clip.sample_rate;
    sample_local(clip, t, Wrap::Clamp, raw.data());
    REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, lossy) == Status::Ok);
    vertex.pose_error(clip.skeleton, raw.data(), lossy.data(), errors.data());
    for (uint32_t j = 0; j < clip.joint_count(); ++j) worst[j] = std::max(worst[j], errors[j]);
  }
  for (uint32_t j = 0; j < clip.joint_count(); ++j) {
    INFO("joint " << clip.skeleton.names[j]);
    CHECK(worst[j] <= 1e-4 * 1.0001);
  }
  // The joints that skin nothing were measured, not merely at rest: each moved, so the check above can fail.
  for (uint32_t j : {3u, 4u, 5u, 6u}) CHECK(worst[j] > 1e-5);
  // The joint-metric figure the CLI prints (3 cm in joint units, 3 mm in the world here) is within it too.
  CHECK(stats.joint_metric_error <= 1e-4);
}

TEST_CASE("prebuilt metric: the same bytes and figures as compress's own, and one that is not the clip's is refused") {
  const ControlRig rig = control_rig();
  const Clip& clip = rig.clip;
  CompressSettings settings;
  settings.mesh = &rig.mesh;
  settings.threads = 1;
  CompressStats own_stats, shared_stats;
  const std::vector<std::byte> own = compress(clip, settings, &own_stats);
  const Metric metric(clip.skeleton, clip.joint_error, MetricKind::Auto, &rig.mesh);
  settings.prebuilt_metric = &metric;
  CHECK(compress(clip, settings, &shared_stats) == own);
  CHECK(shared_stats.mesh_max_error == own_stats.mesh_max_error);
  CHECK(shared_stats.mesh_worst_vertex == own_stats.mesh_worst_vertex);
  CHECK(shared_stats.max_error == own_stats.max_error);
  // Another kind, other thresholds, another skeleton: each is named as the wrong metric, not used.
  const Metric vertex(clip.skeleton, clip.joint_error, MetricKind::Vertex);
  settings.prebuilt_metric = &vertex;
  CHECK_THROWS_WITH_AS(compress(clip, settings), doctest::Contains("prebuilt metric"), Error);
  std::vector<JointError> tight = clip.joint_error;
  tight[1].threshold *= 0.5f;
  const Metric other(clip.skeleton, tight, MetricKind::Mesh, &rig.mesh);
  settings.prebuilt_metric = &other;
  CHECK_THROWS_WITH_AS(compress(clip, settings), doctest::Contains("prebuilt metric"), Error);
  Skeleton one;
  one.names = {"root"}, one.parents = {-1}, one.rest = {Transform{}};
  const Metric small(one, {JointError{}}, MetricKind::Joint);
  settings.mesh = nullptr;
  settings.prebuilt_metric = &small;
  CHECK_THROWS_WITH_AS(compress(clip, settings), doctest::Contains("prebuilt metric"), Error);
}

TEST_CASE("mesh metric: a glTF vertex with 8 influences (JOINTS_1/WEIGHTS_1) is bounded through all of them") {
  // Eight joints j1..j8 under a root, 0.1 m apart along x. Vertex 0, 5 m above them, is skinned to all eight
  // with weight 0.25 each (summing to 2: a glTF client normalises them to 0.125); j5..j8, which only
  // JOINTS_1 names, are the ones that turn. Vertices 1 and 2 are on j1 alone.
  test::Builder b;
  std::vector<float> ibm;
  for (int k = 0; k <= 8; ++k)
    for (float x : {1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f, -0.1f * float(k), 0.f, 0.f, 1.f})
      ibm.push_back(x);
  const int a_ibm = b.floats(ibm, "MAT4", 16);
  const int pos = b.floats({0, 5, 0, 0.1f, 0, 0.05f, 0.1f, 0.05f, 0}, "VEC3", 3);
  const int j0 = b.ubytes({1, 2, 3, 4, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int w0 = b.floats({0.25f, 0.25f, 0.25f, 0.25f, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int j1 = b.ubytes({5, 6, 7, 8, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC4", 4);
  const int w1 = b.floats({0.25f, 0.25f, 0.25f, 0.25f, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC4", 4);
  const int idx = b.ushorts({0, 1, 2});
  std::vector<float> times, turns[4];
  for (int f = 0; f <= 30; ++f) {
    times.push_back(float(f) / 30.0f);
    for (int k = 0; k < 4; ++k) {
      const float h = 0.15f * std::sin(0.2f * float(f) * float(k + 1));
      for (float c : {0.f, 0.f, std::sin(h), std::cos(h)}) turns[k].push_back(c);
    }
  }
  const int t = b.floats(times, "SCALAR", 1);
  std::string nodes = "{\"name\":\"root\",\"children\":[1,2,3,4,5,6,7,8]}", samplers, channels;
  for (int k = 1; k <= 8; ++k)
    nodes += ",{\"name\":\"j" + std::to_string(k) + "\",\"translation\":[" + std::to_string(0.1 * k) + ",0,0]}";
  for (int k = 0; k < 4; ++k) {
    const int r = b.floats(turns[k], "VEC4", 4);
    samplers += std::string(k ? "," : "") + "{\"input\":" + std::to_string(t) + ",\"output\":" + std::to_string(r) + "}";
    channels += std::string(k ? "," : "") + "{\"sampler\":" + std::to_string(k) + ",\"target\":{\"node\":" +
                std::to_string(5 + k) + ",\"path\":\"rotation\"}}";
  }
  const std::string body =
      "\"nodes\":[" + nodes + ",{\"name\":\"body\",\"mesh\":0,\"skin\":0}],\"skins\":[{\"joints\":[0,1,2,3,4,5,6,7,8],"
      "\"inverseBindMatrices\":" + std::to_string(a_ibm) + "}],\"meshes\":[{\"primitives\":[{\"attributes\":{"
      "\"POSITION\":" + std::to_string(pos) + ",\"JOINTS_0\":" + std::to_string(j0) + ",\"WEIGHTS_0\":" +
      std::to_string(w0) + ",\"JOINTS_1\":" + std::to_string(j1) + ",\"WEIGHTS_1\":" + std::to_string(w1) +
      "},\"indices\":" + std::to_string(idx) + "}]}],\"animations\":[{\"name\":\"turn\",\"samplers\":[" + samplers +
      "],\"channels\":[" + channels + "]}]";
  test::TempDir dir;
  const Import im = import_file(dir.write("eight.gltf", b.json(body, "data:application/octet-stream;base64," +
                                                                       test::base64(b.bin))));
  REQUIRE(im.clips.size() == 1);
  REQUIRE(im.mesh.has_value());
  const Clip& clip = im.clips[0];
  const SkinnedMesh& mesh = *im.mesh;
  std::vector<int32_t> joint(9);
  for (int k = 0; k <= 8; ++k) joint[size_t(k)] = clip.skeleton.find(k ? "j" + std::to_string(k) : "root");

  // The importer keeps all 8, normalised as a glTF client does; the GPU's 4 are the largest, renormalised.
  REQUIRE(mesh.influence_first.size() == 4);
  REQUIRE(mesh.influence_first[1] == 8);
  for (uint32_t i = 0; i < 8; ++i) {
    CHECK(mesh.influences[i].joint == joint[i + 1]);
    CHECK(mesh.influences[i].weight == doctest::Approx(0.125));
  }
  CHECK(mesh.weights[0][0] == doctest::Approx(0.25));
  // The metric puts vertex 0 on j8 too, in j8's bind space, with its total weight 1.
  const Metric metric(clip.skeleton, clip.joint_error, MetricKind::Mesh, &mesh);
  bool on_j8 = false;
  for (const Metric::Point& p : metric.points(uint32_t(joint[8])))
    on_j8 = on_j8 || (std::fabs(p.x + 0.8) < 1e-6 && std::fabs(p.y - 5.0) < 1e-6 && p.factor == doctest::Approx(1.0));
  CHECK(on_j8);

  // Compressed with the mesh, the vertex moves at most the bound, skinned here with all 8 influences.
  test::Skin skin;
  skin.positions = {{0, 5, 0}, {0.1f, 0, 0.05f}, {0.1f, 0.05f, 0}};
  for (int k = 1; k <= 8; ++k) skin.influences.resize(1), skin.influences[0].push_back({joint[size_t(k)], 0.125});
  skin.influences.push_back({{joint[1], 1.0}});
  skin.influences.push_back({{joint[1], 1.0}});
  skin.inverse_bind.resize(clip.joint_count());
  for (int k = 0; k <= 8; ++k)
    std::copy(ibm.begin() + 16 * k, ibm.begin() + 16 * (k + 1), skin.inverse_bind[size_t(joint[size_t(k)])].m);
  CompressSettings settings;
  settings.threads = 1;
  settings.mesh = &mesh;
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(clip, settings, &stats);
  const double all = test::max_displacement(clip, skin, bytes);
  CHECK(all <= 1e-4 * 1.0001);
  CHECK(all == doctest::Approx(stats.mesh_max_error).epsilon(0.01));
  // The same mesh with set 0 alone (what reading only JOINTS_0/WEIGHTS_0 gives): j5..j8 then skin nothing and
  // are held at a 3 cm shell only, and the vertex 5 m away moves by far more than the bound.
  SkinnedMesh four = mesh;
  four.influences.clear();
  four.influence_first.clear();
  settings.mesh = &four;
  const double four_only = test::max_displacement(clip, skin, compress(clip, settings));
  CHECK(four_only > 1e-4 * 2);
}

TEST_CASE("mesh metric: meshes without a skin on or below a joint node of a skinned glTF move rigidly with it") {
  // root > arm > hand > sword. A body triangle is skinned to the arm; the hand (a skin joint that skins nothing)
  // carries a guard mesh on its own node, and the sword node below it (not a joint: no skin names it) a blade
  // 1.5 m from the hand, turned 90 degrees about z. Rest = bind: no rotation in the joints' rest poses.
  test::Builder b;
  const int a_ibm = b.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
                              0, -1, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.5f, -1, 0, 1},
                             "MAT4", 16);
  const int body = b.floats({0, 1, 0, 0.2f, 1, 0, 0, 1.3f, 0}, "VEC3", 3);
  const int joints = b.ubytes({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int weights = b.floats({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4", 4);
  const int guard = b.floats({0.1f, 0, 0, 0, 0.1f, 0, 0, 0, 0.1f}, "VEC3", 3);
  const int blade = b.floats({0.5f, 0, 0, 0, 0.2f, 0, 0.5f, 0, 0.1f}, "VEC3", 3);
  std::vector<float> times, arm_r, hand_r;
  for (int f = 0; f <= 30; ++f) {
    times.push_back(float(f) / 30.0f);
    const float ha = 0.2f * std::sin(0.3f * float(f)), hh = 0.3f * std::sin(0.5f * float(f) + 1.0f);
    for (float c : {0.f, 0.f, std::sin(ha), std::cos(ha)}) arm_r.push_back(c);
    for (float c : {std::sin(hh) * 0.6f, 0.f, std::sin(hh) * 0.8f, std::cos(hh)}) hand_r.push_back(c);
  }
  const int t = b.floats(times, "SCALAR", 1), ar = b.floats(arm_r, "VEC4", 4), hr = b.floats(hand_r, "VEC4", 4);
  auto prim = [](int pos, const std::string& skin) {
    return "{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + skin + "}}]}";
  };
  const std::string body_json =
      "\"nodes\":[{\"name\":\"root\",\"children\":[1]},{\"name\":\"arm\",\"translation\":[0,1,0],\"children\":[2]},"
      "{\"name\":\"hand\",\"translation\":[0.5,0,0],\"children\":[3],\"mesh\":1},"
      "{\"name\":\"sword\",\"translation\":[0,1,0],\"rotation\":[0,0,0.70710678,0.70710678],\"mesh\":2},"
      "{\"name\":\"body\",\"mesh\":0,\"skin\":0}],"
      "\"skins\":[{\"joints\":[0,1,2],\"inverseBindMatrices\":" + std::to_string(a_ibm) + "}],\"meshes\":[" +
      prim(body, ",\"JOINTS_0\":" + std::to_string(joints) + ",\"WEIGHTS_0\":" + std::to_string(weights)) + "," +
      prim(guard, "") + "," + prim(blade, "") + "],\"animations\":[{\"name\":\"swing\",\"samplers\":[{\"input\":" +
      std::to_string(t) + ",\"output\":" + std::to_string(ar) + "},{\"input\":" + std::to_string(t) + ",\"output\":" +
      std::to_string(hr) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"rotation\"}},"
      "{\"sampler\":1,\"target\":{\"node\":2,\"path\":\"rotation\"}}]}]";
  test::TempDir dir;
  const Import im = import_file(
      dir.write("sword.gltf", b.json(body_json, "data:application/octet-stream;base64," + test::base64(b.bin))));
  REQUIRE(im.clips.size() == 1);
  REQUIRE(im.mesh.has_value());
  const Clip& clip = im.clips[0];
  const SkinnedMesh& mesh = *im.mesh;
  const int32_t arm = clip.skeleton.find("arm"), hand = clip.skeleton.find("hand");
  CHECK(clip.skeleton.find("sword") < 0);  // a mesh node, not a joint
  size_t rigid_notes = 0;
  for (const std::string& n : im.notes) rigid_notes += n.find("moves rigidly with joint 'hand'") != std::string::npos;
  CHECK(rigid_notes == 2);

  // Where the vertices are at rest (world = object space here), worked out by hand: the guard at the hand
  // (0.5, 1, 0), the blade at hand + (0, 1, 0) + rotate_z90(p).
  test::Skin skin;
  skin.positions = {{0, 1, 0},      {0.2f, 1, 0},     {0, 1.3f, 0},     {0.6f, 1, 0},    {0.5f, 1.1f, 0},
                    {0.5f, 1, 0.1f}, {0.5f, 2.5f, 0}, {0.3f, 2.0f, 0}, {0.5f, 2.5f, 0.1f}};
  for (size_t v = 0; v < 9; ++v) skin.influences.push_back({{v < 3 ? arm : hand, 1.0}});
  skin.inverse_bind.assign(clip.joint_count(), Mat4{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}});
  skin.inverse_bind[size_t(arm)].m[13] = -1;
  skin.inverse_bind[size_t(hand)].m[12] = -0.5f, skin.inverse_bind[size_t(hand)].m[13] = -1;
  REQUIRE(mesh.positions.size() == 9);
  for (size_t v = 0; v < 9; ++v) {
    INFO("vertex " << v);
    CHECK(mesh.joints[v][0] == uint16_t(v < 3 ? arm : hand));
    CHECK(mesh.weights[v][0] == 1.0f);
    CHECK(mesh.positions[v].x == doctest::Approx(skin.positions[v].x).epsilon(1e-6));
    CHECK(mesh.positions[v].y == doctest::Approx(skin.positions[v].y).epsilon(1e-6));
    CHECK(mesh.positions[v].z == doctest::Approx(skin.positions[v].z).epsilon(1e-6));
  }

  // Compressed with the file's mesh, the blade 1.5 m from the hand stays within the bound; with the body alone
  // (the mesh the importer gave before), the hand is held at a 3 cm shell only and the blade's tip moves far more.
  CompressSettings settings;
  settings.threads = 1;
  settings.mesh = &mesh;
  CompressStats stats;
  const double with = test::max_displacement(clip, skin, compress(clip, settings, &stats));
  CHECK(with <= 1e-4 * 1.0001);
  CHECK(with == doctest::Approx(stats.mesh_max_error).epsilon(0.01));
  SkinnedMesh body_only = mesh;
  body_only.positions.resize(3), body_only.joints.resize(3), body_only.weights.resize(3), body_only.normals.clear();
  body_only.indices.resize(3);
  settings.mesh = &body_only;
  const double without = test::max_displacement(clip, skin, compress(clip, settings));
  CHECK(without > 1e-4 * 2);
}

TEST_CASE("metric record: written for the vertex metric with its figures, kind alone without a skeleton, none for joint") {
  const Clip clip = hierarchy_clip(12, 40, true);
  CompressSettings settings;
  settings.threads = 1;
  const std::vector<std::byte> joint = compress(clip, settings);
  ClipView view;
  REQUIRE(ClipView::open(joint, view) == Status::Ok);
  CHECK_FALSE(read_metric_record(view).has_value());

  settings.metric = MetricKind::Vertex;
  CompressStats stats;
  const std::vector<std::byte> vertex = compress(clip, settings, &stats);
  REQUIRE(ClipView::open(vertex, view) == Status::Ok);
  const std::optional<MetricRecord> m = read_metric_record(view);
  REQUIRE(m.has_value());
  CHECK(m->kind == MetricKind::Vertex);
  CHECK(m->has_figures);
  CHECK(m->max_error == float(stats.max_error));
  CHECK(m->joint == stats.max_error_joint);
  CHECK(stats.max_error > 0.0);
  // Unit rest scales: the vertex metric's shells are the joint metric's, so both figures agree.
  CHECK(stats.joint_metric_error == doctest::Approx(stats.max_error).epsilon(1e-12));

  settings.embed_skeleton = false;
  const std::vector<std::byte> lean = compress(clip, settings);
  REQUIRE(ClipView::open(lean, view) == Status::Ok);
  const std::optional<MetricRecord> k = read_metric_record(view);
  REQUIRE(k.has_value());
  CHECK(k->kind == MetricKind::Vertex);
  CHECK_FALSE(k->has_figures);
  // The record costs 3 bytes (tag, length, code) without the figures, 9 with them.
  ClipView with;
  REQUIRE(ClipView::open(vertex, with) == Status::Ok);
  ClipView plain;
  REQUIRE(ClipView::open(joint, plain) == Status::Ok);
  CHECK(inspect::section_sizes(with).records == inspect::section_sizes(plain).records + 9);
  CHECK(inspect::section_sizes(view).records == inspect::section_sizes(plain).records + 3);
}
