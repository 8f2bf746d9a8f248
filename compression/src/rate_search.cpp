#include "rate_search.h"

#include <algorithm>
#include <cmath>

namespace animz::offline::codec {

using namespace format;

namespace {

// The share of each threshold the first pass lets a track spend, by the joints its error reaches (its joint's
// subtree): 0.95 for a leaf, 0.08 less per doubling, at least 0.45. A track that reaches many joints takes less
// of a budget that every one of them shares; with one share for all, 0.8 was best and this saves 2.4% on the
// long clips (docs/codec.md, section 5).
double first_pass_budget(uint32_t subtree_joints) {
  return std::clamp(0.95 - 0.08 * std::log2(double(subtree_joints)), 0.45, 0.95);
}

// Per-thread buffers of a block's search, reused from block to block (every entry is written before it is read),
// so a block allocates and clears none of them.
struct Workspace {
  std::vector<DVec3> raw_point;
  std::vector<DTransform> local, object, scratch, raw_object, scratch_local;
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

class BlockSearch {
 public:
  BlockSearch(const SearchContext& ctx, uint32_t b)
      : ctx_(ctx), clip_(*ctx.clip), plan_(*ctx.plan), parents_(ctx.clip->skeleton.parents) {
    joints_ = plan_.joints;
    first_ = b * plan_.block_frames;
    frames_ = std::min(plan_.block_frames, plan_.frames - first_);
    const size_t n = plan_.animated.size();
    result_.samples.resize(n);
    result_.tracks.resize(n);
    std::vector<Quat> q(frames_);
    for (size_t i = 0; i < n; ++i) {
      const uint32_t sub = plan_.animated[i], j = sub / 3, s = sub % 3;
      BlockSamples& out = result_.samples[i];
      if (s == kRotation) {
        for (uint32_t f = 0; f < frames_; ++f) q[f] = clip_.at(first_ + f, j).rotation;
        prepare_rotation(q.data(), frames_, plan_.flags & kFlagDropLargest, out);
      } else {
        for (uint32_t f = 0; f < frames_; ++f) {
          const Vec3& v = s == kTranslation ? clip_.at(first_ + f, j).translation : clip_.at(first_ + f, j).scale;
          out.v[0][f] = v.x, out.v[1][f] = v.y, out.v[2][f] = v.z;
        }
      }
    }
    // Raw points, and the lossy state with every animated track at full float precision.
    const Metric& metric = *ctx_.metric;
    points_ = ctx_.point_first.back();
    raw_point_.resize(size_t(frames_) * points_);
    local_.resize(size_t(frames_) * joints_);
    object_.resize(size_t(frames_) * joints_);
    scratch_.resize(size_t(frames_) * joints_);
    raw_object_.resize(size_t(frames_) * joints_);
    scratch_local_.resize(size_t(frames_) * joints_);
    compensate_ = ctx_.compensate;
    for (uint32_t f = 0; f < frames_; ++f) {
      DTransform* raw = &raw_object_[size_t(f) * joints_];
      compose_all(parents_, [&](uint32_t k) { return lift(k, qmath::widen(clip_.at(first_ + f, k))); }, raw, true);
      for (uint32_t j = 0; j < joints_; ++j) {
        const Placement x = placement(raw[j]);
        DVec3* out = &raw_point_[size_t(f) * points_ + ctx_.point_first[j]];
        for (const Metric::Point& p : metric.search_points(j)) *out++ = place(x, p);
        local_[size_t(f) * joints_ + j] = qmath::widen(ctx_.base_local[j]);
      }
    }
    rate_.assign(n, kRateFloat);
    for (size_t i = 0; i < n; ++i) {
      encode_track(plan_.sub[plan_.animated[i]], plan_.animated[i] % 3 == kRotation, result_.samples[i], frames_,
                   kRateFloat, result_.tracks[i]);
      apply(uint32_t(i), result_.tracks[i], local_);
    }
    for (uint32_t f = 0; f < frames_; ++f) {
      const size_t at = size_t(f) * joints_;
      compose_all(parents_, [&](uint32_t k) { return lift(k, local_[at + k]); }, &object_[at], false);
    }
  }

  BlockResult run(const std::vector<uint8_t>& floor) {
    const uint32_t n = uint32_t(rate_.size());
    std::vector<uint32_t> order(n);
    for (uint32_t i = 0; i < n; ++i) order[i] = ctx_.order == SearchOrder::RootToLeaf ? i : n - 1 - i;
    auto lowest = [&](uint32_t i) -> uint32_t { return floor.empty() ? 0u : floor[i]; };

    // First pass: each track in turn takes the lowest rate that keeps its subtree within a share of the
    // bounds (first_pass_budget), given the tracks already decided and, for the rest, full precision
    // compensating their parents. The share leaves room for the tracks decided after it. The rates are tried
    // upwards from the lowest: a rate too low fails within a frame or two, while every success evaluates the
    // whole subtree at every frame (a bisection made 2.8 successes a track, this makes one; it also finds the
    // lowest rate where the error is not monotonic in the rate).
    for (uint32_t i : order) {
      const double budget = first_pass_budget(ctx_.hierarchy->size[plan_.animated[i] / 3]);
      uint32_t r = lowest(i);
      while (r < kRateFloat && !try_rate(i, r, budget)) ++r;
      if (r != rate_[i]) set_rate(i, r);
    }
    // Second pass: lower each track a step at a time while everything stays within bounds. One sweep: a
    // second one, re-encoding every track against its parent as finally decoded, saved 0.24% for 20% more
    // time (docs/codec.md).
    for (uint32_t i : order)
      while (rate_[i] > lowest(i) && try_rate(i, rate_[i] - 1)) set_rate(i, rate_[i] - 1);
    return std::move(result_);
  }

 private:
  // What the metric sees of joint k's local transform (an additive clip: applied over its base).
  DTransform lift(uint32_t k, const DTransform& x) const { return over_base(ctx_.additive_base, k, x); }

  static qmath::DQuat conj(const qmath::DQuat& q) { return {-q.x, -q.y, -q.z, q.w}; }

  // Rate of joint k's sub-track s: an animated track's current rate, else kRateCount (not animated).
  uint32_t rate_of(uint32_t k, uint32_t s) const {
    const int32_t t = ctx_.track_of[size_t(k) * 3 + s];
    return t < 0 ? kRateCount : rate_[size_t(t)];
  }

  // The rotation joint k's track can store nearest to q: its kept components clamped to the clip range, the
  // dropped one rebuilt (what quantising it at a high rate would give).
  qmath::DQuat reachable(uint32_t k, const qmath::DQuat& q) const {
    const uint32_t t = uint32_t(ctx_.track_of[size_t(k) * 3 + kRotation]);
    const TrackPlan& plan = plan_.sub[size_t(k) * 3 + kRotation];
    const uint32_t d = result_.samples[t].dropped;
    double c[4] = {q.x, q.y, q.z, q.w};
    const double sign = c[d] < 0.0 ? -1.0 : 1.0;
    double sum = 0.0;
    for (uint32_t a = 0; a < 4; ++a) {
      if (a == d) continue;
      c[a] = std::clamp(sign * c[a], double(plan.range_min[a]), double(plan.range_min[a]) + plan.range_extent[a]);
      sum += c[a] * c[a];
    }
    c[d] = std::sqrt(std::max(0.0, 1.0 - sum));
    return {c[0], c[1], c[2], c[3]};
  }

  // The translation joint k's track can store nearest to t: clamped to the clip range.
  DVec3 reachable(uint32_t k, const DVec3& t) const {
    const TrackPlan& plan = plan_.sub[size_t(k) * 3 + kTranslation];
    double c[3] = {t.x, t.y, t.z};
    for (uint32_t a = 0; a < 3; ++a)
      c[a] = std::clamp(c[a], double(plan.range_min[a]), double(plan.range_min[a]) + plan.range_extent[a]);
    return {c[0], c[1], c[2]};
  }

  // The local translation that puts a joint at object position p under `parent` (a zero scale leaves it as is).
  static DVec3 local_position(const DTransform& parent, const DVec3& p) {
    const DVec3 d = qmath::rotate(conj(parent.q), {p.x - parent.t.x, p.y - parent.t.y, p.z - parent.t.z});
    auto div = [](double a, double b) { return b != 0.0 ? a / b : a; };
    return {div(d.x, parent.s.x), div(d.y, parent.s.y), div(d.z, parent.s.z)};
  }

  // What joint k stores for a local rotation or translation the metric is to see: the value itself, or for a
  // clip measured over an additive base, what lift() turns into it (base rotation times it; base offset plus it).
  qmath::DQuat stored_rotation(uint32_t k, const qmath::DQuat& q) const {
    return ctx_.additive_base.empty() ? q : qmath::mul(conj(ctx_.additive_base[k].q), q);
  }
  DVec3 stored_translation(uint32_t k, const DVec3& t) const {
    if (ctx_.additive_base.empty()) return t;
    const DVec3& b = ctx_.additive_base[k].t;
    return {t.x - b.x, t.y - b.y, t.z - b.z};
  }

  // The samples track i is quantised from: for a rotation or translation, the local value that puts the joint
  // where the raw clip has it, given its parent as decoded now, so that the parent's error is not passed on to
  // the joint and what hangs from it (a parent's rotation error then moves its children by its own bone's
  // length, not by the lever arm to the farthest leaf); scales and roots, their raw samples. Over an additive
  // base, the value whose lift() does that. The format is unchanged: only the stored values differ.
  const BlockSamples& target(uint32_t i) {
    const uint32_t sub = plan_.animated[i], j = sub / 3;
    const BlockSamples& raw = result_.samples[i];
    if (!compensate_ || sub % 3 == kScale || parents_[j] < 0) return raw;
    target_.dropped = raw.dropped;
    const size_t p = size_t(parents_[j]);
    if (sub % 3 == kTranslation) {
      for (uint32_t f = 0; f < frames_; ++f) {
        const size_t at = size_t(f) * joints_;
        const DVec3 t = stored_translation(j, local_position(object_[at + p], raw_object_[at + j].t));
        target_.v[0][f] = float(t.x), target_.v[1][f] = float(t.y), target_.v[2][f] = float(t.z);
      }
      return target_;
    }
    for (uint32_t f = 0; f < frames_; ++f) {
      const size_t at = size_t(f) * joints_;
      const qmath::DQuat q = stored_rotation(j, qmath::mul(conj(object_[at + p].q), raw_object_[at + j].q));
      const double c[4] = {q.x, q.y, q.z, q.w};
      const double sign = c[raw.dropped] < 0.0 ? -1.0 : 1.0;
      for (uint32_t k = 0; k < 4; ++k) target_.v[k][f] = float(sign * c[k]);
    }
    return target_;
  }

  // Writes an encoding's decoded values into track i's joint in every frame of `local`.
  void apply(uint32_t i, const EncodedTrack& e, std::vector<DTransform>& local) const {
    const uint32_t sub = plan_.animated[i], j = sub / 3, s = sub % 3;
    for (uint32_t f = 0; f < frames_; ++f) {
      DTransform& t = local[size_t(f) * joints_ + j];
      if (s == kRotation)
        t.q = {e.decoded[0][f], e.decoded[1][f], e.decoded[2][f], e.decoded[3][f]};
      else if (s == kTranslation)
        t.t = {e.decoded[0][f], e.decoded[1][f], e.decoded[2][f]};
      else
        t.s = {e.decoded[0][f], e.decoded[1][f], e.decoded[2][f]};
    }
  }

  // Whether track i at `rate` keeps every joint of its subtree within bounds; on success the candidate's
  // object transforms are left in scratch_ and its encoding in candidate_.
  bool try_rate(uint32_t i, uint32_t rate, double budget = 1.0) {
    const uint32_t sub = plan_.animated[i], j = sub / 3;
    encode_track(plan_.sub[sub], sub % 3 == kRotation, target(i), frames_, rate, candidate_);
    const std::span<const uint32_t> tree = ctx_.hierarchy->subtree(j);
    const Metric& metric = *ctx_.metric;
    for (uint32_t f = 0; f < frames_; ++f) {
      const size_t at = size_t(f) * joints_;
      DTransform l = local_[at + j];
      const uint32_t s = sub % 3;
      if (s == kRotation)
        l.q = {candidate_.decoded[0][f], candidate_.decoded[1][f], candidate_.decoded[2][f], candidate_.decoded[3][f]};
      else if (s == kTranslation)
        l.t = {candidate_.decoded[0][f], candidate_.decoded[1][f], candidate_.decoded[2][f]};
      else
        l.s = {candidate_.decoded[0][f], candidate_.decoded[1][f], candidate_.decoded[2][f]};
      for (uint32_t k : tree) {
        // The subtree's root composes with its parent as decided; the rest with the candidate's objects.
        const int32_t p = parents_[k];
        const DTransform* parent = p < 0 ? nullptr : (k == j ? &object_[at + size_t(p)] : &scratch_[at + size_t(p)]);
        DTransform& o = scratch_[at + k];
        DTransform& lk = scratch_local_[at + k];
        lk = k == j ? l : local_[at + k];
        // A rotation not yet quantised (float) is modelled as what it will be: compensating its parent's error.
        if (compensate_ && k != j && parent && rate_of(k, kRotation) == kRateFloat)
          lk.q = reachable(k, stored_rotation(k, qmath::mul(conj(parent->q), raw_object_[at + k].q)));
        if (compensate_ && k != j && parent && rate_of(k, kTranslation) == kRateFloat)
          lk.t = reachable(k, stored_translation(k, local_position(*parent, raw_object_[at + k].t)));
        o = compose(parent, lift(k, lk), false);
        const std::span<const Metric::Point> points = metric.search_points(k);
        if (points.empty()) continue;
        const double limit = ctx_.threshold[k] * ctx_.threshold[k] * budget * budget;
        const Placement x = placement(o);
        const DVec3* r = &raw_point_[size_t(f) * points_ + ctx_.point_first[k]];
        for (size_t a = 0; a < points.size(); ++a)
          if (points[a].factor * points[a].factor * distance_sq(place(x, points[a]), r[a]) > limit) return false;
      }
    }
    last_try_ = i;
    return true;
  }

  // Adopts rate for track i (the last successful try_rate when it matches; otherwise re-evaluates).
  void set_rate(uint32_t i, uint32_t rate) {
    if (last_try_ != i || candidate_.rate != rate) {
      if (!try_rate(i, rate)) {
        // Higher rates of other tracks may be needed; keep the state consistent regardless.
        const uint32_t sub = plan_.animated[i];
        encode_track(plan_.sub[sub], sub % 3 == kRotation, target(i), frames_, rate, candidate_);
        apply(i, candidate_, local_);
        rate_[i] = rate;
        result_.tracks[i] = candidate_;
        recompute_subtree(plan_.animated[i] / 3);
        last_try_ = ~0u;
        return;
      }
    }
    apply(i, candidate_, local_);
    const uint32_t j = plan_.animated[i] / 3;
    for (uint32_t f = 0; f < frames_; ++f)
      for (uint32_t k : ctx_.hierarchy->subtree(j)) {
        object_[size_t(f) * joints_ + k] = scratch_[size_t(f) * joints_ + k];
        if (compensate_ && k != j && rate_of(k, kRotation) == kRateFloat)
          local_[size_t(f) * joints_ + k].q = scratch_local_[size_t(f) * joints_ + k].q;
        if (compensate_ && k != j && rate_of(k, kTranslation) == kRateFloat)
          local_[size_t(f) * joints_ + k].t = scratch_local_[size_t(f) * joints_ + k].t;
      }
    rate_[i] = rate;
    result_.tracks[i] = candidate_;
    last_try_ = ~0u;
  }

  void recompute_subtree(uint32_t j) {
    for (uint32_t f = 0; f < frames_; ++f) {
      const size_t at = size_t(f) * joints_;
      compose_joints(parents_, ctx_.hierarchy->subtree(j), [&](uint32_t k) { return lift(k, local_[at + k]); },
                     &object_[at], false);
    }
  }

  const SearchContext& ctx_;
  const Clip& clip_;
  const Plan& plan_;
  const std::vector<int32_t>& parents_;
  uint32_t joints_ = 0, first_ = 0, frames_ = 0;
  size_t points_ = 0;  // search points per frame, all joints
  BlockResult result_;
  std::vector<uint8_t> rate_;
  Workspace& ws_ = workspace();
  std::vector<DVec3>& raw_point_ = ws_.raw_point;  // frame-major: every joint's search points (ctx_.point_first)
  std::vector<DTransform>& local_ = ws_.local;     // frame-major, as below
  std::vector<DTransform>& object_ = ws_.object;
  std::vector<DTransform>& scratch_ = ws_.scratch;
  EncodedTrack candidate_;
  BlockSamples target_;
  bool compensate_ = false;
  std::vector<DTransform>& raw_object_ = ws_.raw_object;  // raw object poses
  std::vector<DTransform>& scratch_local_ = ws_.scratch_local;  // try_rate's locals
  uint32_t last_try_ = ~0u;
};

}  // namespace

BlockResult search_block(const SearchContext& ctx, uint32_t b, const std::vector<uint8_t>& floor) {
  BlockSearch s(ctx, b);
  return s.run(floor);
}

}  // namespace animz::offline::codec
