// animz-view: the state shared by the window and the headless renderer: the scene, the selected clip, its raw
// and lossy pose sources, and what one frame evaluates to (poses, palettes, error figures). No GL here.
#pragma once

#include "pose_source.h"
#include "scene.h"

#include <glm/glm.hpp>

#include <memory>
#include <vector>

namespace animz::view {

// One frame's error figures (metres), as the panel shows them and the headless JSON writes them.
struct FrameFigures {
  double time = 0.0;
  double max_joint_error = 0.0;
  uint32_t worst_joint = 0;
  double max_vertex_error = 0.0;
  double decode_us = 0.0;  // one sample() call of the lossy source (the raw one when there is none)
};

// Everything the renderer needs for one frame. With no lossy source the lossy pose is the raw one.
struct FrameState {
  bool has_lossy = false;
  std::vector<Transform> raw_local, lossy_local, raw_object, lossy_object;
  std::vector<glm::mat4> raw_palette, lossy_palette;
  std::vector<double> joint_error;  // per joint, metres
  FrameFigures figures;
};

// Time control: speed may be negative (plays backward); with loop off playback stops at either end.
struct Playback {
  double time = 0.0;
  float speed = 1.0f;
  bool playing = true;
  bool loop = true;

  void advance(double seconds, double duration);
};

class Session {
 public:
  explicit Session(Scene scene);

  const Scene& scene() const { return scene_; }
  size_t clip_index() const { return clip_; }
  void select_clip(size_t index);
  const Clip& clip() const { return scene_.clips[clip_]; }
  const SkinnedMesh& mesh() const { return scene_.mesh(clip_); }
  // The file's own skinned mesh for the clip, which the compressor's mesh metric bounds; null for a generated body.
  const SkinnedMesh* skinned_mesh() const {
    return scene_.mesh_generated[scene_.mesh_of_clip[clip_]] ? nullptr : &scene_.mesh(clip_);
  }
  // Skinned points over the whole clip (clip_points) and their bounds, computed once per clip.
  const std::vector<glm::vec3>& points();
  const Bounds& bounds();

  PoseSource& raw() { return *clips_[clip_].raw; }
  PoseSource* lossy() { return clips_[clip_].lossy.get(); }
  // Replaces the lossy source of a clip (null removes it) and drops its cached error strip.
  void set_lossy(size_t clip, std::unique_ptr<PoseSource> source);

  // Poses, palettes and error figures at t seconds (clamped to the clip). Cost: O(joints + vertices).
  void evaluate(double t, FrameState& out);

  // Largest joint error at every frame of the current clip, metres, computed on first use after the lossy
  // source changes; empty with no lossy source. Cost on first use: O(frames x joints).
  const std::vector<float>& error_strip();

 private:
  struct PerClip {
    std::unique_ptr<PoseSource> raw, lossy;
    std::vector<float> strip;
    bool strip_valid = false;
    std::vector<glm::vec3> points;
    Bounds bounds;
  };
  Scene scene_;
  std::vector<PerClip> clips_;
  size_t clip_ = 0;
  std::vector<Transform> scratch_lossy_;
};

}  // namespace animz::view
