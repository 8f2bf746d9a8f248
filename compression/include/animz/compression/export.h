// animz compression: writers that turn a Clip back into interchange files, for `animz decompress` (a decoded
// clip checked by other tools, e.g. ACL's error measurement, or opened in a DCC tool or a glTF viewer).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/import.h>

#include <cstddef>
#include <string>
#include <vector>

namespace animz::offline {

// ACL's raw clip format, version 5: centimetres, every bone keyed at every frame (rotation, translation and
// scale), the rest pose as bind pose, vertex_distance = the joint's shell distance. Floats are printed with 9
// significant digits, which round-trips float32 exactly. Cost: O(frames x joints).
std::string to_acl_sjson(const Clip& clip);

// glTF 2.0: one node per joint with its rest TRS, a skin over all joints (inverse bind matrices from the rest
// pose, so importers see a skeleton; none without joints), and one animation with LINEAR samplers keyed at every
// frame. Scalar tracks of one component are morph target weights (docs/scalar_tracks.md): the tracks named
// "<node>/<target>" are the targets of a placeholder mesh (one triangle the targets do not move) on the joint of
// that name or a new root node, with a weights channel keyed at every frame; tracks of 2 to 4 components have no
// glTF form and are left out. The buffer is embedded: base64 in a .gltf, the BIN chunk of a .glb when binary is
// set. Throws Error if tinygltf fails.
std::vector<std::byte> to_gltf(const Clip& clip, bool binary);

// The glTF asset `source` (.gltf or .glb) written again whole, with the animations named like `clips` replaced by
// them: every node, mesh, skin, material, texture and other animation is kept, and a replaced animation keeps its
// name and channels, each channel that moves a joint of the clip's skeleton, and each morph weights channel
// whose targets the clip has as scalar tracks (by the importer's names), keyed at every frame of the clip at
// start_time + f / sample_rate (LINEAR, or STEP where the source stepped). A clip replaces the animation the
// importer names like it (the animation's name, or "animation<i>"); its skeleton must be the file's (names and
// parents). Buffers and images (external files and data URIs) are embedded: one BIN chunk for a .glb (binary),
// a base64 buffer for a .gltf; the accessors only the replaced keys used are dropped. The source is read under
// the importer's rules (ImportOptions::resource_folders). Cost: loading the source once, O(frames x joints) per
// clip. Throws Error naming the source for an unknown animation, a skeleton that differs, a texture that cannot
// be read or a malformed file.
std::vector<std::byte> to_gltf_into(const std::string& source, const std::vector<Clip>& clips, bool binary,
                                    const ImportOptions& options = {});

// Writes the clip by the extension of path (.acl.sjson or .sjson, .gltf, .glb) through write_file_atomic.
// Throws Error naming the path for an unknown extension or a failed write.
void export_file(const Clip& clip, const std::string& path);

}  // namespace animz::offline
