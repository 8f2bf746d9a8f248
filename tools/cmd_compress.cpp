// animz compress: imports clips and writes one .animz file per clip, then prints what each one cost: size,
// ratio, the largest error the compressor measured on the decoded file, and the time.
#include <animz/compression/compress.h>
#include <animz/compression/import.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "export.h"

namespace animz::cli {

namespace {

namespace fs = std::filesystem;

// A bar on stderr, only on a terminal: a pipe or a log gets no carriage returns.
class Progress {
 public:
  Progress() : on_(isatty(STDERR_FILENO)) {}
  ~Progress() { clear(); }

  void show(double fraction, const std::string& label) {
    if (!on_) return;
    constexpr int kWidth = 30;
    const int fill = std::clamp(int(fraction * kWidth + 0.5), 0, kWidth);
    std::cerr << "\r\033[K[" << std::string(size_t(fill), '#') << std::string(size_t(kWidth - fill), '.') << "] "
              << int(fraction * 100.0 + 0.5) << "% " << label << std::flush;
    shown_ = true;
  }
  // Erases the bar, e.g. before an error message.
  void clear() {
    if (shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool on_;
  bool shown_ = false;
};

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  return out + "\"";
}

struct Result {
  std::string input, clip, label, output;
  uint32_t joints = 0, frames = 0;
  float sample_rate = 0.0f;
  uint64_t raw = 0, bytes = 0, skeleton_bytes = 0;
  double max_error_m = 0.0, seconds = 0.0;
};

}  // namespace

int cmd_compress(std::span<const std::string> args) {
  Parser p("compress", "IN... -o OUT [options]",
           "Compresses every clip of each IN (.gltf, .glb, .bvh, .acl.sjson) so that every joint stays within the\n"
           "error bound at every frame and halfway between frames. OUT is a file for one clip; it is a folder\n"
           "(created if needed) when there are several inputs, when it already is a folder or ends in '/', or\n"
           "when a glTF file holds several clips. In a folder each clip is <input stem>.animz, or\n"
           "<input stem>_<clip>.animz for a file with several clips. Files are written through a temporary file\n"
           "and a rename: an existing OUT is replaced whole or not at all. Prints per clip the raw size (frames x\n"
           "joints x 40 bytes), the file size, the ratio, the largest error measured on the decoded file and the\n"
           "compression time. Exits 1 if any input fails (the others are still written).");
  std::vector<std::string> inputs;
  std::string out, rotation = "largest", csv;
  ErrorOptions error;
  ImportOptions import_options;
  CompressSettings settings;
  bool page_aligned = false, no_skeleton = false;
  p.positional("IN", "clip files to compress (one or more)", &inputs, 1);
  p.text("-o", "OUT", "output file, or folder for several clips (required)", &out);
  error.add_to(p);
  p.number("--sample-rate", "HZ", "a rate in Hz", "resample glTF clips at HZ (default: the clip's own rate)",
           &import_options.sample_rate, Positive);
  p.number("--bvh-unit", "M", "a length in metres", "metres per BVH unit (default: guessed from the height)",
           &import_options.bvh_unit, Positive);
  p.number("-j", "N", "a whole number", "compression threads (default 0: every core; same output for any N)",
           &settings.threads, NonNegative);
  p.flag("--page-aligned", "start every block on a 4 KiB page (memory mapping, streaming)", &page_aligned);
  p.flag("--no-skeleton", "leave out joint names, parents and rest pose (the engine supplies them)", &no_skeleton);
  p.text("--rotation-format", "largest|w", "drop the largest quaternion component (default) or W", &rotation);
  p.text("--csv", "FILE", "also write the results as CSV (for scripts)", &csv);
  if (auto code = p.parse(args)) return *code;
  if (out.empty()) return usage_error("compress", "-o OUT is required");
  if (rotation == "largest")
    settings.rotation_format = RotationFormat::DropLargest;
  else if (rotation == "w")
    settings.rotation_format = RotationFormat::DropW;
  else
    return usage_error("compress", "--rotation-format expects 'largest' or 'w', got '" + rotation + "'");
  settings.page_aligned = page_aligned;
  settings.embed_skeleton = !no_skeleton;

  std::error_code ec;
  const bool out_is_dir = fs::is_directory(out, ec);
  const bool many_inputs = inputs.size() > 1;
  const bool folder_asked = out_is_dir || out.back() == '/';
  bool folder_ready = out_is_dir;
  auto make_folder = [&] {
    if (folder_ready) return;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
      throw Error(out + ": is a file, but several clips need a folder to go in");
    fs::create_directories(out, ec);
    if (ec) throw Error(out + ": cannot create the output folder: " + ec.message());
    folder_ready = true;
  };

  Progress progress;
  std::vector<Result> results;
  std::set<std::string> written;
  int failures = 0;
  auto fail = [&](const std::string& message) {
    progress.clear();
    std::cerr << "animz compress: " << message << "\n";
    ++failures;
  };

  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string& path = inputs[i];
    const std::string name = fs::path(path).filename().string();
    if (many_inputs) progress.show(double(i) / double(inputs.size()), name);
    Import imported;
    try {
      imported = import_file(path, import_options);
    } catch (const std::exception& e) {
      fail(naming(path, e.what()));
      continue;
    }
    if (imported.clips.empty()) {
      fail(path + ": no animation to compress");
      continue;
    }
    const bool several = imported.clips.size() > 1;
    const bool to_folder = many_inputs || folder_asked || several;
    for (size_t c = 0; c < imported.clips.size(); ++c) {
      Clip& clip = imported.clips[c];
      // A bar only for batches: one clip is done before anyone would read it.
      if (many_inputs || several)
        progress.show((double(i) + double(c) / double(imported.clips.size())) / double(inputs.size()),
                      name + (several ? " " + clip.name : ""));
      try {
        error.apply(clip);
        std::string target = out;
        if (to_folder) {
          make_folder();
          const std::string base = sanitize(file_stem(path) + (several ? "_" + clip.name : ""));
          target = (fs::path(out) / (base + ".animz")).string();
          // Two inputs with one stem (a.bvh, other/a.bvh) must not overwrite each other.
          for (int k = 2; written.count(target); ++k)
            target = (fs::path(out) / (base + "_" + std::to_string(k) + ".animz")).string();
        }
        CompressStats stats;
        const std::vector<std::byte> bytes = compress(clip, settings, &stats);
        try {
          write_file_atomic(target, bytes);
        } catch (const std::exception& e) {
          fail(e.what());  // names the output, which is what went wrong
          continue;
        }
        written.insert(target);

        Result r;
        r.input = path;
        r.clip = clip.name;
        // The table names a clip by its file too, unless they agree: glTF clips are often "walk" or "animation0".
        r.label = clip.name == file_stem(path) ? clip.name : file_stem(path) + "/" + clip.name;
        r.output = target;
        r.joints = clip.joint_count();
        r.frames = clip.frame_count;
        r.sample_rate = clip.sample_rate;
        r.raw = clip.raw_bytes();
        r.bytes = bytes.size();
        ClipView view;
        if (ClipView::open(bytes, view) == Status::Ok) r.skeleton_bytes = view.section_sizes().skeleton;
        r.max_error_m = stats.max_error;
        r.seconds = stats.seconds;
        results.push_back(r);
      } catch (const std::exception& e) {
        fail(naming(path, e.what()));
      }
    }
  }
  progress.clear();

  if (!results.empty()) {
    Table t({"<clip", "joints", "frames", "raw bytes", "bytes", "ratio", "max error (cm)", "time (s)", "<output"});
    uint64_t raw = 0, bytes = 0;
    double worst = 0.0, seconds = 0.0;
    for (const Result& r : results) {
      t.add({r.label, std::to_string(r.joints), std::to_string(r.frames), std::to_string(r.raw),
             std::to_string(r.bytes), fixed(double(r.raw) / double(r.bytes), 2), fixed(r.max_error_m * 100.0, 5),
             fixed(r.seconds, 3), r.output});
      raw += r.raw;
      bytes += r.bytes;
      worst = std::max(worst, r.max_error_m);
      seconds += r.seconds;
    }
    if (results.size() > 1) {
      t.rule();
      t.add({std::to_string(results.size()) + " clips", "", "", std::to_string(raw), std::to_string(bytes),
             fixed(double(raw) / double(bytes), 2), fixed(worst * 100.0, 5), fixed(seconds, 3), ""});
    }
    t.print(std::cout);
  }

  if (!csv.empty()) {
    std::ostringstream s;
    s << "input,clip,output,joints,frames,sample_rate_hz,raw_bytes,bytes,skeleton_bytes,max_error_cm,compress_s\n";
    for (const Result& r : results) {
      char nums[160];
      std::snprintf(nums, sizeof nums, "%u,%u,%.9g,%llu,%llu,%llu,%.6f,%.4f", r.joints, r.frames, double(r.sample_rate),
                    static_cast<unsigned long long>(r.raw), static_cast<unsigned long long>(r.bytes),
                    static_cast<unsigned long long>(r.skeleton_bytes), r.max_error_m * 100.0, r.seconds);
      s << csv_field(r.input) << ',' << csv_field(r.clip) << ',' << csv_field(r.output) << ',' << nums << "\n";
    }
    const std::string text = s.str();
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    try {
      write_file_atomic(csv, bytes);
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
  return failures ? kExitFailure : kExitOk;
}

}  // namespace animz::cli
