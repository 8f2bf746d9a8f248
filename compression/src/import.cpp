#include <animz/compression/import.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace animz {

Import import_file(const std::string& path, const ImportOptions& options) {
  std::string name = std::filesystem::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (name.ends_with(".gltf") || name.ends_with(".glb")) return import_gltf(path, options);
  if (name.ends_with(".bvh")) return import_bvh(path, options);
  if (name.ends_with(".sjson")) return import_acl_sjson(path, options);
  throw Error(path + ": unknown file type (expected .gltf, .glb, .bvh or .acl.sjson)");
}

}  // namespace animz
