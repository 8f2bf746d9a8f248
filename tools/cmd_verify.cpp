// animz verify: measures a compressed file against the clip it was made from, with the project's error metric
// at every frame and halfway between frames, as a player would interpolate them.
#include <animz/compression/additive.h>
#include <animz/compression/error.h>
#include <animz/compression/metric.h>
#include <animz/compression/import.h>
#include <animz/runtime/additive.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "cli.h"
#include "toolkit.h"

namespace animz::cli {

namespace {

std::string describe_bound(const Clip& clip) {
  const JointError& first = clip.joint_error[0];
  bool same_threshold = true, same_shell = true;
  uint32_t high = 0;
  for (const JointError& e : clip.joint_error) {
    same_threshold &= e.threshold == first.threshold;
    if (e.shell_distance == kHighAccuracyShellDistance)
      ++high;
    else
      same_shell &= e.shell_distance == first.shell_distance;
  }
  std::string s = same_threshold ? fixed(first.threshold * 1000.0, 4) + " mm" : "per-joint thresholds";
  float shell = first.shell_distance;
  for (const JointError& e : clip.joint_error)
    if (e.shell_distance != kHighAccuracyShellDistance) {
      shell = e.shell_distance;
      break;
    }
  s += same_shell ? " at a " + fixed(shell * 1000.0, 1) + " mm shell" : " at per-joint shell distances";
  if (high) s += " (" + std::to_string(high) + " high-accuracy joint(s) at 1000 mm)";
  return s;
}

struct Options {
  std::vector<std::string> files;
  std::vector<std::string> clips;
  std::string json;
  bool timeline = false;  // --timeline: the error at every time measured, in the JSON
  std::string additive_base;  // --additive-base FILE[:CLIP[@TIME]]
  AdditiveBase base;
  ErrorOptions error;
  ImportOptions import;
};

// One FILE measured against its clip of SOURCE.
struct Verdict {
  std::string file, clip;
  uint32_t joints = 0, frames = 0;
  float sample_rate = 0.0f;
  std::string bound, additive_base;  // additive_base: the spec an additive FILE was measured over
  ErrorReport report;
  std::string worst_joint, where, mesh_joint;
  // ACL's joint metric (the clip's shells), whatever metric the bound is measured with (issue 10's two figures).
  double joint_metric = 0.0;
  std::string joint_metric_joint;
  double seconds = 0.0;
  struct Scalar {
    std::string name;
    double max = 0.0, worst_time = 0.0;  // in the track's units; seconds
    float precision = 0.0f;
  };
  std::vector<Scalar> scalars;  // every scalar track of FILE, at every frame and midpoint
  bool held() const {
    bool ok = report.bound_held;
    for (const Scalar& x : scalars) ok = ok && x.max <= double(x.precision) * (1.0 + 1e-6);
    return ok;
  }
};

// Each scalar track of the file against the source's track of that name, at every frame and midpoint (the
// source interpolated linearly, as playback does). Throws Error naming the file or source.
std::vector<Verdict::Scalar> scalar_errors(const Clip& raw, const AnimzFile& file, const std::string& source) {
  ScalarTracks tracks;
  if (const Status s = tracks.init(file.view); s != Status::Ok)
    throw Error(file.path + ": scalar tracks: " + describe(s));
  std::vector<Verdict::Scalar> out(tracks.track_count());
  std::vector<const ScalarTrack*> from(tracks.track_count());
  for (uint32_t i = 0; i < tracks.track_count(); ++i) {
    out[i].name = std::string(tracks.track(i).name);
    out[i].precision = tracks.track(i).precision;
    for (const ScalarTrack& t : raw.scalars)
      if (t.name == out[i].name && t.components == tracks.track(i).components) from[i] = &t;
    if (!from[i]) throw Error(source + ": clip '" + raw.name + "' has no scalar track '" + out[i].name + "' of " + file.path);
  }
  std::vector<float> values(tracks.value_count());
  const uint32_t steps = raw.frame_count > 1 ? 2 * raw.frame_count - 1 : 1;
  for (uint32_t step = 0; step < steps; ++step) {
    const double t = step * 0.5 / double(raw.sample_rate);
    if (const Status s = tracks.sample(t, Looping::Clamp, Rounding::None, values); s != Status::Ok)
      throw Error(file.path + ": scalar tracks at " + fixed(t, 4) + " s: " + describe(s));
    const uint32_t a = step / 2, b = std::min(a + step % 2, raw.frame_count - 1);
    for (uint32_t i = 0; i < tracks.track_count(); ++i) {
      const ScalarTrack& r = *from[i];
      for (uint32_t c = 0; c < r.components; ++c) {
        const float va = r.values[size_t(a) * r.components + c], vb = r.values[size_t(b) * r.components + c];
        const double e = std::fabs(double(values[tracks.track(i).first + c]) - (va + (vb - va) * (step % 2 ? 0.5f : 0.0f)));
        if (e > out[i].max) out[i].max = e, out[i].worst_time = t;
      }
    }
  }
  return out;
}

// SOURCE imported at most once per sample rate (a multi-clip glTF is checked against many files).
class SourceCache {
 public:
  SourceCache(std::string source, ImportOptions options) : source_(std::move(source)), options_(std::move(options)) {}
  const std::string& path() const { return source_; }
  Import& get(float rate) {
    for (auto& [r, imported] : cache_)
      if (r == rate) return imported;
    ImportOptions o = options_;
    o.sample_rate = rate;
    try {
      cache_.emplace_back(rate, import_file(source_, o));
    } catch (const Error& e) {
      throw Error(naming(source_, e.what()));
    }
    return cache_.back().second;
  }
  float own_rate() const { return options_.sample_rate; }

 private:
  std::string source_;
  ImportOptions options_;
  std::vector<std::pair<float, Import>> cache_;
};

Verdict verify_one(const Options& o, SourceCache& sources, const std::string& path) {
  const std::unique_ptr<AnimzFile> file = open_animz(path);
  const ClipView& v = file->view;
  const std::string& source = sources.path();
  Import* imported = &sources.get(sources.own_rate());
  int index = pick_clip(*imported, v, o.clips, source, file->path);
  // A glTF clip compressed at another rate than its own imports with other frame counts: try FILE's rate.
  if ((index < 0 || !clip_fits(imported->clips[size_t(index)], v)) && sources.own_rate() == 0.0f &&
      (ends_with_ci(source, ".gltf") || ends_with_ci(source, ".glb"))) {
    imported = &sources.get(v.sample_rate());
    index = pick_clip(*imported, v, o.clips, source, file->path);
  }
  if (index < 0) {
    if (!o.clips.empty()) throw Error(source + ": no clip matches --clip " + o.clips[0]);
    throw Error(source + ": no clip has the " + std::to_string(v.joint_count()) + " joints and " +
                std::to_string(v.frame_count()) + " frames of " + file->path);
  }
  Clip raw = imported->clips[size_t(index)];  // a copy: the error options change it
  if (!clip_fits(raw, v))
    throw Error(source + ": clip '" + raw.name + "' has " + std::to_string(raw.joint_count()) + " joints and " +
                std::to_string(raw.frame_count) + " frames, " + file->path + " has " + std::to_string(v.joint_count()) +
                " and " + std::to_string(v.frame_count()));
  o.error.apply(raw);
  // An additive clip is measured where it is seen, as compress measured it: the base with the decoded clip
  // applied, against the base with the raw additive applied (docs/additive.md).
  const std::span<const Transform> base = o.base.pose;
  if (v.additive() && base.empty())
    throw Error(file->path + ": an additive clip: give --additive-base FILE[:CLIP[@TIME]], the base it was made from");
  if (!v.additive() && !base.empty())
    throw Error(file->path + ": --additive-base " + o.base.spec + " was given, but the clip is not additive");
  if (!base.empty()) {
    check_same_skeleton(raw.skeleton, o.base.skeleton, o.base.spec);
    const Clip additive = make_additive(raw, base, o.base.spec);
    for (uint32_t f = 0; f < raw.frame_count; ++f) {
      const std::span<Transform> frame(&raw.at(f, 0), raw.joint_count());
      if (AdditiveJob{base, std::span(&additive.at(f, 0), raw.joint_count()), 1.0f, frame}.run() != Status::Ok)
        throw Error(o.base.spec + ": the additive base cannot be applied to clip '" + raw.name + "'");
    }
  }
  // Joint j of the file is joint to_raw[j] of the source: the same name when the file has names for all.
  const uint32_t n = v.joint_count();
  std::vector<uint32_t> to_raw(n);
  for (uint32_t j = 0; j < n; ++j) to_raw[j] = j;
  if (v.has_skeleton()) {
    std::unordered_map<std::string, uint32_t> by_name;
    for (uint32_t j = 0; j < n; ++j) by_name.emplace(raw.skeleton.names[j], j);
    std::vector<uint32_t> mapped(n);
    std::vector<bool> taken(n, false);
    bool all = true;
    // Only a one-to-one match will do: every source joint must receive exactly one decoded joint.
    for (uint32_t j = 0; j < n && all; ++j) {
      const auto it = by_name.find(std::string(v.joint_name(j)));
      all = it != by_name.end() && !taken[it->second];
      if (all) {
        mapped[j] = it->second;
        taken[it->second] = true;
      }
    }
    if (all)
      to_raw = mapped;
    else
      std::cerr << "animz verify: note: " << file->path << " names joints that " << source
                << " lacks; joints are matched by index\n";
  }
  // The rest pose for the sub-tracks the file leaves at rest: its own, else the source's.
  std::vector<Transform> rest(n);
  for (uint32_t j = 0; j < n; ++j) rest[j] = v.has_skeleton() ? v.rest(j) : raw.skeleton.rest[to_raw[j]];

  ClipSampler sampler;
  if (const Status s = sampler.init(v, {}, rest); s != Status::Ok) throw Error(file->path + ": " + describe(s));
  std::vector<Transform> pose(n);
  const PoseSource lossy = [&](double t, Transform* out) {
    if (const Status s = sampler.sample(t, Looping::Clamp, Rounding::None, pose); s != Status::Ok)
      throw Error(file->path + ": at " + fixed(t, 4) + " s: " + describe(s));
    for (uint32_t j = 0; j < n; ++j) out[to_raw[j]] = pose[j];
    if (!base.empty() && AdditiveJob{base, std::span(out, n), 1.0f, std::span(out, n)}.run() != Status::Ok)
      throw Error(o.base.spec + ": the additive base cannot be applied to " + file->path);
  };
  const auto start = std::chrono::steady_clock::now();
  Verdict out;
  // The metric compress used: the source's skinned mesh when it has one (issue 10), else ACL's virtual vertices.
  const std::optional<SkinnedMesh> fitted = o.error.mesh_for(raw, *imported, source);
  const SkinnedMesh* mesh = fitted ? &*fitted : nullptr;
  if (n > 0)  // a clip of scalar tracks only has no joint to measure
    out.report = measure_error(raw, Metric(raw.skeleton, raw.joint_error, o.error.kind(mesh, source), mesh, source),
                               lossy, true, mesh);
  if (mesh && n > 0) out.mesh_joint = raw.skeleton.names[out.report.mesh_worst_joint];
  out.scalars = scalar_errors(raw, *file, source);
  const ErrorReport& r = out.report;
  const ErrorReport joint_metric = n == 0 || r.metric == MetricKind::Joint ? r : measure_error(raw, lossy, true);
  out.joint_metric = joint_metric.max;
  out.joint_metric_joint = n > 0 ? raw.skeleton.names[joint_metric.worst_joint] : "-";
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const double frame = r.worst_time * double(raw.sample_rate);
  out.where = r.worst_at_midpoint ? "between frames " + std::to_string(uint64_t(std::floor(frame))) + " and " +
                                        std::to_string(uint64_t(std::floor(frame)) + 1)
                                  : "at frame " + std::to_string(uint64_t(std::llround(frame)));
  out.file = file->path;
  out.clip = raw.name;
  out.joints = n;
  out.frames = raw.frame_count;
  out.sample_rate = raw.sample_rate;
  out.bound = n > 0 ? describe_bound(raw) : "no joint";
  out.additive_base = o.base.spec;
  out.worst_joint = n > 0 ? raw.skeleton.names[r.worst_joint] : "-";
  out.seconds = seconds;
  return out;
}

// The per-track lines, the time and the result: the end of every file's text.
void print_scalars(const Verdict& d) {
  for (const Verdict::Scalar& x : d.scalars)
    std::printf("  scalar track   '%s': max %.6g at t = %.4f s (precision %.6g)%s\n", x.name.c_str(), x.max, x.worst_time,
                double(x.precision), x.max <= double(x.precision) * (1.0 + 1e-6) ? "" : " BROKEN");
  std::printf("  measured in    %.3f s\n", d.seconds);
  std::printf("  result         %s\n", d.held() ? "bound held" : "BOUND BROKEN");
}

void print_text(const Verdict& d, const std::string& source) {
  const ErrorReport& r = d.report;
  std::printf("%s against %s (clip '%s': %u joints, %u frames at %g Hz; every frame and midpoint)\n", d.file.c_str(),
              source.c_str(), d.clip.c_str(), d.joints, d.frames, double(d.sample_rate));
  if (d.joints == 0) {  // a clip of scalar tracks only: no joint, so no joint figures to print
    print_scalars(d);
    return;
  }
  std::printf("  bound          %s\n", d.bound.c_str());
  if (!d.additive_base.empty())
    std::printf("  additive       over %s (the base with the clip applied, at weight 1)\n", d.additive_base.c_str());
  std::printf("  max error      %.5f mm\n", r.max * 1000.0);
  std::printf("  worst          joint '%s', t = %.4f s, %s\n", d.worst_joint.c_str(), r.worst_time, d.where.c_str());
  std::printf("  metric         %s\n", metric_name(r.metric));
  std::printf("  joint metric   %.5f mm at joint '%s' (ACL's virtual vertices)\n", d.joint_metric * 1000.0,
              d.joint_metric_joint.c_str());
  if (r.has_mesh)
    std::printf("  mesh max       %.5f mm at vertex %u (joint '%s'), t = %.4f s\n", r.mesh_max * 1000.0,
                r.mesh_worst_vertex, d.mesh_joint.c_str(), r.mesh_worst_time);
  std::printf("  p99            %.5f mm\n", r.p99 * 1000.0);
  std::printf("  within bound   %.3f%% of %llu joint-samples\n", r.pct_within,
              static_cast<unsigned long long>(r.joint_samples));
  print_scalars(d);
}

nlohmann::ordered_json scalars_json(const Verdict& d) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Verdict::Scalar& x : d.scalars)
    list.push_back({{"name", x.name}, {"max_error", x.max}, {"worst_time_s", x.worst_time}, {"precision", x.precision}});
  return list;
}

nlohmann::ordered_json to_json(const Verdict& d, bool timeline) {
  const ErrorReport& r = d.report;
  nlohmann::ordered_json out = {{"file", d.file},
          {"clip", d.clip},
          {"joints", d.joints},
          {"frames", d.frames},
          {"sample_rate_hz", d.sample_rate},
          {"bound", d.bound},
          {"additive_base", d.additive_base.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(d.additive_base)},
          {"max_error_mm", r.max * 1000.0},
          {"p99_error_mm", r.p99 * 1000.0},
          {"worst_joint", d.worst_joint},
          {"worst_time_s", r.worst_time},
          {"worst_at_midpoint", r.worst_at_midpoint},
          {"within_bound_percent", r.pct_within},
          {"joint_samples", r.joint_samples},
          {"measure_s", d.seconds},
          {"bound_held", d.held()},
          {"scalar_tracks", scalars_json(d)},
          {"metric", metric_name(r.metric)},
          {"joint_metric_max_mm", d.joint_metric * 1000.0},
          {"joint_metric_worst_joint", d.joint_metric_joint},
          {"mesh_max_mm", r.has_mesh ? r.mesh_max * 1000.0 : 0.0},
          {"mesh_worst_vertex", r.mesh_worst_vertex},
          {"mesh_worst_joint", d.mesh_joint}};
  if (timeline) {
    // Every frame and midpoint: step i is at i / (2 x rate) seconds from the clip's first frame.
    nlohmann::ordered_json steps = nlohmann::ordered_json::array();
    for (double e : r.step_max) steps.push_back(e * 1000.0);
    out["timeline"] = {{"step_s", 0.5 / double(d.sample_rate)}, {"max_error_mm", std::move(steps)}};
  }
  return out;
}

}  // namespace

int cmd_verify(std::span<const std::string> args) {
  Parser p("verify", "SOURCE FILE... [options]",
           "Imports SOURCE, the file each FILE was compressed from, and takes, of its clips (those --clip names\n"
           "or matches, if given) with FILE's joint and frame counts, the one FILE is named after\n"
           "(<stem>_<clip>.animz), else the first.\n"
           "Decodes FILE and measures the error of every joint at every frame and halfway between frames: max,\n"
           "99th percentile, the share within the bound, and where the worst error is (all in mm). Joints are\n"
           "matched by name when FILE embeds its skeleton. Exits 0 when the bound held for every FILE, 3 when it\n"
           "was broken for one, 1 when one could not be checked (that wins over 3), 2 for a wrong command line.");
  Options o;
  p.positional("SOURCE FILE...", "the source clip file, then the .animz files", &o.files, 2);
  o.error.add_to(p);
  p.option("--clip", "NAME|GLOB", "choose among these clips of SOURCE (repeatable; default: the one that fits)",
           [&o](const std::string& v) { o.clips.push_back(v); });
  p.number("--sample-rate", "HZ", "a rate in Hz", "resample a glTF SOURCE at HZ (default: FILE's rate if needed)",
           &o.import.sample_rate, Positive);
  p.number("--bvh-unit", "M", "a length in metres", "metres per BVH unit (default: guessed from the height)",
           &o.import.bvh_unit, Positive);
  p.text("--json", "OUT", "write the results as JSON to OUT ('-': stdout, instead of the text)", &o.json);
  p.flag("--timeline", "with --json: each file's largest joint error at every frame and midpoint", &o.timeline);
  p.text("--additive-base", "FILE[:CLIP[@TIME]]",
         "the base an additive FILE was made from (as compress --additive-base): measures the base with FILE applied",
         &o.additive_base);
  if (auto code = p.parse(args)) return *code;
  try {
    o.error.load_mesh();
    if (!o.additive_base.empty()) o.base = load_additive_base(o.additive_base, o.import);
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  } catch (const Error& e) {
    std::cerr << "animz verify: " << e.what() << "\n";
    return kExitFailure;
  }
  SourceCache sources(o.files[0], o.import);

  bool failed = false, broken = false;
  nlohmann::ordered_json doc;
  doc["animz_version"] = version();
  doc["command"] = "verify";
  doc["source"] = o.files[0];
  doc["files"] = nlohmann::ordered_json::array();
  for (size_t i = 1; i < o.files.size(); ++i) {
    try {
      const Verdict d = verify_one(o, sources, o.files[i]);
      if (o.json != "-") {
        if (i > 1) std::printf("\n");
        print_text(d, o.files[0]);
      }
      doc["files"].push_back(to_json(d, o.timeline));
      broken = broken || !d.held();
    } catch (const std::exception& e) {
      std::fflush(stdout);
      std::cerr << "animz verify: " << e.what() << "\n";
      doc["files"].push_back({{"file", o.files[i]}, {"error", e.what()}});
      failed = true;
    }
  }
  std::fflush(stdout);
  if (!o.json.empty()) write_output(o.json, doc.dump(2) + "\n");
  return failed ? kExitFailure : broken ? kExitBoundBroken : kExitOk;
}

}  // namespace animz::cli
