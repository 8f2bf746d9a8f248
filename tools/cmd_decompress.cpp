// animz decompress: decodes every frame of .animz files and writes them as ACL's raw clip format or glTF, so
// that other tools (ACL's error measurement, glTF viewers, DCC tools) can look at exactly what a player sees;
// with --into, back into the artist's own glTF asset in place of the animations they came from.
#include <animz/compression/export.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>

#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "toolkit.h"

namespace animz::cli {

namespace {

struct Options {
  std::vector<std::string> files;
  std::vector<std::string> clips;  // --clip: only FILEs whose clip this selects
  std::string out, skeleton_source, format, into;
  ErrorOptions error;
};

// Where the decoded clips go: one target per FILE, or (--into) one target for all of them.
struct Plan {
  std::string ext;  // ".gltf", ".glb" or ".acl.sjson"
  bool folder = false;
  std::vector<std::string> targets;
};

// The extension OUT asks for, or "" when OUT names none (a folder, or "-").
std::string extension_of(const std::string& out) {
  for (const char* ext : {".acl.sjson", ".sjson", ".gltf", ".glb"})
    if (ends_with_ci(out, ext)) return ext;
  return "";
}

// The plan for o, or throws UsageError.
Plan plan(const Options& o) {
  Plan p;
  p.ext = extension_of(o.out);
  const bool templated = o.out.find('{') != std::string::npos;
  p.folder = p.ext.empty() && o.out != "-" && !templated;
  if (p.ext.empty() && !p.folder && o.out != "-")
    throw UsageError("OUT must end in .acl.sjson, .gltf or .glb, got '" + o.out + "'");
  if (!p.ext.empty() && !o.format.empty() && p.ext != "." + o.format && !(o.format == "sjson" && p.ext == ".acl.sjson"))
    throw UsageError("--format " + o.format + " disagrees with OUT '" + o.out + "'");
  if (p.ext.empty())
    p.ext = o.format.empty() ? (o.out == "-" ? ".gltf" : ".glb") : o.format == "sjson" ? ".acl.sjson" : "." + o.format;
  if (!o.into.empty()) {
    // Every clip goes into one copy of SOURCE.
    if (p.folder || templated) throw UsageError("--into writes one file: OUT must end in .gltf or .glb, or be '-'");
    if (p.ext != ".gltf" && p.ext != ".glb") throw UsageError("--into writes glTF: OUT must end in .gltf or .glb");
    if (!o.skeleton_source.empty()) throw UsageError("--into SOURCE gives the skeleton: --skeleton is not needed");
    p.targets = {o.out};
    return p;
  }
  if (p.folder && std::filesystem::path(o.out).has_extension() && !std::filesystem::is_directory(o.out))
    throw UsageError("OUT must end in .acl.sjson, .gltf or .glb, got '" + o.out + "'");
  std::vector<OutputRequest> requests;
  // {name} of a request whose clip is its stem is the stem itself: OUT/<stem>.<ext>.
  for (const std::string& f : o.files) requests.push_back({f, file_stem(f), 0});
  p.targets = output_paths(o.out, requests, p.ext);
  return p;
}

void write_bytes(const std::string& target, const std::vector<std::byte>& bytes) {
  if (target != "-") return write_file_atomic(target, bytes);
  std::cout.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  std::cout.flush();
  if (!std::cout) throw Error("standard output: write failed");
}

// One FILE decoded into a clip, with its name and timeline. With --into, the clip is the SOURCE animation the
// file names (format v2), or for an older file the one verify would pick, and the skeleton is SOURCE's when the
// file embeds none.
Clip decode(const Options& o, const std::string& path, const Import* into) {
  const std::unique_ptr<AnimzFile> file = open_animz(path);
  const ClipView& v = file->view;
  int source_clip = -1;
  if (into) {
    if (!v.clip_name().empty()) {
      for (size_t i = 0; i < into->clips.size() && source_clip < 0; ++i)
        if (into->clips[i].name == v.clip_name()) source_clip = int(i);
    } else {
      source_clip = pick_clip(*into, v, {}, o.into, path);
    }
    if (source_clip < 0)
      throw Error(path + ": " + o.into + " has no animation " +
                  (v.clip_name().empty() ? "that fits the file (" + std::to_string(v.joint_count()) + " joints, " +
                                               std::to_string(v.frame_count()) + " frames)"
                                         : "named '" + std::string(v.clip_name()) + "'"));
  }
  Skeleton skeleton;
  if (!o.skeleton_source.empty()) {
    skeleton = skeleton_from_source(o.skeleton_source, v.joint_count());
    // The hash identifies the skeleton the clip was made for; a different one plays, but not as intended.
    std::vector<std::string_view> names(skeleton.names.begin(), skeleton.names.end());
    if (skeleton_hash(names, skeleton.parents, skeleton.rest) != v.skeleton_hash())
      std::cerr << "animz decompress: warning: the skeleton of " << o.skeleton_source << " is not the one "
                << file->path << " was compressed for (skeleton hash differs)\n";
  } else if (v.has_skeleton() || v.joint_count() == 0) {  // a clip of scalar tracks only has no joint to name
    skeleton = embedded_skeleton(v);
  } else if (into) {
    skeleton = into->clips[size_t(source_clip)].skeleton;
  } else {
    throw Error(file->path + ": has no skeleton (compressed with --no-skeleton): give --skeleton SOURCE");
  }
  Clip clip = decode_clip(*file, skeleton);
  if (into && v.clip_name().empty()) {
    // An older file knows neither its clip's name nor where it started: the source animation's.
    clip.name = into->clips[size_t(source_clip)].name;
    clip.start_time = into->clips[size_t(source_clip)].start_time;
  }
  o.error.apply(clip);
  return clip;
}

// Scalar tracks the format of ext cannot hold, noted on stderr: glTF holds 1-component ones as morph weights.
void note_unwritten(const Clip& clip, const std::string& target, const std::string& ext) {
  const bool gltf = ext == ".glb" || ext == ".gltf";
  for (const ScalarTrack& t : clip.scalars)
    if (!gltf || t.components > 1)
      std::cerr << "animz decompress: note: " << target << ": scalar track '" << t.name << "' ("
                << t.components << " component(s)) is not written: "
                << (gltf ? "glTF has morph weights of one component only" : "only glTF output holds scalar tracks")
                << "\n";
}

// Writes one decoded clip on its own in the format of ext.
void write_alone(const Clip& clip, const std::string& target, const std::string& ext) {
  if (ext != ".glb" && ext != ".gltf" && clip.joint_count() == 0)
    throw Error(clip.name + ": a clip of scalar tracks only has nothing for " + (target == "-" ? "the sjson" : target) +
                " (no joint; scalar tracks are written to glTF only)");
  note_unwritten(clip, target, ext);
  if (target != "-") return export_file(clip, target);
  if (ext == ".glb" || ext == ".gltf") return write_bytes(target, to_gltf(clip, ext == ".glb"));
  write_output("-", to_acl_sjson(clip));
}

std::string describe(const Clip& clip) {
  std::ostringstream s;
  s << clip.joint_count() << " joints, " << clip.frame_count << " frames at " << clip.sample_rate << " Hz";
  if (!clip.scalars.empty()) s << ", " << clip.scalars.size() << " scalar track(s)";
  return s.str();
}

}  // namespace

int cmd_decompress(std::span<const std::string> args) {
  Parser p("decompress", "FILE... -o OUT [--into SOURCE] [--clip NAME|GLOB]... [--format gltf|glb|sjson]",
           "Decodes every frame of each FILE and writes it to OUT, by extension: .acl.sjson (ACL's raw clip\n"
           "format, version 5, centimetres: ACL's unit) or .gltf / .glb (glTF 2.0, buffers embedded). OUT is one\n"
           "file (one FILE only), '-' (stdout; --format says which, default gltf), a template with {stem} (the\n"
           "FILE's name without .animz) ending in the extension, or a folder: OUT/{stem}.<--format>. Joint names,\n"
           "parents and rest pose come from the skeleton FILE embeds, or from SOURCE (the file it was compressed\n"
           "from) for a file compressed with --no-skeleton. A clip keeps its name and its times on the source's\n"
           "timeline (format v2 files). With --into SOURCE.gltf, OUT (.gltf or .glb) is SOURCE whole (meshes,\n"
           "skins, materials, textures, every animation) with the animations the FILEs were made from replaced\n"
           "by their decoded keys; nothing is written if a FILE fails. The file does not record shell distances:\n"
           "the sjson's vertex_distance is 30 mm (or --shell) for every joint except --high-accuracy ones\n"
           "(1000 mm). Files are written through a temporary file and a rename. Exits 1 if any FILE fails (the\n"
           "others are written), 2 for a wrong command line.");
  Options o;
  p.positional("FILE", "the .animz files", &o.files, 1);
  p.text("-o", "OUT", "output file, '-', template or folder (required)", &o.out);
  p.text("--into", "SOURCE", "write SOURCE (.gltf/.glb) again with the FILEs' clips in place of its animations",
         &o.into);
  p.option("--clip", "NAME|GLOB", "only the FILEs whose clip has this name or matches this glob (repeatable)",
           [&o](const std::string& v) { o.clips.push_back(v); });
  p.choice("--format", "gltf|glb|sjson", "format for a folder or '-' OUT (default glb for a folder, gltf for -)",
           {"gltf", "glb", "sjson"}, &o.format);
  p.text("--skeleton", "SOURCE", "take the skeleton from this clip file (needed if FILE has none)", &o.skeleton_source);
  p.number("--shell", "MM", "a length in mm", "vertex_distance written to the sjson, in mm (default 30)",
           &o.error.shell_mm, Positive);
  p.list("--high-accuracy", "NAMES", "comma-separated joints written with a 1 m vertex_distance", &o.error.high_accuracy);
  if (auto code = p.parse(args)) return *code;
  if (o.out.empty()) return p.usage_error("-o OUT is required");

  Plan plan_;
  try {
    plan_ = plan(o);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  }
  std::optional<Import> into;
  if (!o.into.empty()) {
    try {
      into = import_file(o.into);
    } catch (const Error& e) {
      std::cerr << "animz decompress: " << naming(o.into, e.what()) << "\n";
      return kExitFailure;
    }
  }
  if (plan_.folder) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec) throw Error(o.out + ": cannot create the output folder: " + ec.message());
  }

  // Run: each FILE decoded (and, without --into, written) on its own, so that one bad file spoils no other.
  int failures = 0;
  std::vector<Clip> decoded;
  std::vector<bool> pattern_used(o.clips.size(), false);
  for (size_t i = 0; i < o.files.size(); ++i) {
    try {
      Clip clip = decode(o, o.files[i], into ? &*into : nullptr);
      if (!clip_selected(clip.name, o.clips)) continue;
      for (size_t k = 0; k < o.clips.size(); ++k) pattern_used[k] = pattern_used[k] || clip_selected(clip.name, {o.clips[k]});
      if (into) {
        decoded.push_back(std::move(clip));
        continue;
      }
      write_alone(clip, plan_.targets[i], plan_.ext);
      if (plan_.targets[i] != "-") std::cout << "wrote " << plan_.targets[i] << ": " << describe(clip) << "\n";
    } catch (const std::exception& e) {
      std::cerr << "animz decompress: " << e.what() << "\n";
      ++failures;
    }
  }
  for (size_t k = 0; k < o.clips.size(); ++k)
    if (!pattern_used[k]) {
      std::cerr << "animz decompress: --clip " << o.clips[k] << " matches the clip of no FILE\n";
      ++failures;
    }
  if (!into) return failures ? kExitFailure : kExitOk;

  // --into: one copy of SOURCE with every decoded clip in it, or nothing.
  if (failures) {
    std::cerr << "animz decompress: " << plan_.targets[0] << " not written: " << failures << " problem(s) above\n";
    return kExitFailure;
  }
  try {
    write_bytes(plan_.targets[0], to_gltf_into(o.into, decoded, plan_.ext == ".glb"));
  } catch (const std::exception& e) {
    std::cerr << "animz decompress: " << e.what() << "\n";
    return kExitFailure;
  }
  if (plan_.targets[0] != "-") {
    std::string names;
    for (const Clip& c : decoded) names += (names.empty() ? "" : ", ") + c.name;
    std::cout << "wrote " << plan_.targets[0] << ": " << o.into << " with " << decoded.size() << " of its "
              << into->clips.size() << " animation(s) decoded (" << names << ")\n";
  }
  return kExitOk;
}

}  // namespace animz::cli
