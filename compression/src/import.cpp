#include <animz/compression/import.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace animz::offline {

Import import_file(const std::string& path, const ImportOptions& options) {
  std::string name = std::filesystem::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  Import imported;
  if (name.ends_with(".gltf") || name.ends_with(".glb"))
    imported = import_gltf(path, options);
  else if (name.ends_with(".bvh"))
    imported = import_bvh(path, options);
  else if (name.ends_with(".sjson"))
    imported = import_acl_sjson(path, options);
  else
    throw Error(path + ": unknown file type (expected .gltf, .glb, .bvh or .acl.sjson)");
  // The source's file name (not its folder: the file stays the same bytes wherever the library is built).
  for (Clip& c : imported.clips)
    if (c.source.empty()) c.source = std::filesystem::path(path).filename().string();
  return imported;
}

}  // namespace animz::offline
