// animz decompress: decodes every frame of an .animz file and writes it as ACL's raw clip format or glTF, so
// that other tools (ACL's error measurement, glTF viewers, DCC tools) can look at exactly what a player sees.
#include <animz/compression/export.h>

#include <iostream>
#include <span>
#include <string>
#include <vector>

#include "cli.h"
#include "export.h"

namespace animz::cli {

int cmd_decompress(std::span<const std::string> args) {
  Parser p("decompress", "FILE -o OUT [--skeleton SOURCE] [--shell CM]",
           "Decodes every frame of FILE and writes it to OUT, by extension: .acl.sjson (ACL's raw clip format,\n"
           "version 5, centimetres) or .gltf / .glb (glTF 2.0, buffers embedded). Joint names, parents and rest\n"
           "pose come from the skeleton FILE embeds, or from SOURCE (the file it was compressed from) for a file\n"
           "compressed with --no-skeleton. The file does not record shell distances: the sjson's vertex_distance\n"
           "is 3 cm (or --shell) for every joint except --high-accuracy ones (1 m). OUT is written through a\n"
           "temporary file and a rename.");
  std::vector<std::string> files;
  std::string out, skeleton_source;
  ErrorOptions error;
  p.positional("FILE", "the .animz file", &files, 1);
  p.text("-o", "OUT", "output file: .acl.sjson, .gltf or .glb (required)", &out);
  p.text("--skeleton", "SOURCE", "take the skeleton from this clip file (needed if FILE has none)", &skeleton_source);
  p.number("--shell", "CM", "a length in cm", "vertex_distance written to the sjson, in centimetres (default 3)",
           &error.shell_cm, Positive);
  p.list("--high-accuracy", "NAMES", "comma-separated joints written with a 1 m vertex_distance", &error.high_accuracy);
  if (auto code = p.parse(args)) return *code;
  if (files.size() != 1) return usage_error("decompress", "expected one FILE, got " + std::to_string(files.size()));
  if (out.empty()) return usage_error("decompress", "-o OUT is required");
  if (!ends_with_ci(out, ".sjson") && !ends_with_ci(out, ".gltf") && !ends_with_ci(out, ".glb"))
    return usage_error("decompress", "OUT must end in .acl.sjson, .gltf or .glb, got '" + out + "'");

  const std::unique_ptr<AnimzFile> file = open_animz(files[0]);
  const ClipView& v = file->view;
  Skeleton skeleton;
  if (!skeleton_source.empty()) {
    skeleton = skeleton_from_source(skeleton_source, v.joint_count());
    // The hash identifies the skeleton the clip was made for; a different one plays, but not as intended.
    std::vector<std::string_view> names(skeleton.names.begin(), skeleton.names.end());
    if (skeleton_hash(names, skeleton.parents, skeleton.rest) != v.skeleton_hash())
      std::cerr << "animz decompress: warning: the skeleton of " << skeleton_source << " is not the one " << file->path
                << " was compressed for (skeleton hash differs)\n";
  } else if (v.has_skeleton()) {
    skeleton = embedded_skeleton(v);
  } else {
    throw Error(file->path + ": has no skeleton (compressed with --no-skeleton): give --skeleton SOURCE");
  }

  Clip clip = decode_clip(*file, skeleton);
  error.apply(clip);
  export_file(clip, out);
  std::cout << "wrote " << out << ": " << clip.joint_count() << " joints, " << clip.frame_count << " frames at "
            << clip.sample_rate << " Hz\n";
  return kExitOk;
}

}  // namespace animz::cli
