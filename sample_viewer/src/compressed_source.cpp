#include "compressed_source.h"

#include <animz/compression/file_io.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/inspect.h>
#include <animz/runtime/scalar_tracks.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string_view>

namespace animz::view {

using namespace animz::offline;

namespace {

uint64_t hash_of(const Skeleton& s) {
  std::vector<std::string_view> names(s.names.begin(), s.names.end());
  return skeleton_hash(names, s.parents, s.rest);
}

std::string mm(float metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%g mm", double(metres) * 1000.0);
  return text;
}

class CompressedPoseSource final : public PoseSource {
 public:
  CompressedPoseSource(std::vector<std::byte> bytes, const Clip& clip, std::string label)
      : bytes_(std::move(bytes)), label_(std::move(label)) {
    check(ClipView::open(bytes_, view_), "open");
    if (view_.joint_count() != clip.joint_count() || view_.frame_count() != clip.frame_count)
      throw Error(label_ + ": " + std::to_string(view_.joint_count()) + " joints x " +
                  std::to_string(view_.frame_count()) + " frames, but clip '" + clip.name + "' has " +
                  std::to_string(clip.joint_count()) + " x " + std::to_string(clip.frame_count));
    // The raw clip's rest pose stands in when the file carries no skeleton. A clip of scalar tracks only has
    // no transform decoder.
    joints_ = clip.joint_count();
    if (joints_ > 0)
      check(sampler_.init(view_, {}, view_.has_skeleton() ? std::span<const Transform>{} : clip.skeleton.rest), "init");
    check(scalars_.init(view_), "scalar tracks");
    // The file's tracks in the clip's order, by name (as animz verify pairs them).
    values_.resize(scalars_.value_count());
    for (const ScalarTrack& track : clip.scalars) {
      uint32_t found = UINT32_MAX;
      for (uint32_t i = 0; i < scalars_.track_count(); ++i)
        if (scalars_.track(i).name == track.name && scalars_.track(i).components == track.components) found = i;
      if (found == UINT32_MAX) throw Error(label_ + ": no scalar track '" + track.name + "' of clip '" + clip.name + "'");
      for (uint32_t c = 0; c < track.components; ++c) order_.push_back(scalars_.track(found).first + c);
    }
  }

  void sample(double t, Transform* local) override {
    if (joints_ == 0) return;
    check(sampler_.sample(t, Looping::Clamp, Rounding::None, std::span<Transform>(local, joints_)), "sample");
  }
  void sample_scalars(double t, float* out) override {
    if (order_.empty()) return;
    check(scalars_.sample(t, Looping::Clamp, Rounding::None, values_), "scalar sample");
    for (size_t i = 0; i < order_.size(); ++i) out[i] = values_[order_[i]];
  }
  std::string label() const override { return label_; }
  uint64_t size_bytes() const override { return bytes_.size(); }

  uint32_t block_frames() const override { return view_.block_frames(); }
  std::vector<float> block_bit_rates() const override {
    if (rates_ready_) return rates_;
    rates_ready_ = true;
    // A separate decoder: block_rates only parses headers, and the sampler's decoder keeps its own state.
    Decoder decoder;
    std::vector<float>& out = rates_;
    if (decoder.init(view_) != Status::Ok) return out;
    std::vector<uint8_t> rates(view_.animated_count());
    for (uint32_t b = 0; b < view_.block_count(); ++b) {
      if (rates.empty() || inspect::block_rates(decoder, b, view_.block_bytes(b), rates) != Status::Ok) {
        out.push_back(0.0f);
        continue;
      }
      // Rate 0 is one 16-bit value for the whole block; spread it over the block's frames.
      double bits = 0.0;
      for (uint8_t r : rates)
        bits += r == format::kRateConstant ? 16.0 / view_.block_frames(b) : double(format::kBitRates[r]);
      out.push_back(float(bits / double(rates.size())));
    }
    return out;
  }

 private:
  void check(Status s, const char* what) const {
    if (s != Status::Ok) throw Error(label_ + ": " + what + ": " + describe(s));
  }

  std::vector<std::byte> bytes_;  // the view and the sampler point into it
  std::string label_;
  ClipView view_;
  ClipSampler sampler_;
  ScalarTracks scalars_;
  std::vector<float> values_;     // scalars_'s output, in the file's order
  std::vector<uint32_t> order_;   // per clip scalar value: its index in values_
  uint32_t joints_ = 0;
  mutable std::vector<float> rates_;  // block_bit_rates(), computed on first use
  mutable bool rates_ready_ = false;
};

}  // namespace

std::unique_ptr<PoseSource> decode_source(std::vector<std::byte> bytes, const Clip& clip, std::string label) {
  return std::make_unique<CompressedPoseSource>(std::move(bytes), clip, std::move(label));
}

std::unique_ptr<PoseSource> open_compressed(const std::string& path, const Clip& clip) {
  return decode_source(read_animz_file(path), clip, std::filesystem::path(path).filename().string());
}

std::vector<std::byte> compress_bytes(const Clip& clip, float threshold, const SkinnedMesh* mesh, CompressStats* stats) {
  Clip tuned = clip;
  for (JointError& e : tuned.joint_error) e.threshold = threshold;
  CompressSettings settings;
  settings.mesh = mesh;  // the mesh metric, as animz compress uses it on a skinned glTF
  return compress(tuned, settings, stats);
}

std::vector<std::byte> compress_additive_bytes(const Clip& additive, std::span<const Transform> base, float threshold,
                                               const SkinnedMesh* mesh, CompressStats* stats) {
  Clip tuned = additive;
  for (JointError& e : tuned.joint_error) e.threshold = threshold;
  CompressSettings settings;
  settings.mesh = mesh;
  settings.additive_base = base;  // the bound holds on base * additive, in object space (docs/additive.md)
  return compress(tuned, settings, stats);
}

std::string compressed_label(float threshold) { return "animz " + mm(threshold); }

int find_matching_clip(const std::vector<std::byte>& bytes, const std::vector<Clip>& clips) {
  ClipView view;
  if (const Status s = ClipView::open(bytes, view); s != Status::Ok) throw Error(std::string("open: ") + describe(s));
  std::vector<size_t> fits, hashed;
  for (size_t c = 0; c < clips.size(); ++c) {
    if (clips[c].joint_count() != view.joint_count() || clips[c].frame_count != view.frame_count()) continue;
    fits.push_back(c);
    if (hash_of(clips[c].skeleton) == view.skeleton_hash()) hashed.push_back(c);
  }
  const std::vector<size_t>& candidates = hashed.empty() ? fits : hashed;
  if (candidates.size() <= 1) return candidates.empty() ? -1 : int(candidates[0]);
  // Clips of one file share a skeleton and often a length (a walk and a run): compare poses. The largest
  // joint error at the first, middle and last frames tells the source (near the bound) from the others.
  int best = -1;
  double best_error = 0.0;
  for (size_t c : candidates) {
    const Clip& clip = clips[c];
    try {
      auto source = decode_source(bytes, clip, "candidate");
      std::vector<Transform> pose(clip.joint_count());
      std::vector<double> errors(clip.joint_count());
      double worst = 0.0;
      for (uint32_t f : {0u, clip.frame_count / 2, clip.frame_count - 1}) {
        source->sample(double(f) / clip.sample_rate, pose.data());
        pose_error(clip.skeleton, clip.joint_error, clip.samples.data() + size_t(f) * clip.joint_count(), pose.data(),
                   errors.data());
        for (double e : errors) worst = std::max(worst, e);
      }
      if (best < 0 || worst < best_error) best = int(c), best_error = worst;
    } catch (const Error&) {
      // This candidate cannot decode the file (no rest pose for it): not the one.
    }
  }
  return best;
}

}  // namespace animz::view
