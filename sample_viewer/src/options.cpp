#include "options.h"

#include <charconv>
#include <cstring>

namespace animz::view {

namespace {

template <class T>
T number(const std::string& text, const char* what) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [p, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || p != end) throw UsageError(std::string(what) + ": not a number: '" + text + "'");
  return value;
}

}  // namespace

const char* usage() {
  return R"(usage: animz-view SOURCE [options]
  SOURCE                 a glTF (.gltf/.glb), BVH (.bvh) or ACL (.acl.sjson) file
  --clip NAME|INDEX      the clip to open (default: the first, or the one --compressed was made from)
  --compressed FILE      compare against FILE, an .animz compressed from SOURCE
  --compress             compress in-process at --threshold and compare against that
  --stream               play the lossy clip through animz::streaming (the file read with pread, or the
                         in-process bytes from memory); the panel shows resident blocks and misses
  --threshold MM         compression error bound in millimetres (implies --compress; default 0.1)
  --heat MM              heat scale: green at or below MM, red at 10x (default 0.1)
  --show raw|compressed|both   what to draw (default both when there is a lossy clip)
  --overlay, --no-overlay      colour mesh and bones by error (default on with a lossy clip)
  --bones, --no-bones          draw every bone as a stick through the mesh
  --no-floor             no floor grid (a plain background)
  --view YAW,PITCH       camera angles in degrees (default 30,14)
  --size WxH             image or window size (default 256x192 headless, 1280x720 window)
  --msaa N               samples per pixel (default 4)
  --frames A:B[:S] | N   headless: render frames [A, B), every S-th (N is 0:N); window: from frame A,
                         run B - A frames of 1/60 s, then exit
  --headless             render offscreen through OSMesa, no display needed
  --out DIR              headless: where frame_NNNN.png and frames.json go (default .)
  --ui                   headless: draw the control panel too
  --screenshot FILE      window: save the last frame as PNG before exiting
)";
}

Options parse_options(int argc, char** argv) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--clip") {
      o.clip = value(i);
    } else if (a == "--compressed") {
      o.compressed = value(i);
    } else if (a == "--compress") {
      o.compress = true;
    } else if (a == "--stream") {
      o.stream = true;
    } else if (a == "--threshold") {
      o.threshold_mm = number<float>(value(i), "--threshold");
      o.compress = true;
      if (!(o.threshold_mm > 0.0f)) throw UsageError("--threshold must be positive");
    } else if (a == "--heat") {
      o.heat_mm = number<float>(value(i), "--heat");
      if (!(o.heat_mm > 0.0f)) throw UsageError("--heat must be positive");
    } else if (a == "--show") {
      const std::string s = value(i);
      if (s == "raw") o.show = Show::Raw;
      else if (s == "compressed") o.show = Show::Compressed;
      else if (s == "both") o.show = Show::Both;
      else throw UsageError("--show: expected raw, compressed or both, got '" + s + "'");
    } else if (a == "--overlay" || a == "--no-overlay") {
      o.overlay = a == "--overlay";
    } else if (a == "--bones" || a == "--no-bones") {
      o.bones = a == "--bones";
    } else if (a == "--no-floor") {
      o.floor = false;
    } else if (a == "--view") {
      const std::string s = value(i);
      const size_t comma = s.find(',');
      if (comma == std::string::npos) throw UsageError("--view: expected YAW,PITCH, got '" + s + "'");
      o.yaw_deg = number<float>(s.substr(0, comma), "--view");
      o.pitch_deg = number<float>(s.substr(comma + 1), "--view");
    } else if (a == "--size") {
      const std::string s = value(i);
      const size_t x = s.find('x');
      if (x == std::string::npos) throw UsageError("--size: expected WxH, got '" + s + "'");
      o.width = number<int>(s.substr(0, x), "--size");
      o.height = number<int>(s.substr(x + 1), "--size");
      if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
        throw UsageError("--size: each side must be 16 to 8192 pixels");
    } else if (a == "--msaa") {
      o.samples = number<int>(value(i), "--msaa");
      if (o.samples < 1 || o.samples > 16) throw UsageError("--msaa: 1 to 16");
    } else if (a == "--frames") {
      // N, A:B or A:B:STEP.
      const std::string s = value(i);
      const size_t colon = s.find(':');
      if (colon == std::string::npos) {
        o.frame_end = number<int>(s, "--frames");
      } else {
        const size_t colon2 = s.find(':', colon + 1);
        o.frame_begin = number<int>(s.substr(0, colon), "--frames");
        o.frame_end = number<int>(s.substr(colon + 1, colon2 == std::string::npos ? std::string::npos : colon2 - colon - 1), "--frames");
        if (colon2 != std::string::npos) o.frame_step = number<int>(s.substr(colon2 + 1), "--frames");
      }
      if (o.frame_begin < 0 || o.frame_end <= o.frame_begin || o.frame_step < 1)
        throw UsageError("--frames: expected N > 0, or A:B[:STEP] with 0 <= A < B and STEP >= 1; got '" + s + "'");
    } else if (a == "--headless") {
      o.headless = true;
    } else if (a == "--out") {
      o.out_dir = value(i);
    } else if (a == "--ui") {
      o.ui = true;
    } else if (a == "--screenshot") {
      o.screenshot = value(i);
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option " + a);
    } else if (o.source.empty()) {
      o.source = a;
    } else {
      throw UsageError("more than one source file: '" + o.source + "' and '" + a + "'");
    }
  }
  if (o.help) return o;
  if (o.source.empty()) throw UsageError("no source file");
  if (!o.compressed.empty() && o.compress) throw UsageError("--compressed and --compress/--threshold exclude each other");
  if (o.stream && o.compressed.empty() && !o.compress) throw UsageError("--stream needs --compressed or --compress");
  if (!o.headless && o.ui) throw UsageError("--ui is for --headless (the window always has the panel)");
  if (o.headless && !o.screenshot.empty()) throw UsageError("--screenshot is for the window; headless writes --out");
  if (!o.screenshot.empty() && o.frame_end < 0) throw UsageError("--screenshot needs --frames N (the frame to save)");
  if (o.width == 0) {
    o.width = o.headless ? 256 : 1280;
    o.height = o.headless ? 192 : 720;
  }
  return o;
}

}  // namespace animz::view
