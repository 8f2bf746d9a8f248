// glTF through tinygltf, shared by the importer (import_gltf.cpp) and the writers (export_gltf*.cpp): loading a
// file under the importer's rules, and the animation data both writers produce (internal).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/import.h>

#include <tiny_gltf.h>

#include <map>
#include <string>
#include <vector>

namespace animz::offline::gltf {

struct Loaded {
  tinygltf::Model model;
  std::vector<std::string> notes;  // the loader's warnings, one line each, naming the file
  // With keep_images: the encoded bytes (PNG, JPEG, ...) of each image stored under a uri (a file beside the
  // glTF or a data URI), by image index. Images in a bufferView stay there.
  std::map<int, std::vector<unsigned char>> image_bytes;
};

// Reads path (.gltf with external or data-URI buffers, or .glb, told apart by content) with the importer's
// rules: one bounded reader, external files only inside the glTF's folder or options.resource_folders, no
// image decoding. Throws Error "path: what is wrong".
Loaded load(const std::string& path, const ImportOptions& options, bool keep_images);

// import_gltf's clips, mesh and notes from a loaded model (Import::joint_nodes included). Throws Error.
Import import_model(const std::string& path, const Loaded& loaded, const ImportOptions& options);

// The scalar tracks the importer makes of a node's morph targets (its mesh's first primitive's), one per target:
// "<node>/<target name>" from the mesh's extras.targetNames when present, else "<node>/<index>" (an unnamed node
// is "node_<index>"). Empty when the node has no mesh or no morph targets. The writers find a node's tracks by it.
std::vector<std::string> morph_track_names(const tinygltf::Model& m, int node);

enum class Path { Translation, Rotation, Scale };

// The key times of a clip written to glTF: start_time + f / sample_rate, on the source's timeline.
std::vector<float> key_times(const Clip& clip);
// One joint's values at every frame: xyzw rotations kept in one hemisphere from key to key (glTF's slerp need
// not take the short way), or xyz translations or scales.
std::vector<float> key_values(const Clip& clip, uint32_t joint, Path path);

// The keys of a weights channel: at each frame, the value of each track in turn (glTF's count = keys x targets).
// The tracks have one component each.
std::vector<float> weight_values(const std::vector<const ScalarTrack*>& tracks, uint32_t frame_count);

// Appends values to buffer `buffer` as a new buffer view (4-byte aligned) and returns a FLOAT accessor over it;
// min_max sets the accessor's min and max (glTF requires them on animation inputs).
int add_accessor(tinygltf::Model& model, int buffer, const std::vector<float>& values, int type, size_t count,
                 bool min_max = false);

}  // namespace animz::offline::gltf
