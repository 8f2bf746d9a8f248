// animz benchmarks: the clips both benchmarks run on, ACL's reference figures, and a small timing harness
// (medians of many samples, since the machines these run on are shared and noisy).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/import.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.h"

#ifndef ANIMZ_BENCH_SHARED_DIR
#define ANIMZ_BENCH_SHARED_DIR "../shared"
#endif

namespace animz::bench {

using namespace animz::offline;

// ---------------------------------------------------------------------------------------------------------------
// Reference figures: one row of ../shared/reference/acl_ozz_reference*.csv, by column name. Values that are not
// numbers ("unreachable", "NA", "invalid") read as NaN.
struct Reference {
  std::string clip;
  std::map<std::string, double> values;
  double get(const std::string& column) const {
    const auto it = values.find(column);
    return it == values.end() ? std::nan("") : it->second;
  }
};

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    out.push_back(cell);
  }
  return out;
}

inline double parse_number(const std::string& s) {
  if (s.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' ? v : std::nan("");
}

// Reads every acl_ozz_reference*.csv in dir; later files do not replace earlier rows.
inline std::map<std::string, Reference> read_references(const std::string& dir) {
  std::map<std::string, Reference> refs;
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".csv" && e.path().filename().string().rfind("acl_ozz_reference", 0) == 0)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    if (!std::getline(in, line)) continue;
    const std::vector<std::string> header = split_csv_line(line);
    while (std::getline(in, line)) {
      const std::vector<std::string> cells = split_csv_line(line);
      if (cells.empty() || cells[0].empty()) continue;
      Reference r;
      r.clip = cells[0];
      for (size_t i = 1; i < cells.size() && i < header.size(); ++i) r.values[header[i]] = parse_number(cells[i]);
      refs.emplace(r.clip, std::move(r));
    }
  }
  return refs;
}

// ---------------------------------------------------------------------------------------------------------------
// The clips: by default every ../shared/data/acl/*.acl.sjson (the inputs of ACL's reference figures), the BVH
// files of the Debian package assimp-testmodels and the Castle Game Engine knight (one clip per animation).
struct BenchClip {
  std::string label;      // e.g. "cmu_01_01_120hz", "bvh/01_01", "knight/Walk"
  std::string path;
  Clip clip;
  const Reference* ref = nullptr;  // ACL's row for the same motion, when there is one
};

inline std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline std::vector<std::string> default_clip_paths(const std::string& shared_dir) {
  std::vector<std::string> paths;
  std::error_code ec;
  std::vector<std::string> acl;
  for (const auto& e : std::filesystem::directory_iterator(shared_dir + "/data/acl", ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 10 && name.compare(name.size() - 10, 10, ".acl.sjson") == 0) acl.push_back(e.path().string());
  }
  std::sort(acl.begin(), acl.end());
  paths.insert(paths.end(), acl.begin(), acl.end());
  for (const char* p : {"/usr/share/assimp/models/BVH/01_01.bvh", "/usr/share/assimp/models/BVH/01_03.bvh",
                        "/usr/share/assimp/models/BVH/Boxing_Toes.bvh",
                        "/usr/share/doc/castle-game-engine-doc/examples/animations/play_animation/data/gltf_knight/"
                        "knight.gltf"})
    if (std::filesystem::exists(p, ec)) paths.push_back(p);
  return paths;
}

// Finds ACL's row for a clip: the .acl.sjson file's own name; for a BVH "<stem>_<rate>hz" or
// "cmu_<stem>_<rate>hz"; for a glTF animation "cge_<file>_<animation>_<rate>hz". Joint and frame counts must
// match, so that per-pose figures compare like with like.
inline const Reference* find_reference(const std::map<std::string, Reference>& refs, const std::string& path,
                                       const Clip& clip) {
  const std::filesystem::path p(path);
  std::string stem = p.filename().string();
  stem = stem.substr(0, stem.find('.'));
  const std::string rate = std::to_string(int(std::lround(clip.sample_rate))) + "hz";
  const std::string s = lower(stem);
  std::vector<std::string> names = {stem, s + "_" + rate, "cmu_" + s + "_" + rate,
                                    "cge_" + s + "_" + lower(clip.name) + "_" + rate};
  for (const std::string& n : names) {
    const auto it = refs.find(n);
    if (it == refs.end()) continue;
    const Reference& r = it->second;
    if (r.get("bones") == double(clip.joint_count()) && r.get("samples") == double(clip.frame_count)) return &r;
  }
  return nullptr;
}

// Imports every clip of every path, skipping (with a note on stderr) files that fail to import.
// glTF clips are resampled at gltf_rate Hz (0 keeps each clip's own rate): 30 Hz, as ACL's figures for the Castle
// Game Engine characters were (../shared/data/README.md), so that they compare like with like.
inline std::vector<BenchClip> load_clips(const std::vector<std::string>& paths,
                                         const std::map<std::string, Reference>& refs, const std::string& filter,
                                         float gltf_rate = 30.0f) {
  std::vector<BenchClip> out;
  for (const std::string& path : paths) {
    const std::filesystem::path p(path);
    std::string stem = p.filename().string();
    stem = stem.substr(0, stem.find('.'));
    const bool acl = path.size() > 6 && path.compare(path.size() - 6, 6, ".sjson") == 0;
    const std::string ext = p.extension().string();
    const bool multi = ext == ".gltf" || ext == ".glb";  // labels name the animation: known after the import
    if (!filter.empty() && !multi && (acl ? stem : ext.substr(1) + "/" + stem).find(filter) == std::string::npos)
      continue;
    try {
      ImportOptions options;
      if (multi) options.sample_rate = gltf_rate;
      Import imp = import_file(path, options);
      for (Clip& c : imp.clips) {
        BenchClip b;
        b.path = path;
        if (acl)
          b.label = stem;
        else if (imp.clips.size() == 1)
          b.label = ext.substr(1) + "/" + stem;
        else
          b.label = stem + "/" + c.name;
        if (!filter.empty() && b.label.find(filter) == std::string::npos) continue;
        b.ref = find_reference(refs, path, c);
        b.clip = std::move(c);
        out.push_back(std::move(b));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "skipping %s: %s\n", path.c_str(), e.what());
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Timing.
inline double now_ns() {
  return double(std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::steady_clock::now().time_since_epoch())
                    .count());
}

inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The value below which a fraction q of the samples fall (nearest rank).
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t i = size_t(std::clamp(q, 0.0, 1.0) * double(v.size() - 1) + 0.5);
  return v[i];
}

struct Timing {
  double median_ns = 0.0;  // per operation
  double p10_ns = 0.0;     // 10th percentile: the warm-cache figure on a loaded machine (see docs/performance.md)
  double min_ns = 0.0;
  size_t samples = 0;
};

// Times `body` (which performs ops_per_body operations): calls it `reps` times per sample, reps chosen so a
// sample lasts at least min_sample_ns, and takes samples until budget_ns is spent (at least min_samples).
// `between` runs before each sample, untimed (to reset caches the body must not profit from). Returns ns per op.
template <class Body, class Between>
Timing measure(Body&& body, Between&& between, double ops_per_body, double budget_ns, bool allow_reps = true,
               double min_sample_ns = 20000.0, size_t min_samples = 21, size_t max_samples = 5001) {
  between();
  body();  // warm-up: caches, branch predictors, first-use checksums
  between();
  double t0 = now_ns();
  body();
  const double once = std::max(now_ns() - t0, 1.0);
  const size_t reps = allow_reps ? size_t(std::max(1.0, std::ceil(min_sample_ns / once))) : 1;
  const size_t want = size_t(std::clamp(budget_ns / (once * double(reps)), double(min_samples), double(max_samples)));
  std::vector<double> per_op;
  per_op.reserve(want);
  for (size_t s = 0; s < want; ++s) {
    between();
    t0 = now_ns();
    for (size_t r = 0; r < reps; ++r) body();
    per_op.push_back((now_ns() - t0) / (double(reps) * ops_per_body));
  }
  Timing t;
  t.median_ns = median(per_op);
  t.p10_ns = quantile(per_op, 0.1);
  t.min_ns = *std::min_element(per_op.begin(), per_op.end());
  t.samples = per_op.size();
  return t;
}

// Times passes made of short timed pieces: chunk(c) runs piece c of a pass (c < chunks) and returns how many
// operations it did. A pass that lasts milliseconds is almost always interrupted on a busy machine, so each
// piece (tens of microseconds) is timed alone: the figure is the sum over the pieces of each piece's median
// (or 10th percentile, or minimum) over the passes, divided by the operations of a pass. That is a whole pass,
// every operation in it counted, as if no piece had been descheduled. `between` runs untimed before each pass.
// The first pass only warms up. Returns ns per op.
template <class Chunk, class Between>
Timing measure_passes(Chunk&& chunk, Between&& between, uint32_t chunks, double budget_ns, size_t min_passes = 11,
                      size_t max_passes = 2001) {
  between();
  for (uint32_t c = 0; c < chunks; ++c) chunk(c);
  // The cost of reading the clock twice, taken off every piece.
  std::vector<double> empty(201);
  for (double& e : empty) {
    const double t0 = now_ns();
    e = now_ns() - t0;
  }
  const double overhead = median(empty);
  std::vector<std::vector<double>> times(chunks);
  double ops = 0.0, spent = 0.0;
  size_t passes = 0;
  while (passes < min_passes || (spent < budget_ns && passes < max_passes)) {
    between();
    for (uint32_t c = 0; c < chunks; ++c) {
      const double t0 = now_ns();
      const uint32_t n = chunk(c);
      const double dt = now_ns() - t0;
      spent += dt;
      times[c].push_back(std::max(dt - overhead, 0.0));
      if (passes == 0) ops += n;
    }
    ++passes;
  }
  Timing t;
  for (const std::vector<double>& v : times) {
    t.median_ns += median(v);
    t.p10_ns += quantile(v, 0.1);
    t.min_ns += *std::min_element(v.begin(), v.end());
  }
  const double per = ops > 0.0 ? 1.0 / ops : 0.0;
  t.median_ns *= per;
  t.p10_ns *= per;
  t.min_ns *= per;
  t.samples = passes;
  return t;
}

// ---------------------------------------------------------------------------------------------------------------
// About the machine, for the report.
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return "unknown";
}

inline std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

inline void print_machine(const char* what) {
  std::printf("# %s\n", what);
  std::printf("cpu: %s, %u hardware threads; compiler: %s%s; load average: %s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(),
#ifdef __VERSION__
              __VERSION__,
#else
              "?",
#endif
#ifdef NDEBUG
              "",
#else
              " (assertions on: not a release build, figures are not representative)",
#endif
              load_average().c_str());
}

// Options shared by the benchmarks, declared on the command line's one parser (tools/cli.h).
struct CommonArgs {
  std::string shared_dir = ANIMZ_BENCH_SHARED_DIR;
  std::string filter;
  std::vector<std::string> paths;
  double budget_ms = 250.0;
  float gltf_rate = 30.0f;

  void add_to(animz::cli::Parser& p, bool budget) {
    p.positional("CLIP", "clip files (default: every real clip under --shared)", &paths);
    p.text("--filter", "TEXT", "only clips whose name contains TEXT", &filter);
    p.text("--shared", "DIR", "the shared folder with data/ and reference/ (default ../shared)", &shared_dir);
    p.number("--gltf-rate", "HZ", "a rate in Hz", "resampling rate of glTF clips (default 30)", &gltf_rate,
             animz::cli::Positive);
    if (budget)
      p.number("--budget-ms", "MS", "a time in ms", "time spent per figure (default 250)", &budget_ms,
               animz::cli::Positive);
  }
};

}  // namespace animz::bench
