// animz verify: measures a compressed file against the clip it was made from, with the project's error metric
// at every frame and halfway between frames, as a player would interpolate them.
#include <animz/compression/error.h>
#include <animz/compression/import.h>
#include <animz/runtime/clip_sampler.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "cli.h"
#include "export.h"

namespace animz::cli {

namespace {

// Not a usage error: verify's own "the check failed" status, distinct from 1 (could not check).
constexpr int kExitBoundBroken = 2;

bool matches(const Clip& c, const ClipView& v) {
  return c.joint_count() == v.joint_count() && c.frame_count == v.frame_count();
}

// Index of the clip of `imported` that fits the file, or -1: the one named `wanted`; else, of the clips with
// the file's joint and frame counts, the one `animz compress` would have named this file after (glTF clips
// of one character often share their frame counts), else the first.
int pick(const Import& imported, const ClipView& v, const std::string& wanted, const std::string& source,
         const std::string& file) {
  int first = -1;
  for (size_t i = 0; i < imported.clips.size(); ++i) {
    const Clip& c = imported.clips[i];
    if (!wanted.empty()) {
      if (c.name == wanted) return int(i);
      continue;
    }
    if (!matches(c, v)) continue;
    if (file_stem(file) == sanitize(file_stem(source) + "_" + c.name)) return int(i);
    if (first < 0) first = int(i);
  }
  return first;
}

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
  s += same_shell ? " at a " + fixed(shell * 100.0, 2) + " cm shell" : " at per-joint shell distances";
  if (high) s += " (" + std::to_string(high) + " high-accuracy joint(s) at 1 m)";
  return s;
}

}  // namespace

int cmd_verify(std::span<const std::string> args) {
  Parser p("verify", "SOURCE FILE [options]",
           "Imports SOURCE, the file FILE was compressed from, and takes its clip --clip NAME, or else the one\n"
           "with FILE's joint and frame counts (preferring the clip FILE is named after, <stem>_<clip>.animz).\n"
           "Decodes FILE and measures the error of every joint at every frame and halfway between frames: max,\n"
           "99th percentile, the share within the bound, and where the worst error is. Joints are matched by\n"
           "name when FILE embeds its skeleton. Exits 0 when the bound held everywhere, 2 when it was broken,\n"
           "1 on an error.");
  std::vector<std::string> files;
  std::string clip_name;
  ErrorOptions error;
  ImportOptions options;
  p.positional("SOURCE FILE", "the source clip file and the .animz file", &files, 2);
  error.add_to(p);
  p.text("--clip", "NAME", "the clip of a multi-clip glTF SOURCE (default: the first that fits)", &clip_name);
  p.number("--sample-rate", "HZ", "a rate in Hz", "resample a glTF SOURCE at HZ (default: FILE's rate if needed)",
           &options.sample_rate, Positive);
  p.number("--bvh-unit", "M", "a length in metres", "metres per BVH unit (default: guessed from the height)",
           &options.bvh_unit, Positive);
  if (auto code = p.parse(args)) return *code;
  if (files.size() != 2)
    return usage_error("verify", "expected SOURCE and FILE, got " + std::to_string(files.size()) + " arguments");
  const std::string& source = files[0];

  const std::unique_ptr<AnimzFile> file = open_animz(files[1]);
  const ClipView& v = file->view;

  auto load = [&](const ImportOptions& o) {
    try {
      return import_file(source, o);
    } catch (const Error& e) {
      throw Error(naming(source, e.what()));
    }
  };
  Import imported = load(options);
  int index = pick(imported, v, clip_name, source, file->path);
  // A glTF clip compressed at another rate than its own imports with other frame counts: try FILE's rate.
  if ((index < 0 || !matches(imported.clips[size_t(index)], v)) && options.sample_rate == 0.0f &&
      (ends_with_ci(source, ".gltf") || ends_with_ci(source, ".glb"))) {
    ImportOptions again = options;
    again.sample_rate = v.sample_rate();
    imported = load(again);
    index = pick(imported, v, clip_name, source, file->path);
  }
  if (index < 0) {
    if (!clip_name.empty()) throw Error(source + ": no clip named '" + clip_name + "'");
    throw Error(source + ": no clip has the " + std::to_string(v.joint_count()) + " joints and " +
                std::to_string(v.frame_count()) + " frames of " + file->path);
  }
  Clip& raw = imported.clips[size_t(index)];
  if (!matches(raw, v))
    throw Error(source + ": clip '" + raw.name + "' has " + std::to_string(raw.joint_count()) + " joints and " +
                std::to_string(raw.frame_count) + " frames, " + file->path + " has " + std::to_string(v.joint_count()) +
                " and " + std::to_string(v.frame_count()));
  error.apply(raw);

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
  };
  const auto start = std::chrono::steady_clock::now();
  const ErrorReport r = measure_error(raw, lossy, true);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const double frame = r.worst_time * double(raw.sample_rate);
  const std::string where = r.worst_at_midpoint ? "between frames " + std::to_string(uint64_t(std::floor(frame))) +
                                                      " and " + std::to_string(uint64_t(std::floor(frame)) + 1)
                                                : "at frame " + std::to_string(uint64_t(std::llround(frame)));
  std::printf("%s against %s (clip '%s': %u joints, %u frames at %g Hz; every frame and midpoint)\n",
              file->path.c_str(), source.c_str(), raw.name.c_str(), n, raw.frame_count, double(raw.sample_rate));
  std::printf("  bound          %s\n", describe_bound(raw).c_str());
  std::printf("  max error      %.6f cm  (%.5f mm)\n", r.max * 100.0, r.max * 1000.0);
  std::printf("  worst          joint '%s', t = %.4f s, %s\n", raw.skeleton.names[r.worst_joint].c_str(), r.worst_time,
              where.c_str());
  std::printf("  p99            %.6f cm  (%.5f mm)\n", r.p99 * 100.0, r.p99 * 1000.0);
  std::printf("  within bound   %.3f%% of %llu joint-samples\n", r.pct_within,
              static_cast<unsigned long long>(r.joint_samples));
  std::printf("  measured in    %.3f s\n", seconds);
  std::printf("  result         %s\n", r.bound_held ? "bound held" : "BOUND BROKEN");
  return r.bound_held ? kExitOk : kExitBoundBroken;
}

}  // namespace animz::cli
