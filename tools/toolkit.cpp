#include "toolkit.h"

#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string_view>

namespace animz::cli {

std::unique_ptr<AnimzFile> open_animz(const std::string& path) {
  auto file = std::make_unique<AnimzFile>();
  file->path = path;
  // Header first, then exactly the bytes it gives: the tools read blocks from them, so all must be here.
  file->bytes = read_animz_file(path);
  if (const Status s = ClipView::open(file->bytes, file->view); s != Status::Ok) throw Error(path + ": " + describe(s));
  return file;
}

Skeleton embedded_skeleton(const ClipView& view) {
  Skeleton s;
  for (uint32_t j = 0; j < view.joint_count(); ++j) {
    s.names.emplace_back(view.joint_name(j));
    s.parents.push_back(view.parent(j));
    s.rest.push_back(view.rest(j));
  }
  return s;
}

Clip decode_clip(const AnimzFile& file, const Skeleton& skeleton) {
  const ClipView& view = file.view;
  if (skeleton.joint_count() != view.joint_count())
    throw Error(file.path + ": the skeleton has " + std::to_string(skeleton.joint_count()) + " joints, the clip " +
                std::to_string(view.joint_count()));
  ClipSampler sampler;
  if (const Status s = sampler.init(view, {}, skeleton.rest); s != Status::Ok)
    throw Error(file.path + ": " + describe(s));
  Clip clip;
  // Format v2 files know their clip's name, source and start time; older ones are named after the file.
  clip.name = view.clip_name().empty() ? file_stem(file.path) : std::string(view.clip_name());
  clip.source = std::string(view.source_name());
  clip.start_time = view.start_time();
  clip.skeleton = skeleton;
  clip.sample_rate = view.sample_rate();
  clip.frame_count = view.frame_count();
  clip.samples.resize(size_t(clip.frame_count) * view.joint_count());
  clip.joint_error.assign(view.joint_count(), JointError{});
  for (uint32_t f = 0; f < clip.frame_count; ++f) {
    // Nearest rounding lands exactly on frame f: no blend with a neighbour from float time error.
    const std::span<Transform> pose(clip.samples.data() + size_t(f) * view.joint_count(), view.joint_count());
    if (const Status s = sampler.sample(double(f) / view.sample_rate(), Looping::Clamp, Rounding::Nearest, pose);
        s != Status::Ok)
      throw Error(file.path + ": frame " + std::to_string(f) + ": " + describe(s));
  }
  ScalarTracks tracks;
  if (const Status s = tracks.init(view); s != Status::Ok) throw Error(file.path + ": scalar tracks: " + describe(s));
  for (uint32_t i = 0; i < tracks.track_count(); ++i) {
    const ScalarTrackInfo& t = tracks.track(i);
    clip.scalars.push_back({std::string(t.name), t.components, t.precision, {}});
    clip.scalars.back().values.reserve(size_t(clip.frame_count) * t.components);
  }
  std::vector<float> values(tracks.value_count());
  for (uint32_t f = 0; f < clip.frame_count && !values.empty(); ++f) {
    if (const Status s = tracks.sample(double(f) / view.sample_rate(), Looping::Clamp, Rounding::Nearest, values);
        s != Status::Ok)
      throw Error(file.path + ": scalar tracks at frame " + std::to_string(f) + ": " + describe(s));
    for (uint32_t i = 0; i < tracks.track_count(); ++i) {
      const ScalarTrackInfo& t = tracks.track(i);
      clip.scalars[i].values.insert(clip.scalars[i].values.end(), values.begin() + t.first,
                                    values.begin() + t.first + t.components);
    }
  }
  return clip;
}

Skeleton skeleton_from_source(const std::string& source, uint32_t joint_count) {
  Import imported;
  try {
    imported = import_file(source);
  } catch (const Error& e) {
    throw Error(naming(source, e.what()));
  }
  for (const Clip& c : imported.clips)
    if (c.joint_count() == joint_count) return c.skeleton;
  throw Error(source + ": no clip with " + std::to_string(joint_count) + " joints to take the skeleton from");
}

bool clip_fits(const Clip& c, const ClipView& v) {
  return c.joint_count() == v.joint_count() && c.frame_count == v.frame_count();
}

int pick_clip(const Import& imported, const ClipView& v, const std::vector<std::string>& wanted,
              const std::string& source, const std::string& file) {
  int first = -1, first_selected = -1, named = -1;
  const std::string stem = file_stem(file);
  for (size_t i = 0; i < imported.clips.size(); ++i) {
    const Clip& c = imported.clips[i];
    if (!clip_selected(c.name, wanted)) continue;
    if (first_selected < 0) first_selected = int(i);
    if (!clip_fits(c, v)) continue;
    // A format v2 file names its clip: that one, whatever the file is called now.
    if (!v.clip_name().empty() && c.name == v.clip_name()) return int(i);
    if (named < 0 && (stem == sanitize(file_stem(source) + "_" + c.name) || stem == sanitize(c.name))) named = int(i);
    if (first < 0) first = int(i);
  }
  if (named >= 0) return named;
  return first >= 0 || wanted.empty() ? first : first_selected;
}

void ErrorOptions::add_to(Parser& p) {
  p.number("--threshold", "MM", "a length in mm", "error bound in millimetres (default 0.1)", &threshold_mm, Positive);
  p.number("--shell", "MM", "a length in mm",
           "shell distance in mm, high-accuracy joints aside (default 30, or the sjson's vertex_distance)", &shell_mm,
           Positive);
  p.list("--high-accuracy", "NAMES", "comma-separated joints held to a 1 m shell (props, cameras)", &high_accuracy);
  p.choice("--metric", "auto|mesh|vertex|joint",
           "error metric (default auto: mesh when a skinned mesh is known, else joint; vertex: --shell in object metres)",
           {"auto", "mesh", "vertex", "joint"}, &metric);
  p.text("--mesh", "FILE", "a glTF/GLB whose skinned mesh the metric bounds (joints matched by name; for BVH, sjson)",
         &mesh_path);
}

void ErrorOptions::load_mesh() {
  if (mesh_path.empty() || mesh_file) return;
  try {
    mesh_file = import_file(mesh_path);
  } catch (const Error& e) {
    throw Error(naming(mesh_path, e.what()));
  }
  if (!mesh_file->mesh) throw Error(mesh_path + ": --mesh: the file has no skinned mesh");
}

std::optional<SkinnedMesh> ErrorOptions::mesh_for(const Clip& clip, const Import& source,
                                                  const std::string& source_path) const {
  if (!mesh_path.empty()) {
    if (!mesh_file) throw Error(mesh_path + ": --mesh: not loaded");
    return fit_mesh(*mesh_file->mesh, mesh_file->mesh_skeleton, clip.skeleton, mesh_path);
  }
  if (source.mesh && source.mesh->inverse_bind.size() == clip.joint_count())
    return fit_mesh(*source.mesh, source.mesh_skeleton.joint_count() ? source.mesh_skeleton : clip.skeleton,
                    clip.skeleton, source_path);
  return std::nullopt;
}

MetricKind ErrorOptions::kind(bool have_mesh, const std::string& source_path) const {
  if (metric == "mesh" && !have_mesh)
    throw Error(source_path + ": --metric mesh: no skinned mesh (give one with --mesh FILE)");
  return metric == "mesh"     ? MetricKind::Mesh
         : metric == "vertex" ? MetricKind::Vertex
         : metric == "joint"  ? MetricKind::Joint
         : have_mesh          ? MetricKind::Mesh
                              : MetricKind::Joint;
}

void ErrorOptions::apply(Clip& clip) const {
  std::vector<bool> high(clip.joint_count(), false);
  for (const std::string& name : high_accuracy) {
    const int32_t j = clip.skeleton.find(name);
    if (j < 0) throw Error("high-accuracy joint '" + name + "' is not in the skeleton of clip '" + clip.name + "'");
    high[size_t(j)] = true;
  }
  clip.joint_error.resize(clip.joint_count());
  for (uint32_t j = 0; j < clip.joint_count(); ++j) {
    JointError& e = clip.joint_error[j];
    if (threshold_mm > 0.0f) e.threshold = threshold_mm * 0.001f;
    if (high[j])
      e.shell_distance = kHighAccuracyShellDistance;
    else if (shell_mm > 0.0f)
      e.shell_distance = shell_mm * 0.001f;
  }
}

// Splits FILE[:CLIP[@TIME]] (also FILE@TIME): a path that exists is a FILE whatever it holds. Throws UsageError
// for a TIME that is not a number.
namespace {

void split_base(const std::string& spec, std::string& file, std::string& clip, std::optional<double>& time) {
  std::string s = spec;
  const size_t at = s.rfind('@'), colon = s.rfind(':');
  if (!std::filesystem::exists(s) && at != std::string::npos && (colon == std::string::npos || at > colon)) {
    const std::string t = s.substr(at + 1);
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(v))
      throw UsageError("--additive-base " + spec + ": '" + t + "' after '@' is not a time in seconds");
    time = v;
    s.resize(at);
  }
  file = s;
  if (const size_t c = s.rfind(':'); !std::filesystem::exists(s) && c != std::string::npos) file = s.substr(0, c), clip = s.substr(c + 1);
}

}  // namespace

AdditiveBase load_additive_base(const std::string& spec, const ImportOptions& options) {
  AdditiveBase base;
  base.spec = spec;
  std::string file, name;
  std::optional<double> time;
  split_base(spec, file, name, time);
  const Import imported = import_file(file, options);
  std::string names;
  for (const Clip& c : imported.clips) names += (names.empty() ? "" : ", ") + c.name;
  const Clip* clip = nullptr;
  for (const Clip& c : imported.clips)
    if (name.empty() ? imported.clips.size() == 1 : c.name == name) clip = &c;
  if (!clip && name.empty())
    throw Error(spec + ": the file has " + std::to_string(imported.clips.size()) + " clips (" + names +
                "): name one as FILE:CLIP");
  if (!clip) throw Error(spec + ": no clip named '" + name + "' (the file has " + names + ")");
  const double t = time.value_or(0.0);
  if (t < 0.0 || t > double(clip->duration()) + 0.5 / double(clip->sample_rate))
    throw Error(spec + ": " + fixed(t, 4) + " s is outside the clip '" + clip->name + "' (0 to " +
                fixed(clip->duration(), 4) + " s)");
  base.skeleton = clip->skeleton;
  base.pose = base_pose(*clip, t, spec);
  return base;
}

int usage_error(const std::string& command, const std::string& message) {
  return Parser(command, "", "").usage_error(message);
}

std::string naming(const std::string& path, const std::string& message) {
  return message.find(path) != std::string::npos ? message : path + ": " + message;
}

void write_output(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text << std::flush;
    if (!std::cout) throw Error("standard output: write failed");
    return;
  }
  std::vector<std::byte> bytes(text.size());
  std::memcpy(bytes.data(), text.data(), text.size());
  write_file_atomic(path, bytes);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string grouped(uint64_t v) {
  std::string digits = std::to_string(v), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
    out.push_back(digits[i]);
  }
  return out;
}

Table::Table(std::vector<std::string> headers) {
  for (std::string& h : headers) {
    const bool left = !h.empty() && h[0] == '<';
    left_.push_back(left);
    headers_.push_back(left ? h.substr(1) : std::move(h));
  }
}

void Table::add(std::vector<std::string> row) {
  row.resize(headers_.size());
  rows_.push_back(std::move(row));
}

void Table::rule() { rows_.emplace_back(); }

void Table::print(std::ostream& out) const {
  std::vector<size_t> w(headers_.size());
  for (size_t c = 0; c < headers_.size(); ++c) w[c] = headers_[c].size();
  for (const auto& r : rows_)
    for (size_t c = 0; c < r.size(); ++c) w[c] = std::max(w[c], r[c].size());
  auto line = [&](const std::vector<std::string>& r) {
    std::string s;
    for (size_t c = 0; c < headers_.size(); ++c) {
      const std::string pad(w[c] - r[c].size(), ' ');
      s += left_[c] ? r[c] + pad : pad + r[c];
      if (c + 1 < headers_.size()) s += "  ";
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    out << s << "\n";
  };
  std::vector<std::string> dashes(headers_.size());
  for (size_t c = 0; c < headers_.size(); ++c) dashes[c] = std::string(w[c], '-');
  line(headers_);
  line(dashes);
  for (const auto& r : rows_) line(r.empty() ? dashes : r);
}

}  // namespace animz::cli
