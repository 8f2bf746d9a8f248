#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/runtime/additive.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/detail/quantize.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "codec.h"
#include "metric_eval.h"
#include "parallel.h"
#include "quat_math.h"
#include "rate_search.h"

namespace animz::offline {

using namespace format;
using namespace codec;

namespace {

// The search aims this far inside each threshold so that float rounding in importers and in other tools'
// arithmetic (which may differ from ours in the last bits) never tips a sample over.
constexpr double kSearchMargin = 0.99;
// Share of each threshold that constant and rest-pose tracks may spend; the rest is for quantisation.
constexpr double kClassifyBudget = 0.5;
// Clips up to this many frames try block lengths other than 16 (block_lengths()).
constexpr uint32_t kAutoBlockClipFrames = 64;
// Frames x joints up to which the classification keeps every frame's object poses (2 x 80 bytes each: 5 MB).
// Short clips spend their classification composing ancestors; on long ones the pages cost more than it saves.
constexpr size_t kClassifyCacheEntries = size_t(1) << 15;

Transform with_sub(Transform t, uint32_t s, const float* v) {
  if (s == kRotation) t.rotation = {v[0], v[1], v[2], v[3]};
  else if (s == kTranslation) t.translation = {v[0], v[1], v[2]};
  else t.scale = {v[0], v[1], v[2]};
  return t;
}

void get_sub(const Transform& t, uint32_t s, float* v) {
  if (s == kRotation) v[0] = t.rotation.x, v[1] = t.rotation.y, v[2] = t.rotation.z, v[3] = t.rotation.w;
  else if (s == kTranslation) v[0] = t.translation.x, v[1] = t.translation.y, v[2] = t.translation.z;
  else v[0] = t.scale.x, v[1] = t.scale.y, v[2] = t.scale.z;
}

// Stored form of a constant rotation: three float components and the rebuilt one; returns the decoded value.
void store_constant_rotation(const float q[4], TrackPlan& s, float decoded[4]) {
  uint32_t big = 0;
  for (uint32_t c = 1; c < 4; ++c)
    if (std::fabs(q[c]) > std::fabs(q[big])) big = c;
  const float sign = q[big] < 0.0f ? -1.0f : 1.0f;
  for (uint32_t c = 0, k = 0; c < 4; ++c)
    if (c != big) s.value[k++] = sign * q[c];
  s.dropped = big;
  detail::rebuild_rotation(s.value, big, decoded);
}

// The base an additive clip is measured over: one finite transform per joint, unit rotations, for an additive clip.
void check_additive_base(const Clip& clip, std::span<const Transform> base) {
  const std::string what = clip.name.empty() ? "clip" : clip.name;
  if (!clip.additive) throw Error(what + ": an additive base was given for a clip that is not additive (make_additive)");
  if (base.size() != clip.joint_count())
    throw Error(what + ": the additive base has " + std::to_string(base.size()) + " transforms, the clip " +
                std::to_string(clip.joint_count()) + " joints");
  Clip pose;
  pose.skeleton = clip.skeleton;
  pose.frame_count = 1;
  pose.sample_rate = clip.sample_rate;
  pose.samples.assign(base.begin(), base.end());
  pose.joint_error = clip.joint_error;
  validate(pose, what + ": additive base");
}

// A prebuilt metric must be the one compress would build: the clip's joint count, kind and thresholds.
void check_prebuilt(const Clip& clip, const CompressSettings& settings, const Metric& metric) {
  const MetricKind kind = settings.metric != MetricKind::Auto ? settings.metric
                          : settings.mesh                      ? MetricKind::Mesh
                                                               : MetricKind::Joint;
  bool same = metric.joint_count() == clip.joint_count() && metric.kind() == kind &&
              (kind != MetricKind::Mesh || settings.mesh);
  for (uint32_t j = 0; same && j < clip.joint_count(); ++j) same = metric.threshold(j) == clip.joint_error[j].threshold;
  if (!same)
    throw Error((clip.name.empty() ? std::string("clip") : clip.name) +
                ": the prebuilt metric is not this clip's (joints, kind or thresholds differ)");
}

class Compressor {
 public:
  // joint_metric: ACL's joint metric, for the report, when the bound is held on another (else null).
  Compressor(const Clip& clip, const CompressSettings& settings, const Metric& metric, const Metric* joint_metric,
             const Hierarchy& hierarchy, uint32_t block_frames)
      : clip_(clip), settings_(settings), metric_(metric), joint_metric_(joint_metric), hierarchy_(hierarchy) {
    plan_.joints = clip.joint_count();
    plan_.frames = clip.frame_count;
    plan_.block_frames = block_frames;
    plan_.blocks = (clip.frame_count + plan_.block_frames - 1) / plan_.block_frames;
    plan_.flags = (settings.rotation_format == RotationFormat::DropLargest ? kFlagDropLargest : 0u) |
                  (settings.page_aligned ? kFlagPageAligned : 0u);
    plan_.sub.resize(size_t(plan_.joints) * 3);
    const uint32_t n = plan_.joints;
    ctx_.metric = &metric_;
    ctx_.hierarchy = &hierarchy_;
    ctx_.threshold.resize(n);
    ctx_.point_first.assign(1, 0);
    for (uint32_t j = 0; j < n; ++j) {
      ctx_.threshold[j] = metric.threshold(j) * kSearchMargin;
      ctx_.point_first.push_back(ctx_.point_first.back() + metric.search_points(j).size());
    }
    raw_.resize(n);
    lossy_.resize(n);
    for (const Transform& t : settings.additive_base) ctx_.additive_base.push_back(qmath::widen(t));
  }

  // What the classification decided: it depends on the clip alone, not the block length, so the block-length
  // candidates share it (adopt) instead of measuring the whole clip again for each.
  struct Classification {
    std::vector<TrackPlan> sub;
    std::vector<uint32_t> animated;
    std::vector<Transform> base_local;
  };
  Classification classification() const { return {plan_.sub, plan_.animated, ctx_.base_local}; }
  void adopt(const Classification& c) {
    plan_.sub = c.sub;
    plan_.animated = c.animated;
    ctx_.base_local = c.base_local;
    classified_ = true;
  }

  // Classifies (unless adopted), searches every block and writes the file, not yet verified: the block-length
  // candidates compare these sizes and only the winner is verified (finish), which may raise a few rates.
  std::vector<std::byte> draft() {
    if (!classified_) classify();
    clip_ranges();
    ctx_.clip = &clip_;
    ctx_.plan = &plan_;
    ctx_.order = settings_.order;
    ctx_.track_of.assign(plan_.sub.size(), -1);
    for (size_t i = 0; i < plan_.animated.size(); ++i) ctx_.track_of[plan_.animated[i]] = int32_t(i);
    rates_.resize(plan_.blocks);
    blocks_.resize(plan_.blocks);
    floors_.assign(plan_.blocks, {});
    std::vector<uint32_t> todo(plan_.blocks);
    for (uint32_t b = 0; b < plan_.blocks; ++b) todo[b] = b;
    scalars_ = encode_scalars(clip_, plan_.blocks, plan_.block_frames);
    // The metric record (FORMAT.md record 5) for every metric but the joint metric, so that files made with it
    // stay the bytes they were before the record existed. Its figures need the final verification, and go only
    // in files that embed the skeleton (a --no-skeleton file is the engine's lean form: 3 bytes, not 9 or 13).
    record_.kind = metric_.kind();
    return search(todo);
  }

  // Verifies the drafted file, searches violating blocks again with raised floors until none is left, and
  // returns the final file.
  std::vector<std::byte> finish(std::vector<std::byte> file, CompressStats* stats) {
    uint32_t rounds = 0;
    Worst worst;
    for (;; ++rounds) {
      const std::vector<uint32_t> todo = verify(file, worst);
      if (todo.empty() || rounds >= 16) break;
      file = search(todo);
    }
    uint32_t mesh_joint = 0;
    if (settings_.mesh && worst.vertex < settings_.mesh->positions.size()) mesh_joint = settings_.mesh->main_joint(worst.vertex);
    if (with_record() && settings_.embed_skeleton) {
      MetricRecord& record = record_;
      record.has_figures = true;
      const bool mesh = record.kind == MetricKind::Mesh && settings_.mesh;
      record.max_error = float(mesh ? worst.mesh : worst.error);
      record.vertex = mesh ? worst.vertex : 0;
      record.joint = mesh ? mesh_joint : worst.joint;
      file = write_file(plan_, clip_, settings_, blocks_, &record);  // the same blocks, figures filled in
    }
    if (stats) {
      stats->repair_rounds = rounds;
      stats->max_error = worst.error;
      stats->max_error_joint = worst.joint;
      stats->metric = metric_.kind();
      stats->metric_points = metric_.point_count();
      stats->search_points = metric_.search_point_count();
      stats->joint_metric_error = joint_metric_ ? worst.joint_metric : worst.error;
      stats->joint_metric_joint = joint_metric_ ? worst.joint_metric_joint : worst.joint;
      stats->mesh_max_error = worst.mesh;
      stats->mesh_worst_vertex = worst.vertex;
      stats->mesh_worst_joint = mesh_joint;
      for (const TrackPlan& s : plan_.sub) {
        stats->default_tracks += s.kind == kDefault;
        stats->constant_tracks += s.kind == kConstant;
        stats->animated_tracks += s.kind == kAnimated;
      }
    }
    return file;
  }

 private:
  const MetricRecord* with_record() const { return record_.kind == MetricKind::Joint ? nullptr : &record_; }

  // Searches the listed blocks (with their floors) and writes the file.
  std::vector<std::byte> search(const std::vector<uint32_t>& todo) {
    parallel_for(uint32_t(todo.size()), settings_, [&](uint32_t i) {
      const uint32_t b = todo[i];
      const BlockResult r = search_block(ctx_, b, floors_[b]);
      const uint32_t frames = std::min(plan_.block_frames, plan_.frames - b * plan_.block_frames);
      blocks_[b] = write_block(plan_, frames, r.tracks, r.samples);
      rates_[b].resize(r.tracks.size());  // all a repair needs of the search (the samples are large)
      for (size_t i = 0; i < r.tracks.size(); ++i) rates_[b][i] = uint8_t(r.tracks[i].rate);
    });
    return write_file(plan_, clip_, settings_, blocks_, with_record(), scalars_);
  }

  // Decides, sub-track by sub-track from the root, which can be dropped (rest pose) or stored once
  // (constant), by measuring the error that choice causes over the whole clip, with earlier decisions applied.
  void classify() {
    const uint32_t n = plan_.joints;
    // An additive clip's dropped sub-tracks play as the identity, any other's as the rest pose.
    if (clip_.additive) ctx_.base_local.assign(n, Transform{});
    else ctx_.base_local.assign(clip_.skeleton.rest.begin(), clip_.skeleton.rest.end());
    // Object poses of every frame, raw and with the decisions so far, when they fit in kClassifyCacheEntries: a
    // joint's ancestors are then never composed again per candidate (short clips spent most of their
    // classification there). Larger clips compose them per frame as they go; the arithmetic is the same.
    const auto& parents = clip_.skeleton.parents;
    cached_ = size_t(plan_.frames) * n <= kClassifyCacheEntries;
    if (cached_) {
      raw_cache_.resize(size_t(plan_.frames) * n);
      lossy_cache_.resize(size_t(plan_.frames) * n);
      for (uint32_t f = 0; f < plan_.frames; ++f)
        compose_all(parents, [&](uint32_t k) { return over_base(ctx_.additive_base, k, qmath::widen(clip_.at(f, k))); },
                    &raw_cache_[size_t(f) * n], true);
    }
    for (uint32_t j = 0; j < n; ++j) {
      for (uint32_t s = 0; s < 3; ++s) {
        TrackPlan& sub = plan_.sub[size_t(j) * 3 + s];
        // The runtime plays a dropped sub-track as the base (rest pose or identity) itself: the candidate.
        float rest[4], value[4];
        get_sub(ctx_.base_local[j], s, rest);
        if (fits(j, s, rest)) {
          sub.kind = kDefault;
          commit(j, s, rest);
          continue;
        }
        constant_candidate(j, s, sub, value);
        if (fits(j, s, value)) {
          sub.kind = kConstant;
          commit(j, s, value);
          continue;
        }
        sub.kind = kAnimated;
        plan_.animated.push_back(j * 3 + s);
      }
      if (cached_)  // joint j is decided: its lossy object pose is final
        for (uint32_t f = 0; f < plan_.frames; ++f) {
          const int32_t p = parents[j];
          DTransform* o = &lossy_cache_[size_t(f) * n];
          o[j] = codec::compose(p < 0 ? nullptr : &o[size_t(p)],
                                over_base(ctx_.additive_base, j, qmath::widen(decided(f, j))), false);
        }
    }
    raw_cache_ = {};
    lossy_cache_ = {};
  }

  // A constant's value: the midpoint of each component's range, or the normalised mean rotation.
  void constant_candidate(uint32_t j, uint32_t s, TrackPlan& sub, float* out) {
    float v[4], first[4];
    get_sub(clip_.at(0, j), s, first);
    if (s == kRotation) {
      double sum[4] = {0, 0, 0, 0};
      for (uint32_t f = 0; f < plan_.frames; ++f) {
        get_sub(clip_.at(f, j), s, v);
        const double sign = v[0] * first[0] + v[1] * first[1] + v[2] * first[2] + v[3] * first[3] < 0 ? -1.0 : 1.0;
        for (int c = 0; c < 4; ++c) sum[c] += sign * v[c];
      }
      const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2] + sum[3] * sum[3]);
      float q[4];
      for (int c = 0; c < 4; ++c) q[c] = float(sum[c] / len);
      store_constant_rotation(q, sub, out);
      return;
    }
    float lo[3] = {first[0], first[1], first[2]}, hi[3] = {first[0], first[1], first[2]};
    for (uint32_t f = 1; f < plan_.frames; ++f) {
      get_sub(clip_.at(f, j), s, v);
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], v[c]), hi[c] = std::max(hi[c], v[c]);
    }
    for (int c = 0; c < 3; ++c) sub.value[c] = out[c] = float(0.5 * (double(lo[c]) + double(hi[c])));
  }

  void commit(uint32_t j, uint32_t s, const float* v) { ctx_.base_local[j] = with_sub(ctx_.base_local[j], s, v); }

  // Whether holding sub-track s of joint j at v for the whole clip keeps its subtree within the classification
  // budget at every frame. Animated tracks fail within a few frames, so the early exit keeps this cheap.
  bool fits(uint32_t j, uint32_t s, const float* v) {
    const uint32_t n = plan_.joints;
    const uint32_t width = s == kRotation ? 4 : 3;
    // Values identical to the candidate change nothing: the state stays as earlier decisions left it.
    bool same = true;
    for (uint32_t f = 0; f < plan_.frames && same; ++f) {
      float x[4];
      get_sub(clip_.at(f, j), s, x);
      same = std::equal(x, x + width, v);
    }
    if (same) return true;
    const auto& parents = clip_.skeleton.parents;
    if (!cached_) {
      ancestors_.clear();
      for (int32_t k = parents[j]; k >= 0; k = parents[size_t(k)]) ancestors_.push_back(uint32_t(k));
      std::reverse(ancestors_.begin(), ancestors_.end());
    }
    const std::span<const uint32_t> tree = hierarchy_.subtree(j);
    for (uint32_t f = 0; f < plan_.frames; ++f) {
      auto raw = [&](uint32_t k) { return over_base(ctx_.additive_base, k, qmath::widen(clip_.at(f, k))); };
      auto lossy = [&](uint32_t k) {
        return over_base(ctx_.additive_base, k, qmath::widen(k == j ? with_sub(decided(f, k), s, v) : decided(f, k)));
      };
      // The ancestors' object poses, raw and as decided: from the cache, or composed now.
      const DTransform* raw_up = raw_.data();
      const DTransform* lossy_up = lossy_.data();
      if (cached_) {
        raw_up = &raw_cache_[size_t(f) * n];
        lossy_up = &lossy_cache_[size_t(f) * n];
      } else {
        compose_joints(parents, ancestors_, raw, raw_.data(), true);
        compose_joints(parents, ancestors_, lossy, lossy_.data(), false);
      }
      for (uint32_t k : tree) {
        const int32_t p = parents[k];
        const bool top = k == j;  // the subtree's root composes with its ancestors
        const DTransform* rp = p < 0 ? nullptr : top ? &raw_up[size_t(p)] : &raw_[size_t(p)];
        const DTransform* lp = p < 0 ? nullptr : top ? &lossy_up[size_t(p)] : &lossy_[size_t(p)];
        raw_[k] = cached_ ? raw_up[k] : codec::compose(rp, raw(k), true);
        lossy_[k] = codec::compose(lp, lossy(k), false);
        const double limit = ctx_.threshold[k] * kClassifyBudget;
        if (max_error_sq(raw_[k], lossy_[k], metric_.search_points(k)) > limit * limit) return false;
      }
    }
    return true;
  }

  // Joint k's local transform at frame f with the classification decisions so far applied.
  Transform decided(uint32_t f, uint32_t k) const {
    Transform t = clip_.at(f, k);
    const Transform& base = ctx_.base_local[k];
    if (plan_.sub[size_t(k) * 3 + kRotation].kind != kAnimated) t.rotation = base.rotation;
    if (plan_.sub[size_t(k) * 3 + kTranslation].kind != kAnimated) t.translation = base.translation;
    if (plan_.sub[size_t(k) * 3 + kScale].kind != kAnimated) t.scale = base.scale;
    return t;
  }

  // Clip ranges of the animated sub-tracks: over every block's samples, rotations flipped as their blocks
  // store them, counting only the components a block keeps.
  void clip_ranges() {
    std::vector<Quat> q(plan_.block_frames);
    for (uint32_t sub : plan_.animated) {
      const uint32_t j = sub / 3, s = sub % 3;
      float lo[4] = {INFINITY, INFINITY, INFINITY, INFINITY}, hi[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
      for (uint32_t b = 0; b < plan_.blocks; ++b) {
        const uint32_t first = b * plan_.block_frames, frames = std::min(plan_.block_frames, plan_.frames - first);
        BlockSamples bs;
        if (s == kRotation) {
          for (uint32_t f = 0; f < frames; ++f) q[f] = clip_.at(first + f, j).rotation;
          prepare_rotation(q.data(), frames, plan_.flags & kFlagDropLargest, bs);
        } else {
          for (uint32_t f = 0; f < frames; ++f) {
            float v[4];
            get_sub(clip_.at(first + f, j), s, v);
            for (int c = 0; c < 3; ++c) bs.v[c][f] = v[c];
          }
        }
        for (uint32_t c = 0; c < (s == kRotation ? 4u : 3u); ++c) {
          if (s == kRotation && c == bs.dropped) continue;
          for (uint32_t f = 0; f < frames; ++f) lo[c] = std::min(lo[c], bs.v[c][f]), hi[c] = std::max(hi[c], bs.v[c][f]);
        }
      }
      TrackPlan& st = plan_.sub[sub];
      for (uint32_t c = 0; c < 4; ++c) {
        if (lo[c] > hi[c]) lo[c] = hi[c] = 0.0f;  // never kept
        if (s == kRotation) {  // stored as u16 codes (FORMAT.md, clip ranges)
          rotation_clip_range(lo[c], hi[c], st, c);
          continue;
        }
        float ext = hi[c] - lo[c];
        while (lo[c] + ext < hi[c]) ext = std::nextafter(ext, INFINITY);
        st.range_min[c] = lo[c];
        st.range_extent[c] = ext;
      }
    }
  }

  struct Worst {
    double error = 0.0, mesh = 0.0, joint_metric = 0.0;
    uint32_t joint = 0, vertex = 0, joint_metric_joint = 0;
  };

  // Decodes the file as the runtime will and measures every frame and midpoint over every point of the metric
  // (and, with a mesh, every vertex's skinned displacement, for the report). Returns the blocks that must be
  // searched again, with raised floors.
  std::vector<uint32_t> verify(const std::vector<std::byte>& file, Worst& worst) {
    ClipView view;
    if (ClipView::open(file, view) != Status::Ok) throw Error(clip_.name + ": internal error: the written clip does not open");
    const uint32_t n = plan_.joints, steps = plan_.frames > 1 ? 2 * plan_.frames - 1 : 1;
    std::vector<std::vector<uint32_t>> bad(plan_.blocks);  // per block: violating joints
    std::vector<Worst> block_worst(plan_.blocks);
    const auto& parents = clip_.skeleton.parents;
    parallel_for(plan_.blocks, settings_, [&](uint32_t b) {
      ClipSampler sampler;
      if (sampler.init(view, {}, clip_.skeleton.rest) != Status::Ok) throw Error(clip_.name + ": internal error: sampler");
      std::vector<Transform> lossy(n), raw(n);
      const std::span<const Transform> base = settings_.additive_base;
      std::vector<DTransform> ro(n), lo(n);
      std::vector<double> skin;  // mesh_error_object's scratch
      Worst& w = block_worst[b];
      const uint32_t begin = 2 * b * plan_.block_frames, end = std::min(steps, 2 * (b + 1) * plan_.block_frames);
      for (uint32_t step = begin; step < end; ++step) {
        const double t = step * 0.5 / clip_.sample_rate;
        if (sampler.sample(t, Looping::Clamp, Rounding::None, lossy) != Status::Ok) throw Error(clip_.name + ": internal error: decode");
        if (step & 1u) sample_local(clip_, t, Wrap::Clamp, raw.data());
        else std::copy_n(&clip_.at(step / 2, 0), n, raw.data());
        // An additive clip is measured where it is seen: over its base, applied as the runtime applies it.
        if (!base.empty()) {
          if (AdditiveJob{base, raw, 1.0f, raw}.run() != Status::Ok || AdditiveJob{base, lossy, 1.0f, lossy}.run() != Status::Ok)
            throw Error(clip_.name + ": internal error: additive job");
        }
        compose_all(parents, [&](uint32_t k) { return qmath::widen(raw[k]); }, ro.data(), true);
        compose_all(parents, [&](uint32_t k) { return qmath::widen(lossy[k]); }, lo.data(), true);
        for (uint32_t j = 0; j < n; ++j) {
          const double e = std::sqrt(max_error_sq(ro[j], lo[j], metric_.points(j)));
          if (e > w.error) w.error = e, w.joint = j;
          if (e > metric_.threshold(j) * kSearchMargin) bad[b].push_back(j);
          if (joint_metric_) {
            const double a = std::sqrt(max_error_sq(ro[j], lo[j], joint_metric_->points(j)));
            if (a > w.joint_metric) w.joint_metric = a, w.joint_metric_joint = j;
          }
        }
        if (settings_.mesh) {
          uint32_t v = 0;
          const double e = mesh_error_object(*settings_.mesh, ro.data(), lo.data(), n, &v, skin);
          if (e > w.mesh) w.mesh = e, w.vertex = v;
        }
      }
    });
    worst = {};
    for (const Worst& w : block_worst) {  // in block order, so the first worst wins whatever the threads
      if (w.error > worst.error) worst.error = w.error, worst.joint = w.joint;
      if (w.mesh > worst.mesh) worst.mesh = w.mesh, worst.vertex = w.vertex;
      if (w.joint_metric > worst.joint_metric) worst.joint_metric = w.joint_metric, worst.joint_metric_joint = w.joint_metric_joint;
    }
    std::vector<uint32_t> redo;
    for (uint32_t b = 0; b < plan_.blocks; ++b) {
      if (bad[b].empty()) continue;
      // A midpoint after the block's last frame blends in the next block: raise both.
      for (uint32_t target : {b, b + 1}) {
        if (target >= plan_.blocks) continue;
        std::vector<uint8_t>& floor = floors_[target];
        if (floor.empty()) {
          floor.resize(plan_.animated.size());
          for (size_t i = 0; i < floor.size(); ++i) floor[i] = rates_[target][i];
        }
        // Every animated track of the joint and its ancestors.
        for (uint32_t j : bad[b])
          for (int32_t k = int32_t(j); k >= 0; k = parents[size_t(k)])
            for (uint32_t s = 0; s < 3; ++s)
              if (const int32_t i = ctx_.track_of[size_t(k) * 3 + s]; i >= 0)
                floor[size_t(i)] = uint8_t(std::min<uint32_t>(kRateFloat, rates_[target][size_t(i)] + 1u));
        if (redo.empty() || redo.back() != target) redo.push_back(target);
      }
    }
    return redo;
  }

  const Clip& clip_;
  const CompressSettings& settings_;
  const Metric& metric_;
  const Metric* joint_metric_;
  const Hierarchy& hierarchy_;
  std::vector<DTransform> raw_, lossy_;  // classification's object poses
  bool cached_ = false;
  std::vector<DTransform> raw_cache_, lossy_cache_;  // frame-major object poses (classify())
  std::vector<uint32_t> ancestors_;
  Plan plan_;
  SearchContext ctx_;
  std::vector<std::vector<uint8_t>> rates_;  // per block: the searched rate of every animated track
  std::vector<std::vector<uint8_t>> blocks_;
  std::vector<std::vector<uint8_t>> floors_;
  ScalarParts scalars_;
  MetricRecord record_;
  bool classified_ = false;
};

// The block lengths to try (the smallest file wins, the first on a tie). A clip of up to 64 frames also tries
// each length that needs fewer blocks than 16 frames do, balanced (26 frames: one block of 26 instead of 16 + 10);
// its short last block would otherwise pay a block header for a few frames. Longer clips keep 16.
std::vector<uint32_t> block_lengths(uint32_t frames, uint32_t requested) {
  if (requested != 0) return {requested};
  std::vector<uint32_t> out{kBlockFrames};
  if (frames > kAutoBlockClipFrames) return out;
  const uint32_t blocks = (frames + kBlockFrames - 1) / kBlockFrames;
  for (uint32_t b = blocks - 1; b >= 1; --b) {
    const uint32_t length = (frames + b - 1) / b;
    if (length > kMaxBlockFrames) break;
    out.push_back(length);
  }
  return out;
}

}  // namespace

std::vector<std::byte> compress(const Clip& clip, const CompressSettings& settings, CompressStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  validate(clip, clip.name.empty() ? "clip" : clip.name);
  if (settings.block_frames > kMaxBlockFrames)
    throw Error(clip.name + ": frames per block must be 0 (automatic) or 1 to " + std::to_string(kMaxBlockFrames));
  if (clip.joint_count() > kMaxJoints) throw Error(clip.name + ": more than 65535 joints");
  const Hierarchy hierarchy(clip.skeleton.parents);
  if (hierarchy.depth_sum > kMaxDepthSum)
    throw Error(clip.name + ": the hierarchy is too deep to compress in bounded time: the sum over joints of their "
                "depth is " + std::to_string(hierarchy.depth_sum) + ", past the limit of " +
                std::to_string(kMaxDepthSum) + " (a chain longer than 2,828 joints is; real rigs stay under 20,000)");
  if (clip.joint_count() == 0) {  // scalar tracks only: no metric, no search over joints
    if (clip.scalars.empty()) throw Error((clip.name.empty() ? "clip" : clip.name) + ": no joint and no scalar track to compress");
    Plan plan;
    plan.frames = clip.frame_count;
    plan.block_frames = settings.block_frames != 0 ? settings.block_frames : kBlockFrames;
    plan.blocks = (clip.frame_count + plan.block_frames - 1) / plan.block_frames;
    std::vector<std::byte> out = write_file(plan, clip, settings, std::vector<std::vector<uint8_t>>(plan.blocks),
                                            nullptr, encode_scalars(clip, plan.blocks, plan.block_frames));
    if (stats) stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  if (settings.mesh) validate(*settings.mesh, clip.skeleton, clip.name.empty() ? "mesh" : clip.name + ": mesh");
  if (!settings.additive_base.empty()) check_additive_base(clip, settings.additive_base);
  std::optional<Metric> own_metric;
  if (!settings.prebuilt_metric)
    own_metric.emplace(clip.skeleton, clip.joint_error, settings.metric, settings.mesh,
                       clip.name.empty() ? "mesh" : clip.name + ": mesh");
  const Metric& metric = settings.prebuilt_metric ? *settings.prebuilt_metric : *own_metric;
  if (settings.prebuilt_metric) check_prebuilt(clip, settings, metric);
  std::optional<Metric> joint_metric;
  if (metric.kind() != MetricKind::Joint) joint_metric.emplace(clip.skeleton, clip.joint_error, MetricKind::Joint);
  // Every candidate block length is drafted (searched, not verified) over one classification; the smallest
  // draft wins (the first on a tie) and only it is verified and repaired.
  std::unique_ptr<Compressor> best;
  std::vector<std::byte> best_file;
  for (uint32_t frames : block_lengths(clip.frame_count, settings.block_frames)) {
    auto c = std::make_unique<Compressor>(clip, settings, metric, joint_metric ? &*joint_metric : nullptr, hierarchy,
                                          frames);
    if (best) c->adopt(best->classification());
    std::vector<std::byte> file = c->draft();
    if (best && file.size() >= best_file.size()) continue;
    best = std::move(c);
    best_file = std::move(file);
  }
  std::vector<std::byte> out = best->finish(std::move(best_file), stats);
  if (stats) stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace animz::offline
