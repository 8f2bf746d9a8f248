// animz compression: importers for glTF 2.0, BVH motion capture and ACL's raw clip format (.acl.sjson).
// Every importer throws animz::offline::Error with "file: where: what" on bad input and never crashes.
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/mesh.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace animz::offline {

struct ImportOptions {
  // Resampling rate for glTF; 0 keeps each clip's own rate when its keyframes are uniformly spaced, else 30 Hz.
  // A glTF clip starts at its first keyframe and has round(duration * rate) + 1 frames; the last one clamps to the
  // last key. BVH and ACL clips keep the rate they are stored at.
  float sample_rate = 0.0f;
  // Metres per BVH unit; 0 guesses from the rest pose's size (its largest extent, End Sites included), assuming a
  // human-sized character: the one of 1 mm, 1 cm, 1 inch, 5.6444 cm (CMU's conversions) and 1 m closest to 1.7 m.
  float bvh_unit = 0.0f;
  // Joint names whose shell distance becomes 1 m.
  std::vector<std::string> high_accuracy;
  // Folders besides the glTF's own from which its external buffers and images may be read. A URI that resolves
  // (after "..", and symlinks) anywhere else is refused, so a file cannot make the importer read, say, /etc.
  std::vector<std::string> resource_folders;
};

struct Import {
  std::vector<Clip> clips;            // a glTF file gives one clip per animation (none when it has none)
  // glTF only: the first skin's skinned meshes (every primitive, every JOINTS_n/WEIGHTS_n set), with every mesh
  // without a skin on or below a joint node as rigidly bound to that joint; without a skin, the meshes of the
  // animated nodes and their descendants, each bound to its nearest animated node.
  std::optional<SkinnedMesh> mesh;
  std::optional<MorphMesh> morph_mesh;  // glTF only: the meshes with morph targets (none: nullopt)
  Skeleton mesh_skeleton;             // the skeleton mesh's joint indices refer to (also when there are no clips)
  std::vector<int> joint_nodes;       // glTF only: the node index of each joint of the clips' skeleton
  std::vector<std::string> notes;     // what the importer chose or ignored (the BVH unit, channels skipped, ...)
};

// Picks the importer by extension: .gltf, .glb, .bvh, .acl.sjson (or .sjson).
Import import_file(const std::string& path, const ImportOptions& options = {});

// The skeleton is every skin's joints and their ancestors (unnamed nodes are named node_<index>); .gltf with
// external or data-URI buffers, or .glb (told apart by content).
Import import_gltf(const std::string& path, const ImportOptions& options = {});
Import import_bvh(const std::string& path, const ImportOptions& options = {});
// Decimal or binary-exact; centimetres become metres and each bone's vertex_distance its shell distance.
Import import_acl_sjson(const std::string& path, const ImportOptions& options = {});

}  // namespace animz::offline
