#include "scene.h"

#include <animz/compression/clip.h>

#include "skinning.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace animz::view {

using namespace animz::offline;

namespace {

// Appends a capsule around segment a-b (a sphere when a == b) of radius r, rigidly skinned to joint.
void add_capsule(SkinnedMesh& m, glm::vec3 a, glm::vec3 b, float r, uint16_t joint) {
  constexpr int kSegments = 12, kRings = 4;  // around the axis; per hemisphere, pole to equator
  glm::vec3 d = b - a;
  const float length = glm::length(d);
  d = length > 0.0f ? d / length : glm::vec3(0, 1, 0);
  // Any unit vector not parallel to d gives the radial basis.
  const glm::vec3 helper = std::fabs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  const glm::vec3 u = glm::normalize(glm::cross(helper, d)), v = glm::cross(d, u);
  const uint32_t base = uint32_t(m.positions.size());
  const float quarter = std::numbers::pi_v<float> * 0.5f;
  // Rings from the pole behind a to a's equator, then from b's equator to the pole beyond b.
  for (int ring = 0; ring < 2 * (kRings + 1); ++ring) {
    const bool at_b = ring > kRings;
    const float alpha = at_b ? quarter * float(ring - kRings - 1) / kRings : -quarter + quarter * float(ring) / kRings;
    const glm::vec3 center = at_b ? b : a;
    for (int s = 0; s <= kSegments; ++s) {
      const float theta = 2.0f * std::numbers::pi_v<float> * float(s) / kSegments;
      const glm::vec3 radial = std::cos(theta) * u + std::sin(theta) * v;
      const glm::vec3 n = std::cos(alpha) * radial + std::sin(alpha) * d;
      const glm::vec3 p = center + r * n;
      m.positions.push_back({p.x, p.y, p.z});
      m.normals.push_back({n.x, n.y, n.z});
      m.joints.push_back({joint, 0, 0, 0});
      m.weights.push_back({1.0f, 0.0f, 0.0f, 0.0f});
    }
  }
  const uint32_t row = kSegments + 1;
  for (uint32_t ring = 0; ring + 1 < 2 * (kRings + 1); ++ring)
    for (uint32_t s = 0; s < uint32_t(kSegments); ++s) {
      const uint32_t q0 = base + ring * row + s, q1 = q0 + 1, q2 = q0 + row, q3 = q2 + 1;
      m.indices.insert(m.indices.end(), {q0, q1, q2, q1, q3, q2});  // counter-clockwise seen from outside
    }
}

bool same_skeleton(const Skeleton& a, const Skeleton& b) { return a.names == b.names && a.parents == b.parents; }

void check_mesh(const SkinnedMesh& m, const Skeleton& s, const std::string& path) {
  for (const auto& j : m.joints)
    for (uint16_t i : j)
      if (i >= s.joint_count())
        throw Error(path + ": mesh vertex uses joint " + std::to_string(i) + " of " + std::to_string(s.joint_count()));
}

}  // namespace

SkinnedMesh build_capsule_body(const Skeleton& skeleton) {
  const uint32_t n = skeleton.joint_count();
  std::vector<Transform> object(n);
  local_to_object(skeleton, skeleton.rest.data(), object.data());
  Bounds joints;
  for (const Transform& t : object) joints.add(to_glm(t.translation));
  const glm::vec3 extent = joints.size();
  float height = std::max({extent.x, extent.y, extent.z});
  if (!(height > 0.0f)) height = 1.0f;

  SkinnedMesh m;
  m.inverse_bind.resize(n);
  for (uint32_t j = 0; j < n; ++j) m.inverse_bind[j] = to_array(glm::inverse(to_glm_matrix(object[j])));

  // Torso bones (those leading to three or more leaves: spine to arms and head) are thick; limb bones scale
  // with their length, clamped so that fingers and toes stay visible and long bones stay limbs.
  std::vector<uint32_t> leaves(n, 0);
  std::vector<bool> has_child(n, false);
  for (uint32_t j = n; j-- > 0;) {
    if (leaves[j] == 0) leaves[j] = 1;  // no child added any: a leaf
    const int32_t p = skeleton.parents[j];
    if (p >= 0) leaves[size_t(p)] += leaves[j], has_child[size_t(p)] = true;
  }
  std::vector<float> incoming(n, 0.02f * height);  // radius of the bone ending at each joint
  std::vector<glm::vec3> direction(n, glm::vec3(0, 1, 0));
  for (uint32_t j = 0; j < n; ++j) {
    const int32_t p = skeleton.parents[j];
    if (p < 0) continue;
    const glm::vec3 a = to_glm(object[size_t(p)].translation), b = to_glm(object[j].translation);
    const float length = glm::length(b - a);
    if (length < 1e-3f * height) {  // coincident joints (BVH often has them): nothing to draw
      incoming[j] = incoming[size_t(p)];
      direction[j] = direction[size_t(p)];
      continue;
    }
    incoming[j] = leaves[j] >= 3 ? 0.07f * height : std::clamp(0.22f * length, 0.02f * height, 0.045f * height);
    direction[j] = (b - a) / length;
    add_capsule(m, a, b, incoming[j], uint16_t(p));
  }
  // A sphere closes every leaf; the highest leaf in the rest pose is taken for the head and made head-sized.
  uint32_t head = n;
  for (uint32_t j = 0; j < n; ++j)
    if (!has_child[j] && (head == n || object[j].translation.y > object[head].translation.y)) head = j;
  for (uint32_t j = 0; j < n; ++j) {
    if (has_child[j]) continue;
    const glm::vec3 c = to_glm(object[j].translation);
    if (j == head && n > 2) {
      const float r = 0.065f * height;
      add_capsule(m, c + 0.7f * r * direction[j], c + 0.7f * r * direction[j], r, uint16_t(j));
    } else {
      add_capsule(m, c, c, incoming[j], uint16_t(j));
    }
  }
  return m;
}

Scene load_scene(const std::string& path, const ImportOptions& options) {
  Import imported = import_file(path, options);
  if (imported.clips.empty()) throw Error(path + ": the file has no animation clips");
  Scene scene;
  scene.path = path;
  scene.clips = std::move(imported.clips);
  scene.notes = std::move(imported.notes);
  if (imported.mesh) {
    scene.meshes.push_back(std::move(*imported.mesh));
    scene.mesh_generated.push_back(false);
  }
  std::vector<size_t> built_for(scene.meshes.size(), SIZE_MAX);  // per mesh: the clip a body was built for
  for (size_t c = 0; c < scene.clips.size(); ++c) {
    const Clip& clip = scene.clips[c];
    if (clip.joint_count() == 0 && imported.morph_mesh) {
      if (scene.morph_mesh == SIZE_MAX) {
        scene.morph_mesh = scene.meshes.size();
        scene.meshes.push_back(std::move(imported.morph_mesh->mesh));
        scene.mesh_generated.push_back(false);
        built_for.push_back(SIZE_MAX);
        scene.morph_targets = std::move(imported.morph_mesh->targets);
      }
      scene.mesh_of_clip.push_back(scene.morph_mesh);
      continue;
    }
    size_t chosen = scene.meshes.size();
    for (size_t m = 0; m < scene.meshes.size() && chosen == scene.meshes.size(); ++m) {
      // The file's mesh fits any clip with its joint count; a generated body only its own skeleton.
      const bool fits = m != scene.morph_mesh && scene.meshes[m].inverse_bind.size() == clip.joint_count() &&
                        (built_for[m] == SIZE_MAX || same_skeleton(clip.skeleton, scene.clips[built_for[m]].skeleton));
      if (fits) chosen = m;
    }
    if (chosen == scene.meshes.size()) {
      scene.meshes.push_back(build_capsule_body(clip.skeleton));
      scene.mesh_generated.push_back(true);
      built_for.push_back(c);
      scene.notes.push_back("viewer: built a capsule body for clip '" + clip.name + "' (" +
                            std::to_string(scene.meshes.back().positions.size()) + " vertices)");
    }
    check_mesh(scene.meshes[chosen], clip.skeleton, path);
    scene.mesh_of_clip.push_back(chosen);
  }
  return scene;
}

std::vector<glm::vec3> clip_points(const Clip& clip, const SkinnedMesh& mesh, uint32_t samples) {
  std::vector<glm::vec3> points;
  const uint32_t count = std::max(1u, std::min(samples, clip.frame_count));
  const size_t stride = std::max<size_t>(1, mesh.positions.size() / 2000);  // framing needs no more
  std::vector<Transform> object;
  std::vector<glm::mat4> palette;
  std::vector<glm::vec3> skinned;
  for (uint32_t k = 0; k < count; ++k) {
    const uint32_t frame = count == 1 ? 0 : uint32_t(std::lround(double(k) * (clip.frame_count - 1) / (count - 1)));
    // Not &clip.at(frame, 0): a clip with no joint has no sample to refer to.
    skinning_palette(clip.skeleton, mesh, clip.samples.data() + size_t(frame) * clip.joint_count(), object, palette);
    skin_positions(mesh, palette, skinned);
    for (size_t v = 0; v < skinned.size(); v += stride) points.push_back(skinned[v]);
    // Joints only without a mesh: rig controls (IK targets, poles) can sit far outside the body.
    if (skinned.empty())
      for (const Transform& t : object) points.push_back(to_glm(t.translation));
  }
  return points;
}

}  // namespace animz::view
