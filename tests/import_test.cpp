// The importers on real data (BVH motion capture, Castle Game Engine and Khronos glTF characters, ACL clips),
// on small glTF files with known keyframes, and on bad input of every kind.
#include <animz/compression/import.h>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "gltf_builder.h"
#include "test_data.h"

namespace fs = std::filesystem;
using namespace animz;
using namespace animz::offline;
using namespace animz::test;

namespace {

std::string bad_file(const std::string& name) { return std::string(ANIMZ_SOURCE_DIR) + "/tests/data/bad/" + name; }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// The animz::offline::Error message importing path gives, or "" when it imports.
std::string import_error(const std::string& path) {
  try {
    import_file(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Importing path fails with a message naming the file and containing every word.
void check_error(const std::string& path, const std::vector<const char*>& words) {
  const std::string message = import_error(path);
  INFO("file: " << path);
  INFO("message: " << message);
  CHECK(message.find(fs::path(path).filename().string()) != std::string::npos);
  for (const char* w : words) CHECK(message.find(w) != std::string::npos);
}

bool has_note(const Import& im, const std::string& text) {
  return std::any_of(im.notes.begin(), im.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

std::vector<Transform> object_pose(const Clip& clip, uint32_t frame) {
  std::vector<Transform> out(clip.joint_count());
  local_to_object(clip.skeleton, &clip.samples[size_t(frame) * clip.joint_count()], out.data());
  return out;
}

Vec3 rotate(const Quat& q, const Vec3& v) {
  // v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const double ux = q.x, uy = q.y, uz = q.z, w = q.w;
  const double cx = uy * v.z - uz * v.y, cy = uz * v.x - ux * v.z, cz = ux * v.y - uy * v.x;
  return {float(v.x + 2 * (w * cx + uy * cz - uz * cy)), float(v.y + 2 * (w * cy + uz * cx - ux * cz)),
          float(v.z + 2 * (w * cz + ux * cy - uy * cx))};
}

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt(double(a.x - b.x) * (a.x - b.x) + double(a.y - b.y) * (a.y - b.y) + double(a.z - b.z) * (a.z - b.z));
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[size_t(p * double(v.size() - 1))];
}

// What a BVH file says of itself, read independently of the importer.
struct BvhFacts {
  uint32_t joints = 0;
  uint64_t frames = 0;
  double frame_time = 0.0;
};

BvhFacts bvh_facts(const std::string& path) {
  std::istringstream in(slurp(path));
  BvhFacts f;
  for (std::string t; in >> t;) {
    if (t == "ROOT" || t == "JOINT") ++f.joints;
    if (t == "Frames:") in >> f.frames;
    if (t == "Time:") {
      in >> f.frame_time;
      break;
    }
  }
  return f;
}

// Per frame: the vertical extent of the joints (the character's height, End Sites aside) and the height of
// the lowest foot joint.
struct Stance {
  double height_p95 = 0;
  double foot_min = 0, foot_median = 0, foot_max = 0;
};

Stance stance(const Clip& clip) {
  std::vector<uint32_t> feet;
  for (uint32_t j = 0; j < clip.joint_count(); ++j) {
    const std::string& n = clip.skeleton.names[j];
    if (n.find("Foot") != std::string::npos || n.find("Toe") != std::string::npos ||
        n.find("Ankle") != std::string::npos)
      feet.push_back(j);
  }
  REQUIRE(!feet.empty());
  std::vector<double> extent, foot;
  for (uint32_t f = 0; f < clip.frame_count; ++f) {
    const std::vector<Transform> pose = object_pose(clip, f);
    double lo = 1e9, hi = -1e9, low_foot = 1e9;
    for (const Transform& t : pose)
      lo = std::min(lo, double(t.translation.y)), hi = std::max(hi, double(t.translation.y));
    for (uint32_t j : feet) low_foot = std::min(low_foot, double(pose[j].translation.y));
    extent.push_back(hi - lo);
    foot.push_back(low_foot);
  }
  Stance s;
  s.height_p95 = percentile(extent, 0.95);
  s.foot_min = percentile(foot, 0.0);
  s.foot_median = percentile(foot, 0.5);
  s.foot_max = percentile(foot, 1.0);
  return s;
}

// Largest object-space distance between two clips of the same joints (matched by name), over the joints'
// positions and their virtual vertices 3 cm along each local axis, scaled by the joint's object scale or not
// (when one clip has a scale folded into its translations).
double object_space_difference(const Clip& a, const Clip& b, uint32_t a_frame_step = 1, bool scaled = true) {
  double worst = 0.0;
  std::vector<int32_t> match(a.joint_count());
  for (uint32_t j = 0; j < a.joint_count(); ++j) {
    match[j] = b.skeleton.find(a.skeleton.names[j]);
    REQUIRE(match[j] >= 0);
  }
  auto vertex = [scaled](const Transform& x, int axis) {
    Vec3 v{0, 0, 0};
    (axis == 0 ? v.x : axis == 1 ? v.y : v.z) = 0.03f;
    if (scaled) v = {v.x * x.scale.x, v.y * x.scale.y, v.z * x.scale.z};
    const Vec3 r = rotate(x.rotation, v);
    return Vec3{x.translation.x + r.x, x.translation.y + r.y, x.translation.z + r.z};
  };
  for (uint32_t f = 0; f < b.frame_count; ++f) {
    const std::vector<Transform> pa = object_pose(a, f * a_frame_step), pb = object_pose(b, f);
    for (uint32_t j = 0; j < a.joint_count(); ++j) {
      const Transform &x = pa[j], &y = pb[size_t(match[j])];
      worst = std::max(worst, distance(x.translation, y.translation));
      for (int axis = 0; axis < 3; ++axis) worst = std::max(worst, distance(vertex(x, axis), vertex(y, axis)));
    }
  }
  return worst;
}

void check_mesh(const SkinnedMesh& mesh, uint32_t joints, size_t vertices, size_t triangles) {
  CHECK(mesh.positions.size() == vertices);
  CHECK(mesh.normals.size() == vertices);
  CHECK(mesh.joints.size() == vertices);
  CHECK(mesh.weights.size() == vertices);
  CHECK(mesh.indices.size() == 3 * triangles);
  CHECK(mesh.inverse_bind.size() == joints);
  bool weights_ok = true, joints_ok = true, normals_ok = true, indices_ok = true;
  for (size_t v = 0; v < vertices; ++v) {
    const auto& w = mesh.weights[v];
    weights_ok = weights_ok && std::fabs(w[0] + w[1] + w[2] + w[3] - 1.0f) < 1e-5f &&
                 *std::min_element(w.begin(), w.end()) >= 0.0f;
    for (uint16_t j : mesh.joints[v]) joints_ok = joints_ok && j < joints;
    const Vec3& n = mesh.normals[v];
    normals_ok = normals_ok && std::fabs(n.x * n.x + n.y * n.y + n.z * n.z - 1.0f) < 1e-4f;
  }
  for (uint32_t i : mesh.indices) indices_ok = indices_ok && i < vertices;
  CHECK(weights_ok);
  CHECK(joints_ok);
  CHECK(normals_ok);
  CHECK(indices_ok);
}

// --- A small glTF written by hand: known keyframes, every interpolation, three ways to store the buffer.

// Two joints (root, child) skinning one triangle; animation "keys" has non-uniform key times on the 30 Hz grid.
struct Synthetic {
  std::vector<float> times{0.0f, 0.1f, 0.4f, 1.0f};
  std::vector<float> root_t{0, 0, 0, 1, 0, 0, 1, 2, 0, 0, 0, 3};  // LINEAR
  std::vector<float> child_r;                                     // STEP
  std::vector<float> root_r;                                      // CUBICSPLINE: in-tangent, value, out-tangent
  std::vector<float> child_s;                                     // CUBICSPLINE
  std::vector<float> child_t_times{0.2f, 0.6f};
  std::vector<float> child_t{0, 0.6f, 0, 0, 0.7f, 0};  // LINEAR, starts after the clip does
  std::vector<float> uniform_times{0.0f, 0.25f, 0.5f, 0.75f};
  std::vector<float> uniform_t{0, 1, 0, 0, 2, 0, 1, 2, 0, 1, 1, 1};
  std::vector<float> slerp_r;  // LINEAR rotations at `times`, the second key negated: slerp takes the short way

  Synthetic() {
    auto axis_angle = [](float x, float y, float z, float degrees) {
      const float h = degrees * 3.14159265f / 360.0f, n = std::sqrt(x * x + y * y + z * z);
      return std::array<float, 4>{x / n * std::sin(h), y / n * std::sin(h), z / n * std::sin(h), std::cos(h)};
    };
    for (float d : {0.0f, 30.0f, 90.0f, 170.0f})
      for (float c : axis_angle(0, 0, 1, d)) child_r.push_back(c);
    for (const auto& q :
         {axis_angle(0, 1, 0, 10), axis_angle(1, 0, 0, -120), axis_angle(0, 0, 1, 200), axis_angle(1, 1, 1, 300)})
      for (float c : q) slerp_r.push_back(c);
    for (size_t c = 4; c < 8; ++c) slerp_r[c] = -slerp_r[c];
    const float degrees[4] = {0, 40, 100, 60};
    for (int k = 0; k < 4; ++k) {
      const auto q = axis_angle(1, 1, 0, degrees[k]);
      const float in[4] = {0.1f, -0.2f, 0.05f, 0.0f}, out[4] = {-0.1f, 0.3f, 0.0f, 0.1f};
      root_r.insert(root_r.end(), in, in + 4);
      root_r.insert(root_r.end(), q.begin(), q.end());
      root_r.insert(root_r.end(), out, out + 4);
    }
    const float s[4][3] = {{1, 1, 1}, {1.5f, 1, 1}, {1, 2, 1}, {1, 1, 0.5f}};
    for (int k = 0; k < 4; ++k) {
      const float in[3] = {0.5f, 0, -1}, out[3] = {-2, 1, 0};
      child_s.insert(child_s.end(), in, in + 3);
      child_s.insert(child_s.end(), s[k], s[k] + 3);
      child_s.insert(child_s.end(), out, out + 3);
    }
  }

  // The glTF's nodes, skin, mesh and animations, their data added to b.
  std::string body(Builder& b) const {
    const int t = b.floats(times, "SCALAR", 1);
    const int a_root_t = b.floats(root_t, "VEC3", 3), a_child_r = b.floats(child_r, "VEC4", 4);
    const int a_root_r = b.floats(root_r, "VEC4", 4), a_child_s = b.floats(child_s, "VEC3", 3);
    const int ct = b.floats(child_t_times, "SCALAR", 1), a_child_t = b.floats(child_t, "VEC3", 3);
    const int ut = b.floats(uniform_times, "SCALAR", 1), a_uniform = b.floats(uniform_t, "VEC3", 3);
    const int a_slerp = b.floats(slerp_r, "VEC4", 4);
    const int w = b.floats({0, 0.5f, 1}, "SCALAR", 1);
    const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
    const int joints = b.ubytes({0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0}, "VEC4", 4);
    const int weights = b.floats({0.5f, 0.25f, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0}, "VEC4", 4);
    const int indices = b.ushorts({0, 1, 2});
    // Skin joints are [child, root]: JOINTS_0 must be remapped to skeleton order [root, child].
    const int ibm =
        b.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1.5f, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1},
                 "MAT4", 16);
    auto s = [](int input, int output, const char* interp) {
      return "{\"input\":" + std::to_string(input) + ",\"output\":" + std::to_string(output) + ",\"interpolation\":\"" +
             interp + "\"}";
    };
    auto c = [](int sampler, int node, const char* path) {
      return "{\"sampler\":" + std::to_string(sampler) + ",\"target\":{\"node\":" + std::to_string(node) +
             ",\"path\":\"" + path + "\"}}";
    };
    return "\"nodes\":[{\"name\":\"root\",\"translation\":[0,1,0],\"children\":[1]},"
           "{\"name\":\"child\",\"translation\":[0,0.5,0]},{\"name\":\"body\",\"mesh\":0,\"skin\":0}],"
           "\"skins\":[{\"joints\":[1,0],\"inverseBindMatrices\":" +
           std::to_string(ibm) +
           "}],"
           "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" +
           std::to_string(pos) + ",\"JOINTS_0\":" + std::to_string(joints) +
           ",\"WEIGHTS_0\":" + std::to_string(weights) + "},\"indices\":" + std::to_string(indices) +
           "}],\"weights\":[0]}],"
           "\"animations\":[{\"name\":\"keys\",\"samplers\":[" +
           s(t, a_root_t, "LINEAR") + "," + s(t, a_child_r, "STEP") + "," + s(t, a_root_r, "CUBICSPLINE") + "," +
           s(t, a_child_s, "CUBICSPLINE") + "," + s(ct, a_child_t, "LINEAR") + "," + s(ut, w, "LINEAR") +
           "],\"channels\":[" + c(0, 0, "translation") + "," + c(1, 1, "rotation") + "," + c(2, 0, "rotation") + "," +
           c(3, 1, "scale") + "," + c(4, 1, "translation") + "," + c(5, 2, "weights") +
           "]},"
           "{\"name\":\"uniform\",\"samplers\":[" +
           s(ut, a_uniform, "LINEAR") + "],\"channels\":[" + c(0, 0, "translation") +
           "]},"
           "{\"samplers\":[" +
           s(ut, a_uniform, "LINEAR") + "],\"channels\":[" + c(0, 2, "translation") +
           "]},"
           "{\"name\":\"slerp\",\"samplers\":[" +
           s(t, a_slerp, "LINEAR") + "],\"channels\":[" + c(0, 1, "rotation") + "]}]";
  }
};

// Expected channel values, computed here from the glTF 2.0 definitions. A frame time within float rounding of
// a key time (3 / 30.0 against 0.1f) is that key.
constexpr double kKeyTolerance = 1e-6;

std::array<double, 4> expect_linear(const std::vector<float>& t, const std::vector<float>& v, size_t width, double time,
                                    bool rotation) {
  std::array<double, 4> out{};
  size_t k = 0;
  while (k + 1 < t.size() && t[k + 1] <= time + kKeyTolerance) ++k;
  if (k + 1 == t.size() || time <= t[k]) {
    for (size_t c = 0; c < width; ++c) out[c] = v[k * width + c];
    return out;
  }
  const double s = (time - t[k]) / (t[k + 1] - t[k]);
  if (!rotation) {
    for (size_t c = 0; c < width; ++c) out[c] = v[k * width + c] * (1 - s) + v[(k + 1) * width + c] * s;
    return out;
  }
  double dot = 0;
  for (size_t c = 0; c < 4; ++c) dot += double(v[k * 4 + c]) * v[(k + 1) * 4 + c];
  const double sign = dot < 0 ? -1 : 1, angle = std::acos(std::min(1.0, std::fabs(dot)));
  const double wa = std::sin((1 - s) * angle) / std::sin(angle), wb = sign * std::sin(s * angle) / std::sin(angle);
  for (size_t c = 0; c < 4; ++c) out[c] = wa * v[k * 4 + c] + wb * v[(k + 1) * 4 + c];
  return out;
}

std::array<double, 4> expect_step(const std::vector<float>& t, const std::vector<float>& v, size_t width, double time) {
  size_t k = 0;
  while (k + 1 < t.size() && t[k + 1] <= time + kKeyTolerance) ++k;
  std::array<double, 4> out{};
  for (size_t c = 0; c < width; ++c) out[c] = v[k * width + c];
  return out;
}

std::array<double, 4> expect_cubic(const std::vector<float>& t, const std::vector<float>& v, size_t width, double time,
                                   bool rotation) {
  auto at = [&](size_t key, size_t part, size_t c) { return double(v[(key * 3 + part) * width + c]); };
  size_t k = 0;
  while (k + 1 < t.size() && t[k + 1] <= time + kKeyTolerance) ++k;
  std::array<double, 4> out{};
  if (k + 1 == t.size() || time <= t[k]) {
    for (size_t c = 0; c < width; ++c) out[c] = at(k, 1, c);
  } else {
    const double td = t[k + 1] - t[k], s = (time - t[k]) / td;
    for (size_t c = 0; c < width; ++c)
      out[c] = (2 * s * s * s - 3 * s * s + 1) * at(k, 1, c) + td * (s * s * s - 2 * s * s + s) * at(k, 2, c) +
               (-2 * s * s * s + 3 * s * s) * at(k + 1, 1, c) + td * (s * s * s - s * s) * at(k + 1, 0, c);
  }
  if (rotation) {
    const double n = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    for (double& x : out) x /= n;
  }
  return out;
}

double vec_error(const Vec3& got, const std::array<double, 4>& want) {
  return std::max({std::fabs(got.x - want[0]), std::fabs(got.y - want[1]), std::fabs(got.z - want[2])});
}

// Quaternions q and -q are the same rotation.
double quat_error(const Quat& got, const std::array<double, 4>& want) {
  double plus = 0, minus = 0;
  const double g[4] = {got.x, got.y, got.z, got.w};
  for (int c = 0; c < 4; ++c)
    plus = std::max(plus, std::fabs(g[c] - want[size_t(c)])),
    minus = std::max(minus, std::fabs(g[c] + want[size_t(c)]));
  return std::min(plus, minus);
}

const std::string kCmu[] = {"01_01", "01_03"};

}  // namespace

TEST_CASE("import BVH: CMU conversions at 120 Hz in 5.6444 cm units stand on the floor") {
  for (const std::string& name : kCmu) {
    const std::string path = test::kBvhDir + "/" + name + ".bvh";
    test::require_file(path);
    INFO(path);
    const BvhFacts facts = bvh_facts(path);
    const Import im = import_bvh(path);
    REQUIRE(im.clips.size() == 1);
    const Clip& clip = im.clips[0];
    CHECK(facts.joints == 31);
    CHECK(clip.joint_count() == facts.joints);
    CHECK(clip.frame_count == facts.frames);
    CHECK(clip.sample_rate == 120.0f);
    CHECK(clip.skeleton.names[0] == "Hips");
    CHECK(has_note(im, "5.6444 cm"));
    // LeftUpLeg's OFFSET is 1.36306 -1.79463 0.83929 units.
    const int32_t leg = clip.skeleton.find("LeftUpLeg");
    REQUIRE(leg >= 0);
    CHECK(clip.skeleton.rest[size_t(leg)].translation.x == doctest::Approx(1.36306 * 0.056444).epsilon(1e-5));
    const Stance s = stance(clip);
    MESSAGE(name << ": height " << s.height_p95 << " m, lowest foot " << s.foot_min << ".." << s.foot_max
                 << " m, median " << s.foot_median);
    CHECK(s.height_p95 >= 1.4);
    CHECK(s.height_p95 <= 2.0);
    // The floor is at y = 0 and a foot is on it most of the time (the subject jumps in 01_01, climbs in 01_03).
    CHECK(s.foot_min >= -0.03);
    CHECK(s.foot_min <= 0.08);
    CHECK(s.foot_median - s.foot_min <= 0.04);
  }
}

TEST_CASE("import BVH: Boxing_Toes is in centimetres at 100 Hz and its extra frame line is ignored") {
  const std::string path = test::kBvhDir + "/Boxing_Toes.bvh";
  test::require_file(path);
  const BvhFacts facts = bvh_facts(path);
  const Import im = import_bvh(path);
  REQUIRE(im.clips.size() == 1);
  const Clip& clip = im.clips[0];
  CHECK(facts.joints == 21);
  CHECK(clip.joint_count() == facts.joints);
  CHECK(clip.frame_count == facts.frames);
  CHECK(clip.sample_rate == 100.0f);
  CHECK(has_note(im, "1 unit = 1 cm"));
  CHECK(has_note(im, "1 line(s) after the 3069 frames"));
  const Stance s = stance(clip);
  MESSAGE("Boxing_Toes: height " << s.height_p95 << " m, lowest foot " << s.foot_min << ".." << s.foot_max << " m");
  CHECK(s.height_p95 >= 1.4);
  CHECK(s.height_p95 <= 2.0);
  // A boxer keeps a foot on the floor, even when knocked down.
  CHECK(s.foot_min >= -0.03);
  CHECK(s.foot_max <= 0.15);
  CHECK(s.foot_median - s.foot_min <= 0.04);
}

TEST_CASE("import BVH: the unit option overrides the guess") {
  const std::string path = test::kBvhDir + "/01_01.bvh";
  test::require_file(path);
  ImportOptions options;
  options.bvh_unit = 0.01f;
  const Import im = import_bvh(path, options);
  CHECK(has_note(im, "from the options"));
  const Clip& clip = im.clips[0];
  CHECK(clip.skeleton.rest[size_t(clip.skeleton.find("LeftUpLeg"))].translation.x ==
        doctest::Approx(0.0136306).epsilon(1e-5));
  // First frame: Hips at 9.3722 17.8693 -17.3198 units.
  CHECK(clip.at(0, 0).translation.y == doctest::Approx(0.178693).epsilon(1e-5));
}

TEST_CASE("import BVH: each clip agrees with its ACL copy within 0.01 mm in object space at every frame") {
  ANIMZ_REQUIRE_SHARED();
  const std::pair<std::string, std::string> pairs[] = {
      {"01_01.bvh", "cmu_01_01_120hz"}, {"01_03.bvh", "cmu_01_03_120hz"}, {"Boxing_Toes.bvh", "boxing_toes_100hz"}};
  for (const auto& [bvh, acl] : pairs) {
    INFO(bvh << " vs " << acl);
    const Clip a = import_file(test::kBvhDir + "/" + bvh).clips.at(0);
    const Clip b = import_file(test::shared_dir() + "/data/acl/" + acl + ".acl.sjson").clips.at(0);
    REQUIRE(a.joint_count() == b.joint_count());
    REQUIRE(a.frame_count == b.frame_count);
    CHECK(a.sample_rate == b.sample_rate);
    CHECK(a.skeleton.names == b.skeleton.names);
    CHECK(a.skeleton.parents == b.skeleton.parents);
    const double d = object_space_difference(a, b);
    MESSAGE(bvh << " vs " << acl << ": max object-space difference " << d * 1000.0 << " mm");
    CHECK(d <= 1e-5);
  }
  // The 30 Hz copies of the CMU clips keep every 4th frame.
  for (const std::string& name : kCmu) {
    const Clip a = import_file(test::kBvhDir + "/" + name + ".bvh").clips.at(0);
    const Clip b = import_file(test::shared_dir() + "/data/acl/cmu_" + name + "_30hz.acl.sjson").clips.at(0);
    CHECK(b.frame_count == (a.frame_count + 3) / 4);
    CHECK(object_space_difference(a, b, 4) <= 1e-5);
  }
}

TEST_CASE("import ACL sjson: centimetres become metres and vertex_distance the shell distance and 13 MB imports fast") {
  ANIMZ_REQUIRE_SHARED();
  const std::string path = test::shared_dir() + "/data/acl/cmu_01_03_120hz.acl.sjson";
  const auto start = std::chrono::steady_clock::now();
  const Import im = import_acl_sjson(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("cmu_01_03_120hz.acl.sjson (" << fs::file_size(path) / 1e6 << " MB) imported in " << seconds * 1000.0
                                        << " ms");
#if !defined(__SANITIZE_ADDRESS__) && defined(NDEBUG)
  CHECK(seconds < 2.0);  // well under a second on an idle machine; the margin is for a loaded one
#endif
  const Clip& clip = im.clips.at(0);
  CHECK(clip.name == "cmu_01_03_120hz");
  CHECK(clip.joint_count() == 31);
  CHECK(clip.frame_count == 4511);
  CHECK(clip.sample_rate == 120.0f);
  // bind_translation = [ 7.69365586, -10.1296096, 4.73728848 ] cm
  const Transform& leg = clip.skeleton.rest[size_t(clip.skeleton.find("LeftUpLeg"))];
  CHECK(leg.translation.x == doctest::Approx(0.0769365586).epsilon(1e-6));
  CHECK(leg.translation.y == doctest::Approx(-0.101296096).epsilon(1e-6));
  for (const JointError& e : clip.joint_error) {
    CHECK(e.shell_distance == doctest::Approx(0.03));
    CHECK(e.threshold == doctest::Approx(0.0001));
  }

  ImportOptions options;
  options.high_accuracy = {"Head"};
  const Clip head = import_acl_sjson(path, options).clips.at(0);
  CHECK(head.joint_error[size_t(head.skeleton.find("Head"))].shell_distance == kHighAccuracyShellDistance);
}

TEST_CASE("import ACL sjson: binary-exact values and comments and bones out of order and missing tracks") {
  TempDir dir;
  // 0x3FF0000000000000 is 1.0 as a double (ACL's writer), 0x40A00000 is 5.0 as a float, 0x1.8p+1 is 3.0.
  const std::string path = dir.write("exact.acl.sjson", R"(// a hand-written clip
version = 5
clip = { name = "exact", num_samples = 2, sample_rate = 24, is_binary_exact = true }
settings = { algorithm_name = "uniformly_sampled" segmenting = { ideal_num_samples = 16 } }
bones = [
  { name = "child" parent = "root" vertex_distance = 10
    bind_translation = [ "0", "40A00000", "0" ] }
  /* the root comes second: parents must end up first */
  { name = "root", parent = "", vertex_distance = 2,
    bind_rotation = [ "0", "0", "0", "3FF0000000000000" ] bind_translation = [ "0x1.8p+1", "0", "0" ] }
]
tracks = [
  { name = "root"
    translations = [ [ "0", "0", "0" ], [ "3FF0000000000000", "0", "0" ] ] }
]
)");
  const Import im = import_acl_sjson(path);
  const Clip& clip = im.clips.at(0);
  REQUIRE(clip.joint_count() == 2);
  CHECK(clip.skeleton.names[0] == "root");
  CHECK(clip.skeleton.parents[1] == 0);
  CHECK(has_note(im, "reordered"));
  CHECK(clip.sample_rate == 24.0f);
  CHECK(clip.skeleton.rest[0].translation.x == 0.03f);
  CHECK(clip.skeleton.rest[1].translation.y == 0.05f);
  CHECK(clip.joint_error[0].shell_distance == 0.02f);
  CHECK(clip.joint_error[1].shell_distance == doctest::Approx(0.1f));
  CHECK(clip.at(1, 0).translation.x == 0.01f);
  CHECK(clip.at(0, 0).rotation.w == 1.0f);
  CHECK(clip.at(1, 1).translation.y == 0.05f);  // no track: the bind pose
}

TEST_CASE("import glTF: the Castle Game Engine characters with their skins and clips and meshes") {
  struct Character {
    std::string path;
    uint32_t joints;  // skin joints + the Armature node above them
    std::vector<std::string> clips;
    std::vector<uint32_t> frames;  // keyframes uniformly spaced: one frame per key
    float rate;
    size_t vertices, triangles;
  };
  const Character characters[] = {
      {test::kKnight, 50 + 1, {"Attack", "Damaged", "Die", "Idle", "Walk"}, {31, 16, 33, 21, 33}, 24.0f, 638, 646},
      {test::kCgeDir + "/fps_game/data/avatar/avatar.gltf",
       17 + 1,
       {"bored", "crouch", "idle", "run", "walk"},
       {27, 36, 96, 20, 15},
       25.0f,
       4306,
       8492},
      {test::kCgeDir + "/creature_behaviors/data/enemy/soldier1.gltf",
       25 + 1,
       {"die", "stand", "walk"},
       {26, 1, 20},
       24.0f,
       9432,
       3144},
      {test::kCgeDir + "/animations/expose_transformations_to_animate_children/data/humanoid/humanoid.gltf",
       12 + 1,
       {"attack", "walk"},
       {32, 21},
       24.0f,
       11632,
       18496},
  };
  for (const Character& c : characters) {
    test::require_file(c.path);
    INFO(c.path);
    const Import im = import_gltf(c.path);
    REQUIRE(im.clips.size() == c.clips.size());
    for (size_t i = 0; i < c.clips.size(); ++i) {
      const Clip& clip = im.clips[i];
      CHECK(clip.name == c.clips[i]);
      CHECK(clip.joint_count() == c.joints);
      CHECK(clip.frame_count == c.frames[i]);
      if (c.frames[i] > 1) CHECK(clip.sample_rate == c.rate);
    }
    REQUIRE(im.mesh.has_value());
    check_mesh(*im.mesh, c.joints, c.vertices, c.triangles);
    CHECK(has_note(im, "not the bind pose"));  // README: their rest transforms are an animation pose
  }
  // The knight's Armature, an ancestor of the skin, is a joint, with its scale.
  const Import knight = import_gltf(test::kKnight);
  const Skeleton& s = knight.clips[0].skeleton;
  const int32_t armature = s.find("Armature");
  REQUIRE(armature >= 0);
  CHECK(s.parents[size_t(armature)] == -1);
  CHECK(s.rest[size_t(armature)].scale.x == doctest::Approx(0.13169728));
}

TEST_CASE("import glTF: CGE and Khronos characters agree with their ACL copies at 30 Hz") {
  ANIMZ_REQUIRE_SHARED();
  ImportOptions options;
  options.sample_rate = 30.0f;
  struct Copy {
    std::string gltf, prefix;
  };
  const Copy copies[] = {
      {test::kKnight, "acl-cge/cge_knight_"},
      {test::kCgeDir + "/fps_game/data/avatar/avatar.gltf", "acl-cge/cge_avatar_"},
      {test::kCgeDir + "/creature_behaviors/data/enemy/soldier1.gltf", "acl-cge/cge_soldier1_"},
      {test::kCgeDir + "/animations/expose_transformations_to_animate_children/data/humanoid/humanoid.gltf",
       "acl-cge/cge_humanoid_"},
      {test::shared_dir() + "/data/gltf/CesiumMan.gltf", ""}};
  for (const Copy& c : copies) {
    const Import im = import_gltf(c.gltf, options);
    for (const Clip& clip : im.clips) {
      std::string name = clip.name;
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
      const std::string copy =
          test::shared_dir() + "/data/" + (c.prefix.empty() ? "acl/cesium_man" : c.prefix + name) + "_30hz.acl.sjson";
      INFO(copy);
      const Clip b = import_acl_sjson(copy).clips.at(0);
      CHECK(clip.joint_count() == b.joint_count());
      // The copies end at the last whole frame within the keys; the importer rounds (its last frame clamps).
      CHECK(clip.frame_count >= b.frame_count);
      CHECK(clip.frame_count <= b.frame_count + 1);
      // The copies fold the Armature's scale into translations: compare rotations, not scaled vertices.
      CHECK(object_space_difference(clip, b, 1, false) <= 1e-5);
    }
  }
}

TEST_CASE("import glTF: Khronos samples put ancestors in the skeleton and the mesh on the rest pose") {
  ANIMZ_REQUIRE_SHARED();
  const Import cesium = import_gltf(test::shared_dir() + "/data/gltf/CesiumMan.gltf");
  REQUIRE(cesium.clips.size() == 1);
  CHECK(cesium.clips[0].name == "animation0");
  CHECK(cesium.clips[0].joint_count() == 19 + 2);  // 19 skin joints under two unnamed nodes
  CHECK(cesium.clips[0].skeleton.names[0] == "node_0");
  CHECK(cesium.clips[0].sample_rate == 24.0f);
  CHECK(cesium.clips[0].frame_count == 49);
  REQUIRE(cesium.mesh.has_value());
  check_mesh(*cesium.mesh, 21, 3273, 4672);

  for (const char* file : {"CesiumMan.gltf", "RiggedSimple.gltf"}) {
    const Import im = import_gltf(test::shared_dir() + "/data/gltf/" + file);
    REQUIRE(im.mesh.has_value());
    // Rest pose = bind pose in these files: every skinning matrix (object transform x inverse bind) is identity.
    const Skeleton& s = im.clips[0].skeleton;
    std::vector<Transform> obj(s.joint_count());
    local_to_object(s, s.rest.data(), obj.data());
    double worst = 0.0;
    uint32_t bound = 0;
    for (uint32_t j = 0; j < s.joint_count(); ++j) {
      const auto& ib = im.mesh->inverse_bind[j];
      const std::array<float, 16> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      if (ib == identity) continue;  // an ancestor of the skin, not one of its joints
      ++bound;
      for (int axis = 0; axis < 4; ++axis) {
        // The image of a point (axis 3 = origin) under inverse bind then the joint's object transform.
        const float p[4][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};
        const float* v = p[axis];
        const Vec3 bind{ib[0] * v[0] + ib[4] * v[1] + ib[8] * v[2] + ib[12],
                        ib[1] * v[0] + ib[5] * v[1] + ib[9] * v[2] + ib[13],
                        ib[2] * v[0] + ib[6] * v[1] + ib[10] * v[2] + ib[14]};
        const Vec3 r =
            rotate(obj[j].rotation, {bind.x * obj[j].scale.x, bind.y * obj[j].scale.y, bind.z * obj[j].scale.z});
        worst = std::max(worst,
                         distance({r.x + obj[j].translation.x, r.y + obj[j].translation.y, r.z + obj[j].translation.z},
                                  {v[0], v[1], v[2]}));
      }
    }
    INFO(file);
    CHECK(bound == s.joint_count() - 2);  // both files have two nodes above the skin
    CHECK(worst < 1e-4);
  }
}

TEST_CASE("import glTF: resampling reproduces known LINEAR and STEP and CUBICSPLINE keys from any buffer") {
  TempDir dir;
  const Synthetic syn;
  Builder b;
  const std::string body = syn.body(b);
  const std::string files[] = {
      dir.write("embedded.gltf", b.json(body, "data:application/octet-stream;base64," + base64(b.bin))),
      (dir.write("external.bin", b.bin), dir.write("external.gltf", b.json(body, "external.bin"))),
      dir.write("binary.glb", glb(b.json(body, ""), b.bin)),
  };
  for (const std::string& path : files) {
    INFO(path);
    const Import im = import_file(path);
    REQUIRE(im.clips.size() == 4);
    const Clip& keys = im.clips[0];
    CHECK(keys.name == "keys");
    REQUIRE(keys.joint_count() == 2);
    CHECK(keys.skeleton.names == std::vector<std::string>{"root", "child"});
    CHECK(keys.sample_rate == 30.0f);  // keys at 0, 0.1, 0.4, 1 s are not uniformly spaced
    CHECK(keys.frame_count == 31);
    CHECK(has_note(im, "not uniformly spaced"));
    CHECK(has_note(im, "weight channel"));
    // Per channel: the largest error over all frames, and over the frames at keys (0, 0.1, 0.4 and 1 s).
    std::array<double, 5> worst{}, worst_at_keys{};
    for (uint32_t f = 0; f < keys.frame_count; ++f) {
      const double t = f / 30.0;
      const Transform& root = keys.at(f, 0);
      const Transform& child = keys.at(f, 1);
      const double e[5] = {vec_error(root.translation, expect_linear(syn.times, syn.root_t, 3, t, false)),
                           quat_error(child.rotation, expect_step(syn.times, syn.child_r, 4, t)),
                           quat_error(root.rotation, expect_cubic(syn.times, syn.root_r, 4, t, true)),
                           vec_error(child.scale, expect_cubic(syn.times, syn.child_s, 3, t, false)),
                           vec_error(child.translation, expect_linear(syn.child_t_times, syn.child_t, 3, t, false))};
      for (size_t c = 0; c < 5; ++c) {
        worst[c] = std::max(worst[c], e[c]);
        if (f == 0 || f == 3 || f == 12 || f == 30) worst_at_keys[c] = std::max(worst_at_keys[c], e[c]);
      }
    }
    for (size_t c = 0; c < 5; ++c) {
      INFO("channel " << c);
      CHECK(worst[c] < 1e-5);
      CHECK(worst_at_keys[c] < 1e-6);
    }
    // Values worked by hand. Frame 6 (0.2 s) is a third of the way from (1,0,0) at 0.1 s to (1,2,0) at 0.4 s.
    CHECK(keys.at(6, 0).translation.y == doctest::Approx(2.0 / 3.0).epsilon(1e-5));
    CHECK(keys.at(11, 1).rotation.z ==
          doctest::Approx(std::sin(15 * 3.14159265 / 180)).epsilon(1e-5));  // STEP holds 30 deg
    CHECK(keys.at(13, 1).rotation.z == doctest::Approx(std::sin(45 * 3.14159265 / 180)).epsilon(1e-5));  // then 90 deg
    CHECK(keys.at(0, 1).translation.y == doctest::Approx(0.6f));   // before the channel's first key, not the rest 0.5
    CHECK(keys.at(30, 1).translation.y == doctest::Approx(0.7f));  // after its last

    const Clip& uniform = im.clips[1];
    CHECK(uniform.sample_rate == 4.0f);
    REQUIRE(uniform.frame_count == 4);
    for (uint32_t f = 0; f < 4; ++f)
      CHECK(vec_error(uniform.at(f, 0).translation,
                      {syn.uniform_t[f * 3], syn.uniform_t[f * 3 + 1], syn.uniform_t[f * 3 + 2], 0}) < 1e-7);
    CHECK(uniform.at(2, 1).translation.y == 0.5f);  // not animated: the node's rest transform

    CHECK(im.clips[2].name == "animation2");
    CHECK(im.clips[2].frame_count == 1);
    CHECK(has_note(im, "not in the skeleton"));

    const Clip& slerp = im.clips[3];
    REQUIRE(slerp.frame_count == 31);
    double slerp_error = 0.0;
    for (uint32_t f = 0; f < slerp.frame_count; ++f)
      slerp_error = std::max(
          slerp_error, quat_error(slerp.at(f, 1).rotation, expect_linear(syn.times, syn.slerp_r, 4, f / 30.0, true)));
    CHECK(slerp_error < 1e-5);

    REQUIRE(im.mesh.has_value());
    const SkinnedMesh& mesh = *im.mesh;
    check_mesh(mesh, 2, 3, 1);
    // Skin joint 0 is the child (skeleton joint 1); weights 0.5 and 0.25 normalised.
    CHECK(mesh.joints[0][0] == 1);
    CHECK(mesh.joints[0][1] == 0);
    CHECK(mesh.weights[0][0] == doctest::Approx(2.0 / 3.0));
    CHECK(mesh.weights[0][1] == doctest::Approx(1.0 / 3.0));
    CHECK(mesh.normals[0].z == doctest::Approx(1.0));  // computed: the triangle lies in z = 0, counter-clockwise
    CHECK(mesh.inverse_bind[0][13] == -1.0f);
    CHECK(mesh.inverse_bind[1][13] == -1.5f);
  }

  ImportOptions options;
  options.sample_rate = 10.0f;
  const Import ten = import_file(files[0], options);
  CHECK(ten.clips[0].frame_count == 11);
  CHECK(ten.clips[0].sample_rate == 10.0f);
  CHECK(ten.clips[0].at(1, 0).translation.x == doctest::Approx(1.0f));  // the key at 0.1 s
}

TEST_CASE("import glTF: sparse accessors and slow uniform keys") {
  Builder b;
  const int t = b.floats({0, 2000, 4000}, "SCALAR", 1);
  // Translations (0,0,0) (0,0,0) (0,0,0) with the second replaced by (1,2,3).
  const int v = b.sparse(3, "VEC3", {1}, {1, 2, 3});
  const std::string body =
      "\"nodes\":[{\"name\":\"only\"}],\"skins\":[{\"joints\":[0]}],\"animations\":[{\"samplers\":[{\"input\":" +
      std::to_string(t) + ",\"output\":" + std::to_string(v) +
      "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"translation\"}}]}]";
  TempDir dir;
  const Import im =
      import_file(dir.write("sparse.gltf", b.json(body, "data:application/octet-stream;base64," + base64(b.bin))));
  REQUIRE(im.clips.size() == 1);
  const Clip& clip = im.clips[0];
  CHECK(clip.sample_rate == doctest::Approx(1.0 / 2000.0));  // the keys' own rate, not rounded to 0 Hz
  REQUIRE(clip.frame_count == 3);
  CHECK(clip.at(0, 0).translation.y == 0.0f);
  CHECK(clip.at(1, 0).translation.y == 2.0f);
  CHECK(clip.at(2, 0).translation.z == 0.0f);
  CHECK(!im.mesh.has_value());
}

TEST_CASE("import glTF: node animation without a skin (a prop) is a clip of the moved node and its ancestors") {
  Builder b;
  const int t = b.floats({0.0f, 0.5f, 1.0f}, "SCALAR", 1);
  const int r = b.floats({0, 0, 0, 1, 0, 0.70710678f, 0, 0.70710678f, 0, 1, 0, 0}, "VEC4", 4);
  const int pos = b.floats({0, 0, 0, 0, 2, 0, 0.5f, 0, 0}, "VEC3", 3);
  // A door (with a triangle) under a room under a scene root; a lamp nothing animates. No skin anywhere.
  const std::string body =
      "\"nodes\":[{\"name\":\"house\",\"children\":[1,3]},{\"name\":\"room\",\"children\":[2],"
      "\"translation\":[1,0,0]},{\"name\":\"door\",\"mesh\":0},{\"name\":\"lamp\"}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(pos) + "}}]}],"
      "\"animations\":[{\"name\":\"open\",\"samplers\":[{\"input\":" + std::to_string(t) + ",\"output\":" +
      std::to_string(r) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":2,\"path\":\"rotation\"}}]}]";
  TempDir dir;
  const Import im =
      import_file(dir.write("door.gltf", b.json(body, "data:application/octet-stream;base64," + base64(b.bin))));
  REQUIRE(im.clips.size() == 1);
  const Clip& clip = im.clips[0];
  CHECK(clip.name == "open");
  CHECK(clip.skeleton.names == std::vector<std::string>{"house", "room", "door"});
  CHECK(clip.skeleton.parents == std::vector<int32_t>{-1, 0, 1});
  REQUIRE(clip.frame_count == 3);
  CHECK(clip.at(2, 2).rotation.y == doctest::Approx(1.0f));
  CHECK(clip.at(0, 1).translation.x == 1.0f);
  bool noted = false;
  for (const std::string& n : im.notes) noted = noted || n.find("node animation") != std::string::npos;
  CHECK(noted);
  // The door's mesh moves rigidly with the door: every vertex on joint 2 with weight 1, placed at its rest
  // position in object space (the room's translation applied), and the inverse bind undoes the door's rest.
  REQUIRE(im.mesh.has_value());
  REQUIRE(im.mesh->positions.size() == 3);
  CHECK(im.mesh->positions[1].x == 1.0f);
  CHECK(im.mesh->positions[1].y == 2.0f);
  for (size_t v = 0; v < 3; ++v) {
    CHECK(im.mesh->joints[v][0] == 2);
    CHECK(im.mesh->weights[v][0] == 1.0f);
  }
  CHECK(im.mesh->inverse_bind[2][12] == -1.0f);  // column-major: the translation column
}

TEST_CASE("import glTF: a mesh with morph targets is the morph mesh, its deltas in object space") {
  Builder b;
  const int t = b.floats({0.0f, 1.0f}, "SCALAR", 1);
  const int w = b.floats({0, 0, 1, 0.5f}, "SCALAR", 1);  // two targets' weights at two keys
  const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  const int d0 = b.floats({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", 3);
  const int d1 = b.floats({1, 0, 0, 0, 0, 0, 0, 0, 0}, "VEC3", 3);
  const int short_delta = b.floats({1, 0, 0, 0, 0, 0}, "VEC3", 3);  // two values for three vertices
  // A face under a root placed at x = 5 and scaled 2: morph targets "smile" (named) and 1 (not).
  auto body = [&](int second) {
    return "\"nodes\":[{\"name\":\"root\",\"children\":[1],\"translation\":[5,0,0],\"scale\":[2,2,2]},"
           "{\"name\":\"face\",\"mesh\":0}],"
           "\"meshes\":[{\"extras\":{\"targetNames\":[\"smile\"]},\"primitives\":[{\"attributes\":{\"POSITION\":" +
           std::to_string(pos) + "},\"targets\":[{\"POSITION\":" + std::to_string(d0) + "},{\"POSITION\":" +
           std::to_string(second) + "}]}]}],"
           "\"animations\":[{\"name\":\"talk\",\"samplers\":[{\"input\":" + std::to_string(t) + ",\"output\":" +
           std::to_string(w) + "}],\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"weights\"}}]}]";
  };
  TempDir dir;
  const std::string uri = "data:application/octet-stream;base64," + base64(b.bin);
  const Import im = import_file(dir.write("face.gltf", b.json(body(d1), uri)));
  REQUIRE(im.clips.size() == 1);
  CHECK(im.clips[0].joint_count() == 0);
  REQUIRE(im.clips[0].scalars.size() == 2);
  REQUIRE(im.morph_mesh.has_value());
  const MorphMesh& m = *im.morph_mesh;
  REQUIRE(m.mesh.positions.size() == 3);
  CHECK(m.mesh.positions[1].x == 7.0f);  // 5 + 2 * 1
  CHECK(m.mesh.positions[2].y == 2.0f);
  CHECK(m.mesh.indices == std::vector<uint32_t>{0, 1, 2});
  REQUIRE(m.mesh.inverse_bind.size() == 1);  // one joint, the identity: an identity palette draws it at rest
  CHECK(m.mesh.inverse_bind[0][0] == 1.0f);
  CHECK(m.mesh.inverse_bind[0][12] == 0.0f);
  for (size_t v = 0; v < 3; ++v) CHECK(m.mesh.joints[v][0] == 0);
  REQUIRE(m.targets.size() == 2);
  // The tracks' names, so that a clip's scalar track gives each target its weight.
  CHECK(m.targets[0].track == im.clips[0].scalars[0].name);
  CHECK(m.targets[0].track == "face/smile");
  CHECK(m.targets[1].track == "face/1");
  REQUIRE(m.targets[0].position_deltas.size() == 3);
  CHECK(m.targets[0].position_deltas[2].z == 2.0f);  // scaled by the node's 2, not translated
  CHECK(m.targets[0].position_deltas[2].x == 0.0f);
  CHECK(m.targets[1].position_deltas[0].x == 2.0f);
  CHECK(m.targets[1].position_deltas[1].x == 0.0f);

  const std::string bad = dir.write("bad_face.gltf", b.json(body(short_delta), uri));
  CHECK_THROWS_WITH_AS(import_file(bad), doctest::Contains("target 1 POSITION"), Error);
  CHECK_THROWS_WITH_AS(import_file(bad), doctest::Contains("bad_face.gltf"), Error);

  // A character without morph targets has none.
  animz::test::require_file(animz::test::kKnight);
  CHECK_FALSE(import_file(animz::test::kKnight).morph_mesh.has_value());
}

TEST_CASE("import glTF: bad input gives a clear error") {
  for (const auto& [file, words] : std::vector<std::pair<std::string, std::vector<const char*>>>{
           {"gltf_garbage.gltf", {"not a valid glTF"}},
           {"gltf_truncated.gltf", {"not a valid glTF"}},
           {"gltf_no_skin.gltf", {"no skin and no animation"}},  // not the message of a file with one
           {"gltf_missing_bin.gltf", {"not a valid glTF", "gltf_missing_bin.bin"}},
           {"gltf_cyclic_nodes.gltf", {"cycle"}},
           {"gltf_bad_joint.gltf", {"joint node 5 does not exist"}},
       }) {
    check_error(bad_file(file), words);
  }

  TempDir dir;
  // A synthetic file with its binary data and then its JSON edited.
  using Edit = std::function<void(std::string&)>;
  auto write = [&](const std::string& name, const Synthetic& syn, const Edit& edit_json, const Edit& edit_bin = {}) {
    Builder b;
    const std::string body = syn.body(b);
    if (edit_bin) edit_bin(b.bin);
    std::string json = b.json(body, "data:application/octet-stream;base64," + base64(b.bin));
    if (edit_json) edit_json(json);
    return dir.write(name, json);
  };
  auto replace = [](const std::string& from, const std::string& to) {
    return [=](std::string& s) {
      const size_t at = s.find(from);
      REQUIRE(at != std::string::npos);
      s.replace(at, from.size(), to);
    };
  };

  Synthetic nan_keys;
  nan_keys.times[2] = std::nanf("");
  check_error(write("nan_time.gltf", nan_keys, {}), {"animation 'keys' channel 0", "NaN"});

  Synthetic inf_values;
  inf_values.root_t[4] = std::numeric_limits<float>::infinity();
  check_error(write("inf_value.gltf", inf_values, {}), {"animation 'keys' channel 0 output", "NaN or infinite"});

  Synthetic decreasing;
  decreasing.times = {0.0f, 0.5f, 0.4f, 1.0f};
  check_error(write("decreasing.gltf", decreasing, {}), {"channel 0", "decrease"});

  Synthetic endless;
  endless.times[3] = 1e9f;
  check_error(write("endless.gltf", endless, {}), {"animation 'keys'", "more than the limit"});

  Synthetic short_output;
  short_output.root_t.resize(9);
  check_error(write("short_output.gltf", short_output, {}), {"channel 0", "3 output values for 4 keyframes"});

  const Synthetic ok;
  check_error(write("overrun.gltf", ok, replace("\"count\":4,", "\"count\":400000,")), {"run past the end"});
  check_error(write("huge_count.gltf", ok,
                    replace("{\"bufferView\":0,\"componentType\":5126,\"count\":4,",
                            "{\"componentType\":5126,\"count\":100000000000,")),
              {"elements without data"});
  check_error(write("bad_view.gltf", ok, replace("{\"bufferView\":0,", "{\"bufferView\":77,")),
              {"buffer view 77 does not exist"});
  // JOINTS_0 holds ubytes 0,1,0,0 1,0,0,0 0,1,0,0: point the first vertex's main influence past the skin.
  check_error(write("bad_joint_index.gltf", ok, {},
                    [](std::string& bin) {
                      const size_t at = bin.find(std::string("\x00\x01\x00\x00\x01\x00\x00\x00\x00\x01\x00\x00", 12));
                      REQUIRE(at != std::string::npos);
                      bin[at] = 9;
                    }),
              {"vertex 0 has joint 9", "the skin has 2 joints"});

  Builder b;
  const std::string body = ok.body(b);
  const std::string whole = glb(b.json(body, ""), b.bin);
  CHECK(import_error(dir.write("whole.glb", whole)).empty());
  check_error(dir.write("truncated.glb", whole.substr(0, whole.size() / 2)), {"not a valid glTF"});
  check_error(dir.write("garbage.glb", std::string("glTF\x02\x00\x00\x00\xff\xff\xff\xff garbage", 20)),
              {"not a valid glTF"});
}

TEST_CASE("import glTF: external files stay inside the glTF's folder or one the caller names") {
  TempDir dir;
  const Synthetic syn;
  Builder b;
  const std::string body = syn.body(b);
  fs::create_directories(dir.path / "assets" / "model");
  dir.write("outside.bin", b.bin);             // a real buffer, one folder above the glTF
  dir.write("assets/model/inside.bin", b.bin);
  const std::string model = (dir.path / "assets" / "model").string();
  auto gltf = [&](const std::string& name, const std::string& uri) {
    return dir.write("assets/model/" + name, b.json(body, uri));
  };
  CHECK(import_error(gltf("inside.gltf", "inside.bin")).empty());
  CHECK(import_error(gltf("dotted.gltf", "./../model/inside.bin")).empty());  // ".." that stays inside

  // The reproducer: a buffer uri climbing to /etc/hostname was resolved and read.
  for (const auto& [name, uri] : std::vector<std::pair<std::string, std::string>>{
           {"etc.gltf", "../../../../../../etc/hostname"},
           {"encoded.gltf", "%2e%2e/%2e%2e/outside.bin"},  // tinygltf URL-decodes URIs
           {"parent.gltf", "../../outside.bin"}}) {
    const std::string path = gltf(name, uri);
    CAPTURE(uri);
    const std::string message = import_error(path);
    CHECK(message.find(path + ": external file") == 0);
    CHECK(message.find("is outside the glTF's folder " + fs::weakly_canonical(model).string()) != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
  }
  // tinygltf joins an absolute URI to the glTF's folder: /etc/hostname is looked for inside it, not read.
  const std::string absolute = import_error(gltf("absolute.gltf", "/etc/hostname"));
  CHECK(absolute.find("File not found : /etc/hostname") != std::string::npos);
  CHECK(absolute.find('\n') == std::string::npos);
  // A symlink inside the folder that leads out of it is outside too.
  fs::create_symlink(dir.path / "outside.bin", dir.path / "assets/model/link.bin");
  CHECK(import_error(gltf("link.gltf", "link.bin")).find("is outside the glTF's folder") != std::string::npos);

  // A folder the caller names is allowed, and only that one.
  ImportOptions allow;
  allow.resource_folders = {dir.path.string()};
  const Import ok = import_file(gltf("allowed.gltf", "../../outside.bin"), allow);
  CHECK(ok.clips.size() == 4);
  ImportOptions other;
  other.resource_folders = {(dir.path / "assets").string()};
  CHECK_THROWS_AS(import_file(gltf("other.gltf", "../../outside.bin"), other), Error);

  // Not a regular file: refused by the one reader, never blocked on.
  REQUIRE(::mkfifo((dir.path / "assets/model/fifo.bin").c_str(), 0600) == 0);
  CHECK(import_error(gltf("fifo.gltf", "fifo.bin")).find("not a valid glTF") != std::string::npos);
  CHECK(import_error("/dev/zero").find("unknown file type") != std::string::npos);
  const std::string fifo_gltf = (dir.path / "assets/model/pipe.gltf").string();
  REQUIRE(::mkfifo(fifo_gltf.c_str(), 0600) == 0);
  CHECK(import_error(fifo_gltf).find(fifo_gltf + ": is a FIFO (named pipe), not a regular file") == 0);
}

TEST_CASE("import glTF: loader errors are one line of bounded length, whatever the data URI") {
  TempDir dir;
  const Synthetic syn;
  Builder b;
  const std::string body = syn.body(b);
  const std::string big(300000, 'A');  // a 300 KB payload the loader's messages used to echo whole
  const std::string good = b.json(body, "data:application/octet-stream;base64," + base64(b.bin));
  auto edit = [&](std::string json, const std::string& from, const std::string& to) {
    const size_t at = json.find(from);
    REQUIRE(at != std::string::npos);
    return json.replace(at, from.size(), to);
  };
  const std::string uri = "data:application/octet-stream;base64," + base64(b.bin);
  const std::vector<std::string> bad = {
      edit(good, uri, "data:application/octet-stream;base64," + big + "!!"),     // not base64
      edit(good, uri, "data:application/octet-stream;base64," + big),            // wrong byteLength
      edit(good, uri, "data:text/weird;base64," + big),                          // unknown media type
      edit(good, "\"buffers\"", "\"buffers\":[{\"uri\":\"data:," + big + "\"}],\"x\""),  // no byteLength
      good.substr(0, good.size() / 2) + big,                                     // truncated JSON
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    CAPTURE(i);
    const std::string path = dir.write("bad" + std::to_string(i) + ".gltf", bad[i]);
    const std::string message = import_error(path);
    CHECK(message.find(path + ": ") == 0);
    CHECK(message.find('\n') == std::string::npos);
    CHECK(message.size() < path.size() + 400);
  }
}

TEST_CASE("sample rates and durations outside sane bounds: one clear message from every importer") {
  TempDir dir;
  // glTF keys 1e30 s apart (1e-30 Hz) used to import, and then play for 1e30 s.
  Synthetic slow;
  slow.uniform_times = {0.0f, 1e30f, 2e30f, 3e30f};
  Builder b;
  const std::string body = slow.body(b);
  const std::string path = dir.write("slow.gltf", b.json(body, "data:application/octet-stream;base64," + base64(b.bin)));
  check_error(path, {"keyframes from 0 s to", "more than the limit of 86400 s (one day)"});
  ImportOptions fast;
  fast.sample_rate = 1e6f;
  Builder b2;
  const std::string body2 = Synthetic().body(b2);
  const std::string ok = dir.write("ok.gltf", b2.json(body2, "data:application/octet-stream;base64," + base64(b2.bin)));
  try {
    import_file(ok, fast);
    FAIL("a 1 MHz resampling rate was accepted");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("sample rate 1e+06 Hz is outside [1e-05, 10000] Hz") != std::string::npos);
  }

  // ACL sjson: 1e+300 was "not positive"; 1e-30 was accepted.
  const std::string bones = "bones = [ { name = \"a\" parent = \"\" } ]\n";
  for (const char* rate : {"1e+300", "1e-30", "-5"}) {
    CAPTURE(rate);
    check_error(dir.write(std::string("rate") + rate + ".acl.sjson",
                          "version = 5\nclip = { num_samples = 2 sample_rate = " + std::string(rate) + " }\n" + bones),
                {":2:", "is outside [1e-05, 10000] Hz"});
  }
  // No sample data at all: num_samples is bounded before a rest pose is repeated for it.
  check_error(dir.write("unbacked.acl.sjson", "version = 5\nclip = { num_samples = 8000000 sample_rate = 100 }\n" + bones),
              {":2:", "num_samples = 8000000 x 1 bones with no sample data", "more than the limit of 1048576"});
  check_error(dir.write("long.acl.sjson", "version = 5\nclip = { num_samples = 1000000 sample_rate = 1 }\n" + bones),
              {"a duration of 999999 s is more than the limit of 86400 s"});

  // BVH: a frame time of 1e30 s (1e-30 Hz), and a day and more of frames.
  const std::string hierarchy = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n";
  check_error(dir.write("slow.bvh", hierarchy + "MOTION\nFrames: 2\nFrame Time: 1e30\n0\n0\n"),
              {":13:", "Frame Time: 1e+30 s: sample rate 1e-30 Hz is outside [1e-05, 10000] Hz"});
  std::string day = hierarchy + "MOTION\nFrames: 90000\nFrame Time: 1\n";
  for (int i = 0; i < 90000; ++i) day += "0\n";
  check_error(dir.write("day.bvh", day), {"Frames: 90000 at Frame Time: 1 s", "more than the limit of 86400 s"});
}

TEST_CASE("import BVH: bad input gives a clear error") {
  for (const auto& [file, words] : std::vector<std::pair<std::string, std::vector<const char*>>>{
           {"bvh_truncated_hierarchy.bvh", {":10:", "ends inside the hierarchy"}},
           {"bvh_truncated_motion.bvh", {"ends after 2 of 3 frames"}},
           {"bvh_short_line.bvh", {":20:", "frame 1 has 8 values", "9"}},
           {"bvh_long_line.bvh", {":20:", "frame 1 has more than the 9 values"}},
           {"bvh_nan.bvh", {":20:", "'nan' is not a finite number"}},
           {"bvh_zero_frames.bvh", {":17:", "no frames"}},
           {"bvh_absurd_frames.bvh", {":17:", "Frames: 1000000000000", "needs at least"}},
           {"bvh_negative_frames.bvh", {":17:", "Frames: -3", "not a whole number"}},
           {"bvh_zero_frame_time.bvh", {":18:", "Frame Time: 0"}},
           {"bvh_channels_mismatch.bvh", {":10:", "'Leg'", "CHANNELS 3 lists 2 channel names"}},
       }) {
    check_error(bad_file(file), words);
  }
  TempDir dir;
  // "\x7f" ends before "ELF": a hex escape would swallow the E and F.
  check_error(dir.write("garbage.bvh", std::string("\x7f" "ELF\x02\x01\x01\x00 binary \xff\xfe junk", 24)),
              {":1:", "expected 'HIERARCHY'"});
  check_error(dir.write("empty.bvh", ""), {"expected 'HIERARCHY'"});
  check_error(dir.write("no_motion.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n"), {"no MOTION"});
  check_error(dir.write("deep.bvh", "HIERARCHY\n" + std::string(100000, '{')), {":2:", "unexpected '{"});
  std::string nested = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 1; i < 20000; ++i) nested += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  check_error(dir.write("nested.bvh", nested), {"ends inside the hierarchy"});
  check_error(dir.write("duplicate.bvh",
                        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n"
                        "JOINT a\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\n"),
              {":6:", "'a' is used twice"});
  check_error(dir.write("noise_after_time.bvh",
                        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n"
                        "MOTION\nFrames: 1\nFrame Time: 0.1 12\n0\n"),
              {":13:", "after the frame time"});
  check_error(dir.write("word.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 zero\n"), {":4:", "OFFSET z", "'zero'"});
  check_error(dir.write("bad.unknown", "x"), {"unknown file type"});
}

TEST_CASE("import ACL sjson: bad input gives a clear error") {
  for (const auto& [file, words] : std::vector<std::pair<std::string, std::vector<const char*>>>{
           {"sjson_truncated.acl.sjson", {":41:", "end of the file", "truncated"}},
           {"sjson_nan.acl.sjson", {":34:", "track 'root' rotations sample 1", "not a finite number"}},
           {"sjson_cyclic_parents.acl.sjson", {"cyclic parents", "'root' -> 'child' -> 'root'"}},
           {"sjson_zero_samples.acl.sjson", {":6:", "num_samples = 0"}},
           {"sjson_absurd_samples.acl.sjson", {":6:", "num_samples = 1000000000000"}},
           {"sjson_huge_samples_no_tracks.acl.sjson", {":6:", "4000000000", "more than the limit"}},
           {"sjson_sample_count_mismatch.acl.sjson", {"track 'root' rotations: 2 samples", "num_samples is 3"}},
           {"sjson_unknown_parent.acl.sjson", {":19:", "parent 'pelvis' is not a bone"}},
           {"sjson_not_unit.acl.sjson", {"not a unit quaternion (length 2)"}},
           {"sjson_short_sample.acl.sjson", {":39:", "translations sample 1: 2 values, expected 3"}},
           {"sjson_garbage.acl.sjson", {":3:", "unexpected character '@'"}},
       }) {
    check_error(bad_file(file), words);
  }
  TempDir dir;
  const std::string head = "version = 5\nclip = { num_samples = 1 sample_rate = 30 }\n";
  check_error(dir.write("binary.acl.sjson", std::string("\x00\x01\x02\x03\xff", 5)), {":1:", "unexpected character"});
  check_error(dir.write("empty.acl.sjson", ""), {"no 'version'"});
  check_error(dir.write("new.acl.sjson", "version = 6\n"), {":1:", "version 6"});
  check_error(dir.write("list.acl.sjson", "version = 5\ntrack_list = { }\n"), {":2:", "track list"});
  check_error(dir.write("nobones.acl.sjson", head + "bones = [ ]\n"), {"no bones"});
  check_error(
      dir.write("dup.acl.sjson", head + "bones = [ { name = \"a\" parent = \"\" } { name = \"a\" parent = \"\" } ]\n"),
      {"'a' is used twice"});
  check_error(dir.write("self.acl.sjson", head + "bones = [ { name = \"a\" parent = \"a\" } ]\n"),
              {"cyclic parents: 'a' -> 'a'"});
  check_error(dir.write("track.acl.sjson",
                        head + "bones = [ { name = \"a\" parent = \"\" } ]\ntracks = [ { name = \"b\" } ]\n"),
              {":4:", "track 'b' names no bone"});
  check_error(dir.write("deep.acl.sjson", "version = 5\nfuture = " + std::string(100000, '[')),
              {":2:", "nested more than"});
  check_error(dir.write("comment.acl.sjson", "version = 5 /* never closed\n\n"), {":1:", "unterminated"});
  check_error(dir.write("string.acl.sjson", head + "bones = [ { name = \"a\n"), {":3:", "unterminated string"});
  check_error(
      dir.write("hex.acl.sjson",
                "version = 5\nclip = { num_samples = 1 sample_rate = 30 is_binary_exact = true }\n"
                "bones = [ { name = \"a\" parent = \"\" bind_translation = [ \"0\" \"7FF8000000000000\" \"0\" ] } ]\n"),
      {":3:", "not a finite number"});
  check_error(dir.write("rate.acl.sjson", "version = 5\nclip = { num_samples = 1 sample_rate = -30 }\n"),
              {":2:", "sample_rate"});
  check_error(
      dir.write("distance.acl.sjson", head + "bones = [ { name = \"a\" parent = \"\" vertex_distance = 0 } ]\n"),
      {":3:", "vertex_distance = 0 is not positive"});
}
