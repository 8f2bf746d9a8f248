// animz compress: a whole clip library in one command. Files, folders and globs in; every selected clip
// compressed on one pool of -j threads (clips of many files at once, and the blocks of each clip); one .animz
// per clip, named by naming.h's rules; a table, a one-line summary, and optionally CSV and JSON.
//
// Shape (as every command): options -> plan (inputs, imports, clip selection, output names) -> run (the pool)
// -> report. The output bytes depend only on the clip and settings, never on -j or on scheduling.
#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/compression/task_pool.h>
#include <animz/runtime/inspect.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "cli.h"
#include "toolkit.h"

namespace animz::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Options {
  std::vector<std::string> inputs, clips;
  std::string out, rotation = "largest", csv, json, additive_base;
  ErrorOptions error;
  ImportOptions import;
  CompressSettings settings;
  // --scalar-precision [GLOB=]X, in order: the last one whose GLOB matches a track's name sets its precision.
  std::vector<std::pair<std::string, float>> scalar_precision;
  uint32_t jobs = 0;
  bool page_aligned = false, no_skeleton = false, quiet = false, verbose = false, dry_run = false;
};

// One clip to compress: where it comes from and where it goes.
struct Job {
  size_t file = 0;  // index into Plan::files
  uint32_t clip = 0;
  std::string output;
};

struct Plan {
  std::vector<std::string> files;
  std::vector<Import> imports;          // one per file; empty clips when its import failed
  std::vector<std::string> failures;    // messages, in input order
  std::vector<Job> jobs;
};

struct Result {
  bool ok = false;
  std::string error;
  uint64_t raw = 0, bytes = 0, skeleton_bytes = 0;
  double max_error_m = 0.0, seconds = 0.0;
  // Both figures (issue 10): ACL's joint metric and, with a mesh, the largest skinned vertex displacement.
  MetricKind metric = MetricKind::Joint;
  bool has_mesh = false;
  double joint_metric_m = 0.0, mesh_m = 0.0;
  std::string joint_metric_joint, mesh_joint;
  uint32_t mesh_vertex = 0;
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

// Progress on stderr, only on a terminal: clips done / total, raw MB/s, ETA. A pipe or a log gets nothing.
class Progress {
 public:
  Progress(bool enabled, size_t total, uint64_t total_raw)
      : on_(enabled && isatty(STDERR_FILENO)), total_(total), total_raw_(total_raw), start_(Clock::now()) {}
  ~Progress() { clear(); }

  // Called by any worker when a clip is done.
  void done(uint64_t raw) {
    std::lock_guard lock(mutex_);
    ++done_;
    raw_ += raw;
    if (!on_) return;
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = s > 0 ? double(raw_) / s : 0.0;
    const double eta = rate > 0 ? double(total_raw_ - raw_) / rate : 0.0;
    char line[160];
    std::snprintf(line, sizeof line, "\r\033[K%zu/%zu clips, %.1f MB/s raw, ETA %.0f s", done_, total_, rate / 1e6, eta);
    std::cerr << line << std::flush;
    shown_ = true;
  }
  // Erases the line, e.g. before an error message or the table.
  void clear() {
    std::lock_guard lock(mutex_);
    if (shown_) std::cerr << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool on_;
  size_t total_, done_ = 0;
  uint64_t total_raw_, raw_ = 0;
  Clock::time_point start_;
  bool shown_ = false;
  std::mutex mutex_;
};

Parser make_parser(Options& o) {
  Parser p("compress", "IN... -o OUT [options]",
           "Compresses every clip of each IN so that every joint stays within the error bound at every frame and\n"
           "halfway between frames. IN is a clip file (.gltf, .glb, .bvh, .acl.sjson), a folder (searched\n"
           "recursively for those extensions) or a glob such as 'mocap/*.bvh'. --clip chooses clips by name.\n"
           "OUT is one .animz file (one clip only), '-' (stdout, one clip only), a template with {stem} {clip}\n"
           "{index} {name} fields ('out/{stem}_{clip}.animz'), or a folder: OUT/{name}.animz, where {name} is\n"
           "<stem>_<clip>, or <stem> for a clip named like its file (BVH, sjson); the rule does not depend on how\n"
           "many clips a file holds (docs/cli.md). Clips of every file and blocks of each clip share one pool of\n"
           "-j threads; the bytes are the same for any -j. Files are written through a temporary file and a\n"
           "rename. Prints per clip the raw size (frames x joints x 40 bytes), the file size, the ratio, the\n"
           "largest error measured on the decoded file (mm) and the time, then a summary line. Exits 1 if any\n"
           "input or clip fails (the others are still written), 2 for a wrong command line.");
  p.positional("IN", "clip files, folders or globs (one or more)", &o.inputs, 1);
  p.text("-o", "OUT", "output file, '-', template or folder (required)", &o.out);
  p.option("--clip", "NAME|GLOB", "compress only the clips so named (repeatable; default every clip)",
           [&o](const std::string& v) { o.clips.push_back(v); });
  o.error.add_to(p);
  p.number("--sample-rate", "HZ", "a rate in Hz", "resample glTF clips at HZ (default: the clip's own rate)",
           &o.import.sample_rate, Positive);
  p.number("--bvh-unit", "M", "a length in metres", "metres per BVH unit (default: guessed from the height)",
           &o.import.bvh_unit, Positive);
  p.number("-j", "N", "a whole number", "threads (default 0: every core; same output for any N)", &o.jobs, NonNegative);
  p.text("--additive-base", "FILE[:CLIP[@TIME]]",
         "store every clip as an additive clip relative to the pose of CLIP (the file's only clip if not named) at\n"
         "TIME seconds from its first frame (default 0); the error bound holds for that base with the clip applied",
         &o.additive_base);
  p.option("--scalar-precision", "[GLOB=]X",
           "the largest error of the scalar tracks (morph weights: default 0.001), in each track's own units; with\n"
           "GLOB only the tracks so named ('Face/*=0.0005'); repeatable, the last match wins",
           [&o](const std::string& v) {
             const size_t eq = v.rfind('=');
             const std::string glob = eq == std::string::npos ? "" : v.substr(0, eq);
             if (eq != std::string::npos && glob.empty())
               throw UsageError("--scalar-precision expects X or GLOB=X, got '" + v + "'");
             const float x = Parser::number_of<float>("--scalar-precision", "a precision in the track's units",
                                                      eq == std::string::npos ? v : v.substr(eq + 1), Positive);
             o.scalar_precision.emplace_back(glob, x);
           });
  p.number("--block-frames", "N", "a whole number", "frames per block, 1 to 32 (default 0: 16, or fewer blocks for a short clip when smaller)",
           &o.settings.block_frames, NonNegative);
  p.flag("--page-aligned", "start every block on a 4 KiB page (memory mapping, streaming)", &o.page_aligned);
  p.flag("--no-skeleton", "leave out joint names, parents and rest pose (the engine supplies them)", &o.no_skeleton);
  p.choice("--rotation-format", "largest|w", "drop the largest quaternion component (default) or W", {"largest", "w"},
           &o.rotation);
  p.text("--csv", "FILE", "also write the results as CSV ('-': stdout, instead of the table)", &o.csv);
  p.text("--json", "FILE", "also write the results as JSON ('-': stdout, instead of the table)", &o.json);
  p.flag("--quiet", "print errors only (no progress, table or summary)", &o.quiet);
  p.flag("--verbose", "also print the importers' notes and each clip as it is written", &o.verbose);
  p.flag("--dry-run", "print the files that would be written, one per line, and stop (build systems)", &o.dry_run);
  return p;
}

// Inputs expanded, imported (in parallel on the pool), clips selected and named.
Plan plan(const Options& o, TaskPool& pool) {
  Plan plan;
  plan.files = expand_inputs(o.inputs);
  plan.imports.resize(plan.files.size());
  std::vector<std::string> errors(plan.files.size());
  pool.parallel_for(uint32_t(plan.files.size()), [&](uint32_t i) {
    try {
      plan.imports[i] = import_file(plan.files[i], o.import);
      if (plan.imports[i].clips.empty()) errors[i] = plan.files[i] + ": no animation to compress";
    } catch (const std::exception& e) {
      errors[i] = naming(plan.files[i], e.what());
    }
  });
  std::vector<OutputRequest> requests;
  std::vector<bool> pattern_used(o.clips.size(), false);
  for (size_t f = 0; f < plan.files.size(); ++f) {
    if (!errors[f].empty()) {
      plan.failures.push_back(errors[f]);
      continue;
    }
    const std::vector<Clip>& clips = plan.imports[f].clips;
    for (uint32_t c = 0; c < clips.size(); ++c) {
      if (!clip_selected(clips[c].name, o.clips)) continue;
      for (size_t k = 0; k < o.clips.size(); ++k) pattern_used[k] = pattern_used[k] || clip_selected(clips[c].name, {o.clips[k]});
      plan.jobs.push_back({f, c, ""});
      requests.push_back({plan.files[f], clips[c].name, c});
    }
  }
  for (size_t k = 0; k < o.clips.size(); ++k)
    if (!pattern_used[k]) plan.failures.push_back("--clip " + o.clips[k] + ": no clip of the inputs matches");
  // A --scalar-precision GLOB that names no track is a typo, not a choice.
  for (const auto& [glob, precision] : o.scalar_precision) {
    bool used = glob.empty();
    for (const Job& j : plan.jobs)
      for (const ScalarTrack& t : plan.imports[j.file].clips[j.clip].scalars) used = used || clip_selected(t.name, {glob});
    if (!used) plan.failures.push_back("--scalar-precision " + glob + "=...: no scalar track of the clips matches");
  }
  const std::vector<std::string> paths = output_paths(o.out, requests, ".animz");
  for (size_t j = 0; j < plan.jobs.size(); ++j) plan.jobs[j].output = paths[j];
  return plan;
}

// Every job on the pool, biggest clips first so the last ones to finish are short. Writes each output as soon
// as it is compressed.
std::vector<Result> run(const Options& o, Plan& plan, TaskPool& pool, Progress& progress, const AdditiveBase& base) {
  std::vector<Result> results(plan.jobs.size());
  std::vector<size_t> order(plan.jobs.size());
  std::iota(order.begin(), order.end(), size_t(0));
  auto raw_of = [&](size_t j) { return plan.imports[plan.jobs[j].file].clips[plan.jobs[j].clip].raw_bytes(); };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return raw_of(a) > raw_of(b); });
  if (output_is_folder(o.out, ".animz") && !plan.jobs.empty()) {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec))
      throw Error(o.out + ": is a file, but the clips need a folder to go in");
    fs::create_directories(o.out, ec);
    if (ec) throw Error(o.out + ": cannot create the output folder: " + ec.message());
  }
  CompressSettings settings = o.settings;
  settings.pool = &pool;
  std::mutex print;
  // The clips of one file share its mesh and, given the same skeleton and joint settings, its metric: fitted and
  // built once per file, not per clip (building the mesh metric sorts every vertex's points; issue 10's time).
  struct SharedMetric {
    Skeleton skeleton;
    std::vector<JointError> joint_error;
    std::optional<SkinnedMesh> mesh;
    MetricKind kind = MetricKind::Joint;
    std::optional<Metric> metric;  // for clips with joints
  };
  std::vector<std::shared_ptr<const SharedMetric>> shared(plan.files.size());
  std::mutex shared_lock;
  auto shared_metric = [&](const Clip& clip, size_t file) {
    auto same = [&](const SharedMetric& m) {
      const Skeleton& a = m.skeleton;
      const Skeleton& b = clip.skeleton;
      if (a.names != b.names || a.parents != b.parents || a.rest.size() != b.rest.size() ||
          m.joint_error.size() != clip.joint_error.size())
        return false;
      for (size_t j = 0; j < a.rest.size(); ++j) {
        const Transform &x = a.rest[j], &y = b.rest[j];
        const float u[10] = {x.rotation.x, x.rotation.y, x.rotation.z, x.rotation.w, x.translation.x,
                             x.translation.y, x.translation.z, x.scale.x, x.scale.y, x.scale.z};
        const float v[10] = {y.rotation.x, y.rotation.y, y.rotation.z, y.rotation.w, y.translation.x,
                             y.translation.y, y.translation.z, y.scale.x, y.scale.y, y.scale.z};
        if (!std::equal(u, u + 10, v)) return false;
      }
      for (size_t j = 0; j < clip.joint_error.size(); ++j)
        if (m.joint_error[j].shell_distance != clip.joint_error[j].shell_distance ||
            m.joint_error[j].threshold != clip.joint_error[j].threshold)
          return false;
      return true;
    };
    {
      std::lock_guard lock(shared_lock);
      if (shared[file] && same(*shared[file])) return shared[file];
    }
    auto m = std::make_shared<SharedMetric>();
    m->skeleton = clip.skeleton;
    m->joint_error = clip.joint_error;
    m->mesh = o.error.mesh_for(clip, plan.imports[file], plan.files[file]);
    m->kind = o.error.kind(m->mesh.has_value(), plan.files[file]);
    // Built only where compress would build it (a clip with joints and valid settings); compress reports errors.
    if (clip.joint_count() > 0 && clip.joint_error.size() == clip.joint_count() && clip.skeleton.rest.size() == clip.joint_count() &&
        clip.skeleton.parents.size() == clip.joint_count()) {
      try {
        validate(clip.skeleton, clip.name.empty() ? "clip" : clip.name);  // parents in range before composing
        m->metric.emplace(clip.skeleton, clip.joint_error, m->kind, m->mesh ? &*m->mesh : nullptr,
                          clip.name.empty() ? "mesh" : clip.name + ": mesh");
      } catch (const Error&) {
        m->metric.reset();  // compress builds it and throws the same error in its own order
      }
    }
    std::lock_guard lock(shared_lock);
    shared[file] = m;
    return std::shared_ptr<const SharedMetric>(m);
  };
  pool.parallel_for(uint32_t(order.size()), [&](uint32_t i) {
    const Job& job = plan.jobs[order[i]];
    Result& r = results[order[i]];
    Clip& clip = plan.imports[job.file].clips[job.clip];
    r.raw = clip.raw_bytes();
    try {
      o.error.apply(clip);
      for (ScalarTrack& t : clip.scalars)
        for (const auto& [glob, precision] : o.scalar_precision)
          if (glob.empty() || clip_selected(t.name, {glob})) t.precision = precision;
      // The skinned mesh (--mesh FILE's, else the source's own) is what the error metric bounds (issue 10).
      CompressSettings clip_settings = settings;
      const std::shared_ptr<const SharedMetric> sm = shared_metric(clip, job.file);
      const std::optional<SkinnedMesh>& mesh = sm->mesh;
      clip_settings.mesh = mesh ? &*mesh : nullptr;
      clip_settings.metric = sm->kind;
      clip_settings.prebuilt_metric = sm->metric ? &*sm->metric : nullptr;
      if (!base.pose.empty()) {  // make_additive keeps the skeleton, so the metric above is the additive clip's
        check_same_skeleton(clip.skeleton, base.skeleton, base.spec);
        clip = make_additive(clip, base.pose, base.spec);
        clip_settings.additive_base = base.pose;
      }
      CompressStats stats;
      const std::vector<std::byte> bytes = compress(clip, clip_settings, &stats);
      if (job.output == "-") {
        std::cout.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        std::cout.flush();
        if (!std::cout) throw Error("standard output: write failed");
      } else {
        if (fs::path(job.output).has_parent_path()) {
          std::error_code ec;
          fs::create_directories(fs::path(job.output).parent_path(), ec);  // a template's folders
        }
        write_file_atomic(job.output, bytes);
      }
      r.bytes = bytes.size();
      ClipView view;
      if (ClipView::open(bytes, view) == Status::Ok) r.skeleton_bytes = inspect::section_sizes(view).skeleton;
      r.max_error_m = stats.max_error;
      r.metric = stats.metric;
      r.joint_metric_m = stats.joint_metric_error;
      // A clip of scalar tracks only has no joint to name.
      if (stats.joint_metric_joint < clip.skeleton.names.size())
        r.joint_metric_joint = clip.skeleton.names[stats.joint_metric_joint];
      r.has_mesh = mesh.has_value() && clip.joint_count() > 0;
      if (r.has_mesh) {
        r.mesh_m = stats.mesh_max_error;
        r.mesh_vertex = stats.mesh_worst_vertex;
        r.mesh_joint = clip.skeleton.names[stats.mesh_worst_joint];
      }
      r.seconds = stats.seconds;
      r.ok = true;
      if (o.verbose) {
        progress.clear();
        std::lock_guard lock(print);
        std::cerr << "wrote " << job.output << " (" << clip.name << ", " << r.bytes << " bytes)\n";
      }
    } catch (const std::exception& e) {
      r.error = naming(plan.files[job.file], e.what());
    }
    progress.done(r.raw);
    // The clip's samples are no longer needed: a big library need not stay in memory to the end.
    clip.samples = {};
    clip.samples.shrink_to_fit();
  });
  return results;
}

// The clip's label in the table: its file too, unless they agree (glTF clips are often "walk" or "animation0").
std::string label(const std::string& input, const std::string& clip) {
  return clip == file_stem(input) ? clip : file_stem(input) + "/" + clip;
}

}  // namespace

int cmd_compress(std::span<const std::string> args) {
  Options o;
  Parser p = make_parser(o);
  if (auto code = p.parse(args)) return *code;
  if (o.out.empty()) return p.usage_error("-o OUT is required");
  if (o.csv == "-" && o.json == "-") return p.usage_error("--csv - and --json - both ask for stdout: give one a file");
  if (o.out == "-" && (o.csv == "-" || o.json == "-"))
    return p.usage_error("-o - writes the clip to stdout: --csv and --json need a file then");
  if (output_is_folder(o.out, ".animz") && fs::path(o.out).has_extension() && !fs::is_directory(o.out))
    return p.usage_error("OUT must be an .animz file, '-', a template or a folder, got '" + o.out + "'");
  if (o.quiet && o.verbose) return p.usage_error("--quiet and --verbose exclude each other");
  o.settings.rotation_format = o.rotation == "w" ? RotationFormat::DropW : RotationFormat::DropLargest;
  o.settings.page_aligned = o.page_aligned;
  o.settings.embed_skeleton = !o.no_skeleton;

  const auto start = Clock::now();
  TaskPool pool(o.jobs);
  Plan pl;
  AdditiveBase base;
  try {
    o.error.load_mesh();
    if (!o.additive_base.empty()) base = load_additive_base(o.additive_base, o.import);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  } catch (const Error& e) {
    std::cerr << "animz compress: " << e.what() << "\n";
    return kExitFailure;
  }
  try {
    pl = plan(o, pool);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  }
  const std::vector<Job>& jobs = pl.jobs;
  if (o.dry_run) {
    for (const std::string& f : pl.failures) std::cerr << "animz compress: " << f << "\n";
    for (const Job& j : jobs) std::cout << j.output << "\n";
    return pl.failures.empty() ? kExitOk : kExitFailure;
  }
  uint64_t total_raw = 0;
  for (const Job& j : jobs) total_raw += pl.imports[j.file].clips[j.clip].raw_bytes();
  for (const std::string& f : pl.failures) std::cerr << "animz compress: " << f << "\n";
  if (o.verbose)
    for (size_t f = 0; f < pl.files.size(); ++f)
      for (const std::string& note : pl.imports[f].notes)
        std::cerr << (note.starts_with(pl.files[f]) ? note : pl.files[f] + ": " + note) << "\n";

  Progress progress(!o.quiet && o.out != "-", jobs.size(), total_raw);
  std::vector<Result> results;
  try {
    results = run(o, pl, pool, progress, base);
  } catch (const std::exception& e) {
    progress.clear();
    std::cerr << "animz compress: " << e.what() << "\n";
    return kExitFailure;
  }
  progress.clear();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  size_t failures = pl.failures.size();
  for (const Result& r : results)
    if (!r.ok) {
      std::cerr << "animz compress: " << r.error << "\n";
      ++failures;
    }

  // Report: table and summary on stdout (unless stdout carries the clip, the CSV or the JSON), CSV, JSON.
  uint64_t raw = 0, bytes = 0;
  double worst = 0.0, worst_joint_metric = 0.0, worst_mesh = 0.0;
  size_t written = 0, with_mesh = 0;
  for (const Result& r : results)
    if (r.ok) {
      raw += r.raw;
      bytes += r.bytes;
      worst = std::max(worst, r.max_error_m);
      worst_joint_metric = std::max(worst_joint_metric, r.joint_metric_m);
      worst_mesh = std::max(worst_mesh, r.mesh_m);
      with_mesh += r.has_mesh;
      ++written;
    }
  const double mb_s = wall > 0 ? double(raw) / 1e6 / wall : 0.0, clips_s = wall > 0 ? double(written) / wall : 0.0;
  const bool stdout_taken = o.out == "-" || o.csv == "-" || o.json == "-";
  if (!o.quiet && !stdout_taken && written > 0) {
    Table t({"<clip", "joints", "frames", "raw bytes", "bytes", "ratio", "<metric", "max error (mm)", "joint (mm)",
             "<at joint", "mesh (mm)", "at vertex", "time (s)", "<output"});
    for (size_t j = 0; j < jobs.size(); ++j) {
      const Result& r = results[j];
      if (!r.ok) continue;
      const Clip& c = pl.imports[jobs[j].file].clips[jobs[j].clip];
      const bool joints = c.joint_count() > 0;  // a clip of scalar tracks only has no joint figure
      t.add({label(pl.files[jobs[j].file], c.name), std::to_string(c.joint_count()), std::to_string(c.frame_count),
             std::to_string(r.raw), std::to_string(r.bytes), fixed(double(r.raw) / double(r.bytes), 2),
             joints ? metric_name(r.metric) : "-", joints ? fixed(r.max_error_m * 1000.0, 4) : "-",
             joints ? fixed(r.joint_metric_m * 1000.0, 4) : "-", joints ? r.joint_metric_joint : "-", r.has_mesh ? fixed(r.mesh_m * 1000.0, 4) : "-",
             r.has_mesh ? std::to_string(r.mesh_vertex) + " " + r.mesh_joint : "-", fixed(r.seconds, 3), jobs[j].output});
    }
    t.print(std::cout);
  }
  if (!o.quiet) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "%zu clip(s) from %zu file(s): %.2f MB raw -> %.2f MB (ratio %.2f), max error %.4f mm, %.2f s on %u "
                  "thread(s): %.1f MB/s raw, %.1f clips/s%s",
                  written, pl.files.size(), double(raw) / 1e6, double(bytes) / 1e6,
                  bytes ? double(raw) / double(bytes) : 0.0, worst * 1000.0, wall, pool.threads(), mb_s, clips_s,
                  failures ? (", " + std::to_string(failures) + " failed").c_str() : "");
    (stdout_taken ? std::cerr : std::cout) << line << "\n";
    if (with_mesh)
      (stdout_taken ? std::cerr : std::cout) << "largest joint-metric error " << fixed(worst_joint_metric * 1000.0, 4)
                                             << " mm; largest mesh-vertex displacement " << fixed(worst_mesh * 1000.0, 4)
                                             << " mm (" << with_mesh << " clip(s) with a mesh)\n";
  }

  try {
    if (!o.csv.empty()) {
      std::ostringstream s;
      s << "input,clip,output,joints,frames,sample_rate_hz,raw_bytes,bytes,skeleton_bytes,max_error_mm,compress_s,"
           "metric,joint_metric_max_mm,joint_metric_worst_joint,mesh_max_mm,mesh_worst_vertex,mesh_worst_joint\n";
      for (size_t j = 0; j < jobs.size(); ++j) {
        const Result& r = results[j];
        if (!r.ok) continue;
        const Clip& c = pl.imports[jobs[j].file].clips[jobs[j].clip];
        char nums[160];
        std::snprintf(nums, sizeof nums, "%u,%u,%.9g,%llu,%llu,%llu,%.6f,%.4f", c.joint_count(), c.frame_count,
                      double(c.sample_rate), static_cast<unsigned long long>(r.raw),
                      static_cast<unsigned long long>(r.bytes), static_cast<unsigned long long>(r.skeleton_bytes),
                      r.max_error_m * 1000.0, r.seconds);
        char figures[64];
        std::snprintf(figures, sizeof figures, "%.6f", r.joint_metric_m * 1000.0);
        s << csv_field(pl.files[jobs[j].file]) << ',' << csv_field(c.name) << ',' << csv_field(jobs[j].output) << ','
          << nums << ',' << metric_name(r.metric) << ',' << figures << ',' << csv_field(r.joint_metric_joint) << ',';
        if (r.has_mesh) {
          std::snprintf(figures, sizeof figures, "%.6f,%u", r.mesh_m * 1000.0, r.mesh_vertex);
          s << figures << ',' << csv_field(r.mesh_joint);
        } else {
          s << ",,";
        }
        s << "\n";
      }
      write_output(o.csv, s.str());
    }
    if (!o.json.empty()) {
      nlohmann::ordered_json doc;
      doc["animz_version"] = version();
      doc["command"] = "compress";
      nlohmann::ordered_json clips = nlohmann::ordered_json::array();
      for (size_t j = 0; j < jobs.size(); ++j) {
        const Result& r = results[j];
        const Clip& c = pl.imports[jobs[j].file].clips[jobs[j].clip];
        nlohmann::ordered_json e;
        e["input"] = pl.files[jobs[j].file];
        e["clip"] = c.name;
        e["output"] = jobs[j].output;
        e["ok"] = r.ok;
        if (!r.ok) {
          e["error"] = r.error;
        } else {
          e["joints"] = c.joint_count();
          e["frames"] = c.frame_count;
          e["sample_rate_hz"] = c.sample_rate;
          e["raw_bytes"] = r.raw;
          e["bytes"] = r.bytes;
          e["skeleton_bytes"] = r.skeleton_bytes;
          e["ratio"] = double(r.raw) / double(r.bytes);
          e["max_error_mm"] = r.max_error_m * 1000.0;
          e["compress_s"] = r.seconds;
          e["metric"] = metric_name(r.metric);
          e["joint_metric_max_mm"] = r.joint_metric_m * 1000.0;
          e["joint_metric_worst_joint"] = r.joint_metric_joint;
          if (r.has_mesh) {
            e["mesh_max_mm"] = r.mesh_m * 1000.0;
            e["mesh_worst_vertex"] = r.mesh_vertex;
            e["mesh_worst_joint"] = r.mesh_joint;
          }
        }
        clips.push_back(std::move(e));
      }
      doc["clips"] = std::move(clips);
      doc["failures"] = pl.failures;
      doc["summary"] = {{"files", pl.files.size()}, {"clips", written},       {"failed", failures},
                        {"raw_bytes", raw},          {"bytes", bytes},         {"max_error_mm", worst * 1000.0},
                        {"joint_metric_max_mm", worst_joint_metric * 1000.0},
                        {"mesh_max_mm", with_mesh ? nlohmann::ordered_json(worst_mesh * 1000.0) : nlohmann::ordered_json()},
                        {"wall_s", wall},            {"threads", pool.threads()}, {"raw_mb_per_s", mb_s},
                        {"clips_per_s", clips_s}};
      write_output(o.json, doc.dump(2) + "\n");
    }
  } catch (const std::exception& e) {
    std::cerr << "animz compress: " << e.what() << "\n";
    ++failures;
  }
  return failures ? kExitFailure : kExitOk;
}

}  // namespace animz::cli
