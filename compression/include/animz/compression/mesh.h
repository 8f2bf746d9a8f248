// animz compression: a skinned mesh, as importers produce it and as the mesh error metric (metric.h) reads it.
#pragma once

#include <animz/runtime/transform.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace animz::offline {

// A skinned triangle mesh, in the skeleton's object space (metres), for the viewer and the mesh error metric.
// It skins as glTF defines: v' = sum of weight * object(joint) * inverse_bind[joint] * v. When the file's rest pose
// is its bind pose, the unskinned positions lie on the rest pose. When it is not (Castle Game Engine's characters
// keep an animation pose in their nodes; a note says so), only a skinned pose places the mesh.
struct SkinnedMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  // The 4 largest influences of each vertex (what a GPU skins with): skeleton joint indices and weights in
  // [0, 1]; importers make them sum to 1.
  std::vector<std::array<uint16_t, 4>> joints;
  std::vector<std::array<float, 4>> weights;
  // Every influence, when some vertex has more than 4 (glTF JOINTS_1/WEIGHTS_1 and further sets), with the
  // weights a glTF client skins with (normalised to sum 1 over all of them): vertex v's are
  // influences[influence_first[v] .. influence_first[v + 1]). Empty otherwise (joints and weights are then all
  // of them). The error metric and mesh_error (error.h) read these when present.
  struct Influence {
    uint16_t joint = 0;
    float weight = 0.0f;
  };
  std::vector<Influence> influences;
  std::vector<uint32_t> influence_first;  // positions.size() + 1 entries, or none
  std::vector<uint32_t> indices;                // triangles
  // Per skeleton joint, column-major 4x4: object space -> that joint's bind space. Identity for joints no skin uses
  // (the inverse of its rest pose for a joint that only carries meshes without a skin, which move rigidly with it).
  std::vector<std::array<float, 16>> inverse_bind;

  // Calls f(joint, weight) for every influence of vertex v (zero weights included): all of them, not only the 4
  // largest. v < positions.size(); the mesh must be valid (metric.h's validate).
  template <typename F>
  void for_each_influence(size_t v, F&& f) const {
    if (influence_first.empty()) {
      for (size_t i = 0; i < 4; ++i) f(joints[v][i], weights[v][i]);
      return;
    }
    for (uint32_t k = influence_first[v]; k < influence_first[v + 1]; ++k) f(influences[k].joint, influences[k].weight);
  }

  // The joint with the largest weight on vertex v (the first of equal ones), for reports. v < positions.size().
  uint32_t main_joint(size_t v) const {
    size_t best = 0;
    for (size_t i = 1; i < 4; ++i)
      if (weights[v][i] > weights[v][best]) best = i;
    return joints[v][best];
  }
};

// One morph target of a MorphMesh: what it adds to each vertex at weight 1.
struct MorphTarget {
  std::string track;                  // the scalar track holding its weight: "<node>/<target name>", as imported
  std::vector<Vec3> position_deltas;  // one per mesh vertex (0 on the vertices of other nodes' meshes), object space
  std::vector<Vec3> normal_deltas;    // the same for normals (unnormalised), or empty
};

// The meshes of the nodes that have morph targets, unskinned, placed by their nodes' rest transforms: vertex v
// at weights w is positions[v] + sum_i w_i * targets[i].position_deltas[v] (glTF morphing). For drawing clips of
// morph weights (the viewer); the error metrics do not read it. Every vertex is on joint 0 with weight 1 and
// inverse_bind holds one identity, so an identity palette draws it where it rests.
struct MorphMesh {
  SkinnedMesh mesh;
  std::vector<MorphTarget> targets;
};

}  // namespace animz::offline
