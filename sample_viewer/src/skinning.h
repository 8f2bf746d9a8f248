// animz-view: linear blend skinning on the CPU, for framing and for error figures. The GPU does the same sums in
// the vertex shader (renderer.cpp); keep the two in step.
#pragma once

#include <animz/compression/import.h>

#include <glm/glm.hpp>

#include <vector>

namespace animz::view {

using namespace animz::offline;

// Object-space transforms from local ones (animz::offline::local_to_object, the error metric's qvv composition) and the
// skinning palette: palette[j] = object(j) * inverse_bind[j]; joints of the mesh past the skeleton's are the
// identity (a morph mesh for a clip with no joint). Cost: O(joints).
void skinning_palette(const Skeleton& skeleton, const SkinnedMesh& mesh, const Transform* local,
                      std::vector<Transform>& object, std::vector<glm::mat4>& palette);

// Skinned positions of every vertex. Cost: O(vertices x 4).
void skin_positions(const SkinnedMesh& mesh, const std::vector<glm::mat4>& palette, std::vector<glm::vec3>& out);

}  // namespace animz::view
