// animz decompress: decodes every frame of .animz files and writes them as ACL's raw clip format or glTF, so
// that other tools (ACL's error measurement, glTF viewers, DCC tools) can look at exactly what a player sees.
#include <animz/compression/export.h>

#include <filesystem>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include "cli.h"
#include "toolkit.h"

namespace animz::cli {

namespace {

struct Options {
  std::vector<std::string> files;
  std::string out, skeleton_source, format;
  ErrorOptions error;
};

// The extension OUT asks for, or "" when OUT names none (a folder, or "-").
std::string extension_of(const std::string& out) {
  for (const char* ext : {".acl.sjson", ".sjson", ".gltf", ".glb"})
    if (ends_with_ci(out, ext)) return ext;
  return "";
}

// One FILE decoded and written to `target` ("-": stdout) in the format of `ext`.
void decompress_one(const Options& o, const std::string& path, const std::string& target, const std::string& ext) {
  const std::unique_ptr<AnimzFile> file = open_animz(path);
  const ClipView& v = file->view;
  Skeleton skeleton;
  if (!o.skeleton_source.empty()) {
    skeleton = skeleton_from_source(o.skeleton_source, v.joint_count());
    // The hash identifies the skeleton the clip was made for; a different one plays, but not as intended.
    std::vector<std::string_view> names(skeleton.names.begin(), skeleton.names.end());
    if (skeleton_hash(names, skeleton.parents, skeleton.rest) != v.skeleton_hash())
      std::cerr << "animz decompress: warning: the skeleton of " << o.skeleton_source << " is not the one "
                << file->path << " was compressed for (skeleton hash differs)\n";
  } else if (v.has_skeleton()) {
    skeleton = embedded_skeleton(v);
  } else {
    throw Error(file->path + ": has no skeleton (compressed with --no-skeleton): give --skeleton SOURCE");
  }
  Clip clip = decode_clip(*file, skeleton);
  o.error.apply(clip);
  if (target == "-") {
    if (ext == ".glb") {
      const std::vector<std::byte> bytes = to_gltf(clip, true);
      std::cout.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
      std::cout.flush();
    } else if (ext == ".gltf") {
      const std::vector<std::byte> bytes = to_gltf(clip, false);
      std::cout.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
      std::cout.flush();
    } else {
      write_output("-", to_acl_sjson(clip));
    }
    if (!std::cout) throw Error("standard output: write failed");
    return;
  }
  export_file(clip, target);
  std::cout << "wrote " << target << ": " << clip.joint_count() << " joints, " << clip.frame_count << " frames at "
            << clip.sample_rate << " Hz\n";
}

}  // namespace

int cmd_decompress(std::span<const std::string> args) {
  Parser p("decompress", "FILE... -o OUT [--format gltf|glb|sjson] [--skeleton SOURCE] [--shell MM]",
           "Decodes every frame of each FILE and writes it to OUT, by extension: .acl.sjson (ACL's raw clip\n"
           "format, version 5, centimetres: ACL's unit) or .gltf / .glb (glTF 2.0, buffers embedded). OUT is one\n"
           "file (one FILE only), '-' (stdout; --format says which, default gltf), a template with {stem} (the\n"
           "FILE's name without .animz) ending in the extension, or a folder: OUT/{stem}.<--format>. Joint names,\n"
           "parents and rest pose come from the skeleton FILE embeds, or from SOURCE (the file it was compressed\n"
           "from) for a file compressed with --no-skeleton. The file does not record shell distances: the sjson's\n"
           "vertex_distance is 30 mm (or --shell) for every joint except --high-accuracy ones (1000 mm). Files are\n"
           "written through a temporary file and a rename. Exits 1 if any FILE fails (the others are written).");
  Options o;
  p.positional("FILE", "the .animz files", &o.files, 1);
  p.text("-o", "OUT", "output file, '-', template or folder (required)", &o.out);
  p.choice("--format", "gltf|glb|sjson", "format for a folder or '-' OUT (default glb for a folder, gltf for -)",
           {"gltf", "glb", "sjson"}, &o.format);
  p.text("--skeleton", "SOURCE", "take the skeleton from this clip file (needed if FILE has none)", &o.skeleton_source);
  p.number("--shell", "MM", "a length in mm", "vertex_distance written to the sjson, in mm (default 30)",
           &o.error.shell_mm, Positive);
  p.list("--high-accuracy", "NAMES", "comma-separated joints written with a 1 m vertex_distance", &o.error.high_accuracy);
  if (auto code = p.parse(args)) return *code;
  if (o.out.empty()) return p.usage_error("-o OUT is required");

  std::string ext = extension_of(o.out);
  const bool folder = ext.empty() && o.out != "-" && o.out.find('{') == std::string::npos;
  if (ext.empty() && !folder && o.out != "-")
    return p.usage_error("OUT must end in .acl.sjson, .gltf or .glb, got '" + o.out + "'");
  if (!ext.empty() && !o.format.empty() && ext != "." + o.format && !(o.format == "sjson" && ext == ".acl.sjson"))
    return p.usage_error("--format " + o.format + " disagrees with OUT '" + o.out + "'");
  if (ext.empty()) ext = o.format.empty() ? (o.out == "-" ? ".gltf" : ".glb") : o.format == "sjson" ? ".acl.sjson" : "." + o.format;
  if (folder && std::filesystem::path(o.out).has_extension() && !std::filesystem::is_directory(o.out))
    return p.usage_error("OUT must end in .acl.sjson, .gltf or .glb, got '" + o.out + "'");

  std::vector<OutputRequest> requests;
  for (const std::string& f : o.files) requests.push_back({f, file_stem(f), 0});
  std::vector<std::string> targets;
  try {
    // {name} of a request whose clip is its stem is the stem itself: OUT/<stem>.<ext>.
    targets = output_paths(o.out, requests, ext);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  }
  if (folder) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw Error(o.out + ": cannot create the output folder: " + ec.message());
  }
  int failures = 0;
  for (size_t i = 0; i < o.files.size(); ++i) {
    try {
      decompress_one(o, o.files[i], targets[i], ext);
    } catch (const std::exception& e) {
      std::cerr << "animz decompress: " << e.what() << "\n";
      ++failures;
    }
  }
  return failures ? kExitFailure : kExitOk;
}

}  // namespace animz::cli
