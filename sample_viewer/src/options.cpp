#include "options.h"

#include <iostream>

#include "cli.h"

namespace animz::view {

namespace {

using animz::cli::Parser;

template <class T>
T number(const std::string& text, const char* opt, const char* what) {
  return Parser::number_of<T>(opt, what, text);
}

constexpr const char* kDescription =
    "Plays SOURCE (a glTF .gltf/.glb, BVH .bvh or ACL .acl.sjson file) and shows how far a compressed clip strays\n"
    "from it: bones and vertices coloured by the error, an error strip per frame and bits per block. In a window\n"
    "(GLFW) or --headless (OSMesa: PNGs and frames.json). Lengths are in mm.";

void declare(Parser& p, Options& o, std::vector<std::string>& sources) {
  p.positional("SOURCE", "a glTF (.gltf/.glb), BVH (.bvh) or ACL (.acl.sjson) file", &sources, 1);
  p.text("--clip", "NAME|GLOB|INDEX", "the clip to open (default: the first, or the one --compressed was made from)",
         &o.clip);
  p.text("--additive", "CLIP|FILE.animz",
         "apply CLIP (of SOURCE) as an additive layer over --clip: made relative to --additive-base and\n"
         "compressed in-process at --threshold with its error bounded over that base (docs/additive.md); or\n"
         "FILE.animz, made by animz compress --additive-base from a clip of SOURCE (name its base too)",
         &o.additive);
  p.text("--additive-base", "CLIP[@TIME]",
         "the pose the additive layer is made relative to: CLIP of SOURCE at TIME seconds (default: the\n"
         "--additive clip at 0)",
         &o.additive_base);
  p.option("--additive-weight", "W", "the additive layer's weight, 0 to 1 (default 1)", [&o](const std::string& v) {
    o.additive_weight = number<float>(v, "--additive-weight", "a weight from 0 to 1");
    if (!(o.additive_weight >= 0.0f && o.additive_weight <= 1.0f))
      throw animz::cli::UsageError("--additive-weight: expected a weight from 0 to 1, got '" + v + "'");
  });
  p.text("--compressed", "FILE", "compare against FILE, an .animz compressed from SOURCE", &o.compressed);
  p.flag("--compress", "compress in-process at --threshold and compare against that", &o.compress);
  p.flag("--stream", "play the lossy clip through animz::streaming (the panel shows resident blocks, misses)",
         &o.stream);
  p.option("--threshold", "MM", "compression error bound in mm (implies --compress; default 0.1)",
           [&o](const std::string& v) {
             o.threshold_mm = Parser::number_of<float>("--threshold", "a length in mm", v, animz::cli::Positive);
             o.compress = true;
           });
  p.number("--heat", "MM", "a length in mm", "heat scale: green at or below MM, red at 10x (default 0.1)", &o.heat_mm,
           animz::cli::Positive);
  p.option("--show", "raw|compressed|both", "what to draw (default both when there is a lossy clip)",
           [&o](const std::string& s) {
             if (s == "raw") o.show = Show::Raw;
             else if (s == "compressed") o.show = Show::Compressed;
             else if (s == "both") o.show = Show::Both;
             else throw animz::cli::UsageError("--show expects raw, compressed or both, got '" + s + "'");
           });
  p.flag("--overlay", "colour mesh and bones by error (default on with a lossy clip)", [&o] { o.overlay = true; });
  p.flag("--no-overlay", "no error colours", [&o] { o.overlay = false; });
  p.flag("--bones", "draw every bone as a stick through the mesh", [&o] { o.bones = true; });
  p.flag("--no-bones", "no bone sticks", [&o] { o.bones = false; });
  p.flag("--no-floor", "no floor grid (a plain background)", [&o] { o.floor = false; });
  p.option("--view", "YAW,PITCH", "camera angles in degrees (default 30,14)", [&o](const std::string& s) {
    const size_t comma = s.find(',');
    if (comma == std::string::npos) throw animz::cli::UsageError("--view expects YAW,PITCH, got '" + s + "'");
    o.yaw_deg = number<float>(s.substr(0, comma), "--view", "two angles in degrees");
    o.pitch_deg = number<float>(s.substr(comma + 1), "--view", "two angles in degrees");
  });
  p.option("--size", "WxH", "image or window size (default 256x192 headless, 1280x720 window)",
           [&o](const std::string& s) {
             const size_t x = s.find('x');
             if (x == std::string::npos) throw animz::cli::UsageError("--size expects WxH, got '" + s + "'");
             o.width = number<int>(s.substr(0, x), "--size", "WxH in pixels");
             o.height = number<int>(s.substr(x + 1), "--size", "WxH in pixels");
             if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
               throw animz::cli::UsageError("--size: each side must be 16 to 8192 pixels");
           });
  p.option("--msaa", "N", "samples per pixel, 1 to 16 (default 4)", [&o](const std::string& s) {
    o.samples = number<int>(s, "--msaa", "a whole number");
    if (o.samples < 1 || o.samples > 16) throw animz::cli::UsageError("--msaa: 1 to 16");
  });
  p.option("--frames", "A:B[:S]|N",
           "headless: render frames [A, B), every S-th (N is 0:N); window: from frame A, run B - A frames of 1/60 s",
           [&o](const std::string& s) {
             // N, A:B or A:B:STEP.
             const size_t colon = s.find(':');
             if (colon == std::string::npos) {
               o.frame_end = number<int>(s, "--frames", "N or A:B[:STEP]");
             } else {
               const size_t colon2 = s.find(':', colon + 1);
               o.frame_begin = number<int>(s.substr(0, colon), "--frames", "N or A:B[:STEP]");
               o.frame_end = number<int>(
                   s.substr(colon + 1, colon2 == std::string::npos ? std::string::npos : colon2 - colon - 1), "--frames",
                   "N or A:B[:STEP]");
               if (colon2 != std::string::npos) o.frame_step = number<int>(s.substr(colon2 + 1), "--frames", "N or A:B[:STEP]");
             }
             if (o.frame_begin < 0 || o.frame_end <= o.frame_begin || o.frame_step < 1)
               throw animz::cli::UsageError(
                   "--frames: expected N > 0, or A:B[:STEP] with 0 <= A < B and STEP >= 1; got '" + s + "'");
           });
  p.flag("--headless", "render offscreen through OSMesa, no display needed", &o.headless);
  p.text("--out", "DIR", "headless: where frame_NNNN.png and frames.json go (default .)", &o.out_dir);
  p.flag("--ui", "headless: draw the control panel too", &o.ui);
  p.text("--screenshot", "FILE", "window: save the last frame as PNG before exiting", &o.screenshot);
}

// Combinations the options cannot check one at a time.
void check(Options& o) {
  if (!o.compressed.empty() && o.compress) throw UsageError("--compressed and --compress/--threshold exclude each other");
  if (o.stream && o.compressed.empty() && !o.compress) throw UsageError("--stream needs --compressed or --compress");
  if (o.additive.empty() && !o.additive_base.empty()) throw UsageError("--additive-base needs --additive");
  if (!o.headless && o.ui) throw UsageError("--ui is for --headless (the window always has the panel)");
  if (o.headless && !o.screenshot.empty()) throw UsageError("--screenshot is for the window; headless writes --out");
  if (!o.screenshot.empty() && o.frame_end < 0) throw UsageError("--screenshot needs --frames N (the frame to save)");
  if (o.width == 0) {
    o.width = o.headless ? 256 : 1280;
    o.height = o.headless ? 192 : 720;
  }
}

}  // namespace

std::string usage() {
  Options o;
  std::vector<std::string> sources;
  Parser p("animz-view", "SOURCE [options]", kDescription);
  declare(p, o, sources);
  return p.usage();
}

std::optional<int> parse_options(int argc, char** argv, Options& o) {
  std::vector<std::string> sources;
  Parser p("animz-view", "SOURCE [options]", kDescription);
  declare(p, o, sources);
  if (auto code = p.parse(argc, argv)) return code;
  if (sources.size() > 1) return p.usage_error("more than one source file: '" + sources[0] + "' and '" + sources[1] + "'");
  o.source = sources[0];
  try {
    check(o);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  }
  return std::nullopt;
}

}  // namespace animz::view
