// animz-view: the state shared by the window and the headless renderer: the scene, the selected clip, its raw
// and lossy pose sources, and what one frame evaluates to (poses, palettes, error figures). No GL here.
#pragma once

#include "pose_source.h"
#include "scene.h"

#include <animz/compression/compress.h>

#include <glm/glm.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace animz::view {

// Joint j's name, or "" for a clip with no joint j (a clip of scalar tracks only has none).
inline std::string joint_name(const Clip& clip, uint32_t j) { return j < clip.joint_count() ? clip.skeleton.names[j] : ""; }

// One frame's error figures (metres), as the panel shows them and the headless JSON writes them.
struct FrameFigures {
  double time = 0.0;
  double max_joint_error = 0.0;
  uint32_t worst_joint = 0;
  double max_vertex_error = 0.0;
  double max_scalar_error = 0.0;  // largest |decoded - raw| of any scalar track component, in its own units
  uint32_t worst_scalar = 0;      // the track (Clip::scalars index)
  double decode_us = 0.0;  // one sample() call of the lossy source (the raw one when there is none), with
                           // the additive layer's sample and AdditiveJob when there is one
};

// An additive layer over the clip: another clip of the file made additive (make_additive) relative to a base
// pose, played raw over the raw clip and compressed over the lossy one, with a weight (AdditiveJob).
struct AdditiveLayer {
  std::string clip_name;      // the clip it was made from
  std::string base_spec;      // "Idle@0": the clip and time of its base pose
  Clip clip;                  // the additive clip (Clip::additive)
  std::vector<Transform> base;  // the base pose it is relative to
  std::unique_ptr<PoseSource> raw, lossy;  // raw: the additive clip as made; lossy: its .animz, decoded
  std::string file;           // the .animz it was read from; empty: compressed in-process
  CompressStats stats;        // of its compression in-process
  float threshold = 0.0f;     // metres; 0 for a file
  float weight = 1.0f;        // 0 to 1
};

// Everything the renderer needs for one frame. With no lossy source the lossy pose is the raw one.
struct FrameState {
  bool has_lossy = false;
  std::vector<Transform> raw_local, lossy_local, raw_object, lossy_object;
  std::vector<glm::mat4> raw_palette, lossy_palette;
  std::vector<double> joint_error;  // per joint, metres
  // The clip's scalar tracks (Clip::scalars, components in order): raw and decoded; the error per track.
  std::vector<float> raw_scalars, lossy_scalars;
  std::vector<double> scalar_error;
  // With the morph mesh: its vertices at the raw and decoded weights, before the (identity) palette.
  bool morphed = false;
  std::vector<glm::vec3> raw_positions, raw_normals, lossy_positions, lossy_normals;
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
  // The file's own skinned mesh for clip c (default: the current one), which the compressor's mesh metric
  // bounds; null for a generated body or the morph mesh.
  const SkinnedMesh* skinned_mesh(size_t c = SIZE_MAX) const {
    if (c == SIZE_MAX) c = clip_;
    const size_t m = scene_.mesh_of_clip[c];
    return scene_.mesh_generated[m] || m == scene_.morph_mesh ? nullptr : &scene_.meshes[m];
  }
  // The current clip is drawn with the morph mesh.
  bool morphing() const { return scene_.mesh_of_clip[clip_] == scene_.morph_mesh; }
  // Where the drawn mesh's vertices are in this frame (skinned, or morphed), raw or lossy pose.
  void drawn_positions(const FrameState& frame, bool lossy, std::vector<glm::vec3>& out) const;
  // Skinned points over the whole clip (clip_points) and their bounds, computed once per clip.
  const std::vector<glm::vec3>& points();
  const Bounds& bounds();

  PoseSource& raw() { return *clips_[clip_].raw; }
  PoseSource* lossy() { return clips_[clip_].lossy.get(); }
  // A lossy pose to compare: the clip's lossy source, or the additive layer over it (or over the raw clip).
  bool has_lossy() { return lossy() != nullptr || layer_applies(); }
  // The timeline: the clip's, or as long as the additive layer when that is longer (the clip then holds its
  // last frame while the layer plays on). Frames are the clip's rate.
  double duration() const;
  uint32_t frame_count() const { return uint32_t(std::lround(duration() * clip().sample_rate)) + 1; }

  // The additive layer (null: none). It applies to clips of its skeleton (names and parents).
  void set_layer(std::unique_ptr<AdditiveLayer> layer);
  AdditiveLayer* layer() { return layer_.get(); }
  bool layer_applies() const;
  // Sets the layer's weight (clamped to 0..1) and drops the cached error strip.
  void set_layer_weight(float weight);
  // Replaces the lossy source of a clip (null removes it) and drops its cached error strip.
  void set_lossy(size_t clip, std::unique_ptr<PoseSource> source);

  // Poses, palettes and error figures at t seconds (clamped to the clip). Cost: O(joints + vertices).
  void evaluate(double t, FrameState& out);

  // Largest joint error at every frame of the current clip, metres, computed on first use after the lossy
  // source changes; empty with no lossy source. Cost on first use: O(frames x joints).
  const std::vector<float>& error_strip();
  // The lossy source's scalar values at every frame (frame-major, as Clip::scalars' values) and each track's
  // largest error over the frames; empty with no lossy source. Computed with error_strip().
  const std::vector<float>& decoded_scalars();
  const std::vector<double>& scalar_clip_error();

 private:
  // The layer's pose over base at t, in place (the layer's raw or lossy additive).
  void apply_layer(double t, PoseSource& additive, Transform* pose);
  // The morph mesh's vertices and normals at the scalar values.
  void morph(const std::vector<float>& scalars, std::vector<glm::vec3>& positions, std::vector<glm::vec3>& normals) const;

  struct PerClip {
    std::unique_ptr<PoseSource> raw, lossy;
    std::vector<float> strip;
    std::vector<float> decoded;          // decoded_scalars()
    std::vector<double> scalar_error;    // scalar_clip_error()
    bool strip_valid = false;
    std::vector<glm::vec3> points;
    Bounds bounds;
  };
  Scene scene_;
  std::vector<PerClip> clips_;
  size_t clip_ = 0;
  std::vector<Transform> scratch_lossy_, scratch_raw_, scratch_additive_;
  std::unique_ptr<AdditiveLayer> layer_;
  std::vector<int> morph_value_;  // per morph target: its weight's index in the current clip's scalar values, or -1
};

}  // namespace animz::view
