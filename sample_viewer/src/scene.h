// animz-view: what a source file gives the viewer: its clips and, per clip, a skinned mesh to draw. BVH (and
// glTF without a skin) has no mesh, so the viewer builds a body of capsules around the bones.
#pragma once

#include <animz/compression/import.h>

#include "math.h"

#include <cstdint>
#include <string>
#include <vector>

namespace animz::view {

using namespace animz::offline;

struct Scene {
  std::string path;
  std::vector<Clip> clips;
  std::vector<SkinnedMesh> meshes;   // the file's own mesh and/or generated bodies
  std::vector<size_t> mesh_of_clip;  // clips[i] is drawn with meshes[mesh_of_clip[i]]
  std::vector<bool> mesh_generated;  // per mesh: a capsule body, not the file's
  // A clip with no joint (morph weights only: AnimatedMorphCube) is drawn with the file's morph mesh
  // (Import::morph_mesh), deformed on the CPU by the clip's scalar tracks of its targets' names.
  size_t morph_mesh = SIZE_MAX;            // its index in meshes, or SIZE_MAX
  std::vector<MorphTarget> morph_targets;  // its targets
  std::vector<std::string> notes;    // the importer's notes, then the viewer's

  const SkinnedMesh& mesh(size_t clip) const { return meshes[mesh_of_clip[clip]]; }
};

// Imports path (animz::offline::import_file) and pairs each clip with a mesh. Throws animz::offline::Error.
Scene load_scene(const std::string& path, const ImportOptions& options = {});

// A body of capsules around the bones of skeleton in its rest pose: one capsule per parent-child bone, rigidly
// skinned to the parent (the joint that swings it), and a sphere at every leaf joint. Radii scale with bone
// length, clamped to a share of the skeleton's height, so it reads as a body at any unit. Object space.
SkinnedMesh build_capsule_body(const Skeleton& skeleton);

// Where the character goes over the clip: the mesh skinned at `samples` evenly spaced frames (fewer when the
// clip is shorter), at most about 2000 vertices a frame; the joints when the mesh is empty. Object space. Cost:
// O(samples x (vertices + joints)).
std::vector<glm::vec3> clip_points(const Clip& clip, const SkinnedMesh& mesh, uint32_t samples = 24);

}  // namespace animz::view
