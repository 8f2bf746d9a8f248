#include "session.h"

#include <animz/compression/error.h>
#include <animz/runtime/additive.h>

#include "math.h"
#include "skinning.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <stdexcept>

namespace animz::view {

using namespace animz::offline;

void Playback::advance(double seconds, double duration) {
  if (!playing) return;
  time += seconds * speed;
  if (duration <= 0.0) {
    time = 0.0;
    return;
  }
  if (loop) {
    time = std::fmod(time, duration);
    if (time < 0.0) time += duration;
  } else if (time < 0.0 || time > duration) {
    time = std::clamp(time, 0.0, duration);
    playing = false;
  }
}

Session::Session(Scene scene) : scene_(std::move(scene)), clips_(scene_.clips.size()) {
  for (size_t c = 0; c < clips_.size(); ++c) clips_[c].raw = std::make_unique<RawPoseSource>(scene_.clips[c]);
}

void Session::select_clip(size_t index) {
  if (index >= clips_.size()) throw std::out_of_range("clip index " + std::to_string(index));
  clip_ = index;
  // Each morph target's weight: the clip's 1-component scalar track of its name.
  morph_value_.assign(scene_.morph_targets.size(), -1);
  if (!morphing()) return;
  for (size_t t = 0; t < scene_.morph_targets.size(); ++t) {
    int at = 0;
    for (const ScalarTrack& track : clip().scalars) {
      if (track.name == scene_.morph_targets[t].track && track.components == 1) morph_value_[t] = at;
      at += int(track.components);
    }
  }
}

const std::vector<glm::vec3>& Session::points() {
  PerClip& c = clips_[clip_];
  if (c.points.empty()) {
    c.points = clip_points(clip(), mesh());
    // The morph mesh at each target's full weight, where the weights can take it (0 to 1 in glTF's files).
    if (morphing())
      for (const MorphTarget& t : scene_.morph_targets)
        for (size_t v = 0; v < t.position_deltas.size(); ++v)
          c.points.push_back(to_glm(mesh().positions[v]) + to_glm(t.position_deltas[v]));
    for (const glm::vec3& p : c.points) c.bounds.add(p);
  }
  return c.points;
}

void Session::set_layer(std::unique_ptr<AdditiveLayer> layer) {
  layer_ = std::move(layer);
  for (PerClip& c : clips_) c.strip_valid = false;
}

bool Session::layer_applies() const {
  return layer_ && layer_->clip.skeleton.names == clip().skeleton.names &&
         layer_->clip.skeleton.parents == clip().skeleton.parents;
}

double Session::duration() const {
  const double own = clip().duration();
  return layer_applies() ? std::max(own, double(layer_->clip.duration())) : own;
}

void Session::set_layer_weight(float weight) {
  if (!layer_) return;
  const float w = std::clamp(weight, 0.0f, 1.0f);
  if (w == layer_->weight) return;
  layer_->weight = w;
  for (PerClip& c : clips_) c.strip_valid = false;
}

void Session::apply_layer(double t, PoseSource& additive, Transform* pose) {
  const uint32_t n = clip().joint_count();
  scratch_additive_.resize(n);
  additive.sample(t, scratch_additive_.data());  // clamped to the layer's own length
  const std::span<Transform> out(pose, n);
  const AdditiveJob job{out, scratch_additive_, layer_->weight, out};
  if (const Status s = job.run(); s != Status::Ok) throw Error("additive layer: " + std::string(describe(s)));
}

void Session::morph(const std::vector<float>& scalars, std::vector<glm::vec3>& positions,
                    std::vector<glm::vec3>& normals) const {
  const SkinnedMesh& m = mesh();
  positions.resize(m.positions.size());
  normals.resize(m.positions.size());
  for (size_t v = 0; v < m.positions.size(); ++v) {
    positions[v] = to_glm(m.positions[v]);
    normals[v] = v < m.normals.size() ? to_glm(m.normals[v]) : glm::vec3(0, 1, 0);
  }
  // glTF morphing: position += sum of weight * delta (and likewise the normal, normalised after).
  for (size_t t = 0; t < scene_.morph_targets.size(); ++t) {
    if (morph_value_[t] < 0) continue;
    const float w = scalars[size_t(morph_value_[t])];
    const MorphTarget& target = scene_.morph_targets[t];
    for (size_t v = 0; v < positions.size(); ++v) {
      positions[v] += w * to_glm(target.position_deltas[v]);
      if (!target.normal_deltas.empty()) normals[v] += w * to_glm(target.normal_deltas[v]);
    }
  }
  for (glm::vec3& n : normals) n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0, 1, 0);
}

void Session::drawn_positions(const FrameState& frame, bool lossy, std::vector<glm::vec3>& out) const {
  if (frame.morphed) {
    out = lossy ? frame.lossy_positions : frame.raw_positions;
    return;
  }
  skin_positions(mesh(), lossy ? frame.lossy_palette : frame.raw_palette, out);
}

const Bounds& Session::bounds() {
  points();
  return clips_[clip_].bounds;
}

void Session::set_lossy(size_t clip, std::unique_ptr<PoseSource> source) {
  clips_.at(clip).lossy = std::move(source);
  clips_[clip].strip_valid = false;
}

void Session::evaluate(double t, FrameState& out) {
  const Clip& c = clip();
  const uint32_t n = c.joint_count();
  t = std::clamp(t, 0.0, duration());
  out.raw_local.resize(n);
  out.lossy_local.resize(n);
  out.joint_error.assign(n, 0.0);
  const uint32_t values = scalar_value_count(c);
  out.raw_scalars.resize(values);
  out.lossy_scalars.resize(values);
  out.scalar_error.assign(c.scalars.size(), 0.0);
  PoseSource* lossy_source = lossy();
  const bool layered = layer_applies();
  out.has_lossy = lossy_source != nullptr || layered;

  // The clip at its own time (held at its end while a longer layer plays on, as the clip alone would be drawn).
  const double own = std::min(t, double(c.duration()));
  const auto start = std::chrono::steady_clock::now();
  (lossy_source ? *lossy_source : raw()).sample(own, out.lossy_local.data());
  if (layered) apply_layer(t, *layer_->lossy, out.lossy_local.data());
  const auto stop = std::chrono::steady_clock::now();
  (lossy_source ? *lossy_source : raw()).sample_scalars(own, out.lossy_scalars.data());
  if (lossy_source || layered) raw().sample(own, out.raw_local.data());
  else out.raw_local = out.lossy_local;
  if (lossy_source) raw().sample_scalars(own, out.raw_scalars.data());
  else out.raw_scalars = out.lossy_scalars;
  if (layered) apply_layer(t, *layer_->raw, out.raw_local.data());

  skinning_palette(c.skeleton, mesh(), out.raw_local.data(), out.raw_object, out.raw_palette);
  skinning_palette(c.skeleton, mesh(), out.lossy_local.data(), out.lossy_object, out.lossy_palette);
  out.morphed = morphing();
  if (out.morphed) {
    morph(out.raw_scalars, out.raw_positions, out.raw_normals);
    morph(out.lossy_scalars, out.lossy_positions, out.lossy_normals);
  }

  FrameFigures& f = out.figures;
  f = {};
  f.time = t;
  f.decode_us = std::chrono::duration<double, std::micro>(stop - start).count();
  if (!out.has_lossy) return;
  if (n > 0) {
    pose_error(c.skeleton, c.joint_error, out.raw_local.data(), out.lossy_local.data(), out.joint_error.data());
    const auto worst = std::max_element(out.joint_error.begin(), out.joint_error.end());
    f.max_joint_error = *worst;
    f.worst_joint = uint32_t(worst - out.joint_error.begin());
  }
  if (out.morphed) {
    for (size_t v = 0; v < out.raw_positions.size(); ++v)
      f.max_vertex_error = std::max(f.max_vertex_error, double(glm::distance(out.raw_positions[v], out.lossy_positions[v])));
  } else if (n > 0) {
    f.max_vertex_error = mesh_error(mesh(), c.skeleton, out.raw_local.data(), out.lossy_local.data());
  }
  uint32_t at = 0;
  for (size_t k = 0; k < c.scalars.size(); ++k)
    for (uint32_t comp = 0; comp < c.scalars[k].components; ++comp, ++at) {
      const double e = std::fabs(double(out.lossy_scalars[at]) - double(out.raw_scalars[at]));
      out.scalar_error[k] = std::max(out.scalar_error[k], e);
      if (e > f.max_scalar_error) f.max_scalar_error = e, f.worst_scalar = uint32_t(k);
    }
}

const std::vector<float>& Session::error_strip() {
  PerClip& pc = clips_[clip_];
  if (pc.strip_valid) return pc.strip;
  pc.strip.clear();
  pc.decoded.clear();
  pc.scalar_error.clear();
  pc.strip_valid = true;
  const bool layered = layer_applies();
  if (!pc.lossy && !layered) return pc.strip;
  const Clip& c = clip();
  const uint32_t n = c.joint_count();
  scratch_lossy_.resize(n);
  scratch_raw_.resize(n);
  std::vector<double> errors(n);
  const uint32_t frames = frame_count();  // the timeline's: past the clip's end it holds its last frame
  pc.strip.resize(frames);
  PoseSource& lossy_poses = pc.lossy ? pc.lossy->analysis() : *pc.raw;
  for (uint32_t f = 0; f < frames; ++f) {
    const double t = double(f) / c.sample_rate;
    if (n == 0) break;
    lossy_poses.sample(std::min(t, double(c.duration())), scratch_lossy_.data());
    const Transform* raw_pose = &c.at(std::min(f, c.frame_count - 1), 0);
    if (layered) {
      apply_layer(t, *layer_->lossy, scratch_lossy_.data());
      std::copy_n(raw_pose, n, scratch_raw_.data());
      apply_layer(t, *layer_->raw, scratch_raw_.data());
      raw_pose = scratch_raw_.data();
    }
    pose_error(c.skeleton, c.joint_error, raw_pose, scratch_lossy_.data(), errors.data());
    pc.strip[f] = float(*std::max_element(errors.begin(), errors.end()));
  }
  if (n == 0) pc.strip.assign(frames, 0.0f);
  // Scalar tracks: decoded at every frame, and each track's largest error against the raw frames.
  const uint32_t values = scalar_value_count(c);
  if (values > 0 && pc.lossy) {
    pc.decoded.resize(size_t(c.frame_count) * values);
    pc.scalar_error.assign(c.scalars.size(), 0.0);
    for (uint32_t f = 0; f < c.frame_count; ++f) {
      float* decoded = &pc.decoded[size_t(f) * values];
      pc.lossy->analysis().sample_scalars(double(f) / c.sample_rate, decoded);
      uint32_t at = 0;
      for (size_t k = 0; k < c.scalars.size(); ++k)
        for (uint32_t comp = 0; comp < c.scalars[k].components; ++comp, ++at)
          pc.scalar_error[k] = std::max(pc.scalar_error[k],
                                        std::fabs(double(decoded[at]) - double(c.scalars[k].values[size_t(f) * c.scalars[k].components + comp])));
    }
  }
  return pc.strip;
}

const std::vector<float>& Session::decoded_scalars() {
  error_strip();
  return clips_[clip_].decoded;
}

const std::vector<double>& Session::scalar_clip_error() {
  error_strip();
  return clips_[clip_].scalar_error;
}

}  // namespace animz::view
