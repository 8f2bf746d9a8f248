#include "skinning.h"

#include <animz/compression/clip.h>

#include "math.h"

#include <algorithm>

namespace animz::view {

using namespace animz::offline;

void skinning_palette(const Skeleton& skeleton, const SkinnedMesh& mesh, const Transform* local,
                      std::vector<Transform>& object, std::vector<glm::mat4>& palette) {
  const uint32_t n = skeleton.joint_count();
  object.resize(n);
  // A morph mesh drawn for a clip with no joint has one joint of its own, the identity.
  palette.assign(std::max<size_t>(n, mesh.inverse_bind.size()), glm::mat4(1.0f));
  local_to_object(skeleton, local, object.data());
  for (uint32_t j = 0; j < n; ++j) {
    const glm::mat4 bind = j < mesh.inverse_bind.size() ? to_mat4(mesh.inverse_bind[j]) : glm::mat4(1.0f);
    palette[j] = to_glm_matrix(object[j]) * bind;
  }
}

void skin_positions(const SkinnedMesh& mesh, const std::vector<glm::mat4>& palette, std::vector<glm::vec3>& out) {
  out.resize(mesh.positions.size());
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::vec4 p(to_glm(mesh.positions[v]), 1.0f);
    glm::vec4 s(0.0f);
    for (size_t i = 0; i < 4; ++i) {
      const float w = mesh.weights[v][i];
      if (w != 0.0f) s += w * (palette[mesh.joints[v][i]] * p);
    }
    out[v] = glm::vec3(s);
  }
}

}  // namespace animz::view
