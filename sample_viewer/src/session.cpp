#include "session.h"

#include <animz/compression/error.h>

#include "skinning.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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
}

const std::vector<glm::vec3>& Session::points() {
  PerClip& c = clips_[clip_];
  if (c.points.empty()) {
    c.points = clip_points(clip(), mesh());
    for (const glm::vec3& p : c.points) c.bounds.add(p);
  }
  return c.points;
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
  t = std::clamp(t, 0.0, double(c.duration()));
  out.raw_local.resize(n);
  out.lossy_local.resize(n);
  out.joint_error.assign(n, 0.0);
  PoseSource* lossy_source = lossy();
  out.has_lossy = lossy_source != nullptr;

  const auto start = std::chrono::steady_clock::now();
  (lossy_source ? *lossy_source : raw()).sample(t, out.lossy_local.data());
  const auto stop = std::chrono::steady_clock::now();
  if (lossy_source)
    raw().sample(t, out.raw_local.data());
  else
    out.raw_local = out.lossy_local;

  skinning_palette(c.skeleton, mesh(), out.raw_local.data(), out.raw_object, out.raw_palette);
  skinning_palette(c.skeleton, mesh(), out.lossy_local.data(), out.lossy_object, out.lossy_palette);

  FrameFigures& f = out.figures;
  f = {};
  f.time = t;
  f.decode_us = std::chrono::duration<double, std::micro>(stop - start).count();
  if (lossy_source) {
    pose_error(c.skeleton, c.joint_error, out.raw_local.data(), out.lossy_local.data(), out.joint_error.data());
    const auto worst = std::max_element(out.joint_error.begin(), out.joint_error.end());
    f.max_joint_error = *worst;
    f.worst_joint = uint32_t(worst - out.joint_error.begin());
    f.max_vertex_error = mesh_error(mesh(), c.skeleton, out.raw_local.data(), out.lossy_local.data());
  }
}

const std::vector<float>& Session::error_strip() {
  PerClip& pc = clips_[clip_];
  if (pc.strip_valid) return pc.strip;
  pc.strip.clear();
  pc.strip_valid = true;
  if (!pc.lossy) return pc.strip;
  const Clip& c = clip();
  const uint32_t n = c.joint_count();
  scratch_lossy_.resize(n);
  std::vector<double> errors(n);
  pc.strip.resize(c.frame_count);
  for (uint32_t f = 0; f < c.frame_count; ++f) {
    pc.lossy->analysis().sample(double(f) / c.sample_rate, scratch_lossy_.data());
    pose_error(c.skeleton, c.joint_error, &c.at(f, 0), scratch_lossy_.data(), errors.data());
    pc.strip[f] = float(*std::max_element(errors.begin(), errors.end()));
  }
  return pc.strip;
}

}  // namespace animz::view
