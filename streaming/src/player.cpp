#include <animz/streaming/player.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "internal.h"

namespace animz::streaming {

using namespace detail;

namespace {

// to = from (the same size): a clip of scalar tracks only has an empty pose, whose null data memcpy may not take.
template <typename T>
void copy(std::span<T> to, std::span<const T> from) {
  if (!to.empty()) std::memcpy(to.data(), from.data(), to.size() * sizeof(T));
}
template <typename T>
void copy(std::vector<T>& to, std::span<T> from) {
  copy(std::span<T>(to), std::span<const T>(from));
}
template <typename T>
void copy(std::span<T> to, const std::vector<T>& from) {
  copy(to, std::span<const T>(from));
}

}  // namespace

Player::~Player() {
  if (streamer_) streamer_->destroy_player(*this);
}

void Player::update(double dt) {
  if (dt > 0.0 && std::isfinite(dt)) {
    time_ += dt * double(speed_);
    // The update interval the window plans for: a running mean, but never more than this update's dt, so one
    // long frame (a hitch) does not make the window skip the blocks the following normal frames need.
    dt_mean_ += (dt - dt_mean_) * 0.125;
    dt_estimate_ = std::min(dt, dt_mean_);
  }
  if (looping_ == Looping::Clamp) time_ = std::clamp(time_, 0.0, end_time_);
  refresh(false);
}

void Player::seek(double t) {
  time_ = std::isfinite(t) ? t : 0.0;
  if (looping_ == Looping::Clamp) time_ = std::clamp(time_, 0.0, end_time_);
  primed_ = false;
  // A seek is a fresh start for blocks that failed for good.
  for (uint32_t i = 0; i < ring_count_; ++i) ring_->slots[i].retries = 0;
  refresh(true);
}

void Player::add_window(uint32_t block, int64_t due) {
  for (uint32_t i = 0; i < window_count_; ++i)
    if (window_[i] == block) return;
  if (window_count_ < ring_count_) {
    window_[window_count_] = block;
    due_[window_count_] = due;
    ++window_count_;
  }
}

// The blocks the next poses need, soonest first: the one or two blocks of the current pose (due now), then the
// blocks under the predicted sample positions in the play direction. At up to 16 frames per update that is each
// following block in turn; faster, the positions skip blocks no pose will land in. Deadlines follow from the
// distance in frames and the speed.
void Player::plan(const SamplePoint& p, int64_t now) {
  window_count_ = 0;
  const ClipView& v = clip_->view();
  const uint32_t frames = v.frame_count();
  const float rate = v.sample_rate();
  add_window(clip_->view().block_of(p.frame_a), now);
  add_window(clip_->view().block_of(p.frame_b), now);
  const double pace = std::fabs(double(speed_)) * double(rate);  // frames per second
  const double dir = speed_ < 0.0f ? -1.0 : 1.0;
  const double step = pace * dt_estimate_;  // frames between two updates
  const double u0 = time_ * double(rate);
  double u = u0;
  for (uint32_t k = 0; window_count_ < ring_count_ && k < 4 * ring_count_; ++k) {
    const SamplePoint q = locate(frames, rate, u / double(rate), looping_, Rounding::None);
    const double pos = double(q.frame_a) + double(q.alpha);
    const uint32_t block = clip_->view().block_of(q.frame_a);
    const double edge = dir > 0.0 ? std::min(double((block + 1) * v.block_frames()), double(frames)) - pos
                                  : pos - double(v.block_first_frame(block));
    u += dir * std::max(step, edge + 1e-3);  // at least into the next block
    if (looping_ == Looping::Clamp && (u < 0.0 || u > double(frames - 1))) break;  // the end block is in already
    const SamplePoint r = locate(frames, rate, u / double(rate), looping_, rounding_);
    const int64_t due = pace > 0.0 ? now + int64_t(std::min((u - u0) * dir / pace, 3600.0) * 1e9)
                                   : now + int64_t(k + 1) * 1000000000;  // paused: in order, not urgent
    add_window(clip_->view().block_of(r.frame_a), due);
    add_window(clip_->view().block_of(r.frame_b), due);
  }
}

bool Player::request(uint32_t index, uint32_t block, int64_t due) {
  Slot& s = ring_->slots[index];
  const uint32_t ticket = ticket_of(s.word.load(std::memory_order_relaxed)) + 1;
  s.block = block;
  s.reported = false;
  // Release: our last reads of the old buffer happen before a worker may write the new block into it.
  s.word.store(pack(ticket, kQueued), std::memory_order_release);
  if (!streamer_->submit(Request{&s, clip_, block, ticket, due, now_ns()})) {
    s.word.store(pack(ticket, kFree), std::memory_order_relaxed);  // nobody saw this ticket
    s.block = BlockBuffer::kNoBlock;
    streamer_->queue_full.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ++counters_.requests;
  return true;
}

void Player::emit(EventKind kind, Status status, uint32_t block, const char* message) const {
  const StreamerOptions& o = streamer_->options;
  if (!o.on_event) return;
  Event e;
  e.kind = kind;
  e.status = status;
  e.player = this;
  e.clip = clip_;
  e.block = block;
  e.time = time_;
  e.message = message;
  o.on_event(e, o.event_user);
}

void Player::refresh(bool force) {
  const ClipView& v = clip_->view();
  const SamplePoint p = locate(v.frame_count(), v.sample_rate(), time_, looping_, rounding_);
  const uint32_t ba = clip_->view().block_of(p.frame_a), bb = clip_->view().block_of(p.frame_b);
  // Fast path: same blocks, same speed, all resident (beyond 16 frames per update the window also depends on dt).
  if (!force && settled_ && ba == settled_a_ && bb == settled_b_ && speed_ == settled_speed_ &&
      std::fabs(double(speed_)) * double(v.sample_rate()) * dt_estimate_ <= double(clip_->view().block_frames()))
    return;
  const int64_t now = now_ns();
  // Collect what the streamer finished: report each failure once.
  uint32_t resident = 0;
  for (uint32_t i = 0; i < ring_count_; ++i) {
    const uint32_t st = state_of(ring_->slots[i].word.load(std::memory_order_acquire));
    resident += st == kReady;
    if (st == kFailed) report(i);
  }
  counters_.resident_blocks = resident;

  plan(p, now);
  for (uint32_t i = 0; i < ring_count_; ++i) keep_[i] = 0;
  for (uint32_t w = 0; w < window_count_; ++w) {
    holder_[w] = -1;
    for (uint32_t i = 0; i < ring_count_; ++i) {
      const Slot& s = ring_->slots[i];
      if (s.block == window_[w] && state_of(s.word.load(std::memory_order_relaxed)) != kFree) {
        holder_[w] = int32_t(i);
        keep_[i] = 1;
        break;
      }
    }
  }
  // Cancel requests for blocks the window no longer wants (after a seek, a reversal, a speed change).
  for (uint32_t i = 0; i < ring_count_; ++i) {
    if (keep_[i]) continue;
    Slot& s = ring_->slots[i];
    uint64_t w = s.word.load(std::memory_order_acquire);
    const uint32_t st = state_of(w);
    if ((st == kQueued || st == kReading || st == kRead) &&
        s.word.compare_exchange_strong(w, pack(ticket_of(w), kFree), std::memory_order_acq_rel)) {
      s.block = BlockBuffer::kNoBlock;
      streamer_->cancelled.fetch_add(1, std::memory_order_relaxed);
    }
  }
  // Request what is missing, soonest first, into slots the window does not need.
  for (uint32_t w = 0; w < window_count_; ++w) {
    if (holder_[w] >= 0) {
      Slot& s = ring_->slots[holder_[w]];
      if (state_of(s.word.load(std::memory_order_acquire)) == kFailed && s.retries < max_retries_) {
        ++s.retries;
        request(uint32_t(holder_[w]), window_[w], due_[w]);
      }
      continue;
    }
    int32_t victim = -1;
    for (uint32_t pass = 0; pass < 2 && victim < 0; ++pass)
      for (uint32_t i = 0; i < ring_count_; ++i) {
        if (keep_[i]) continue;
        const uint32_t st = state_of(ring_->slots[i].word.load(std::memory_order_acquire));
        // Free slots first, then slots holding a block the window has passed.
        if (pass == 0 ? st == kFree : (st == kReady || st == kFailed)) {
          victim = int32_t(i);
          break;
        }
      }
    if (victim < 0) break;  // the rest are being read or decoded: try again next update
    keep_[victim] = 1;
    holder_[w] = victim;
    ring_->slots[victim].retries = 0;
    request(uint32_t(victim), window_[w], due_[w]);
  }
  bool settled = true;
  for (uint32_t w = 0; w < window_count_ && settled; ++w)
    settled = holder_[w] >= 0 &&
              state_of(ring_->slots[holder_[w]].word.load(std::memory_order_acquire)) == kReady &&
              ring_->slots[holder_[w]].block == window_[w];
  settled_ = settled;
  settled_a_ = ba;
  settled_b_ = bb;
  settled_speed_ = speed_;
}

// A failed slot's error, reported once: counters, last_error(), the event.
void Player::report(uint32_t index) {
  Slot& s = ring_->slots[index];
  if (s.reported) return;
  s.reported = true;
  ++counters_.failures;
  last_error_ = *s.error;
  emit(EventKind::BlockFailed, s.error->status, s.block, s.error->message);
}

const Slot* Player::find(uint32_t block, int32_t* failed) const {
  for (uint32_t i = 0; i < ring_count_; ++i) {
    const Slot& s = ring_->slots[i];
    if (s.block != block) continue;
    const uint32_t st = state_of(s.word.load(std::memory_order_acquire));
    if (st == kReady) return &s;
    if (st == kFailed && s.retries >= max_retries_ && failed) *failed = int32_t(i);
    return nullptr;
  }
  return nullptr;
}

bool Player::ready() const {
  const ClipView& v = clip_->view();
  const SamplePoint p = locate(v.frame_count(), v.sample_rate(), time_, looping_, rounding_);
  return find(clip_->view().block_of(p.frame_a), nullptr) && find(clip_->view().block_of(p.frame_b), nullptr);
}

Status Player::sample(std::span<Transform> out) { return sample(out, {}, false); }

Status Player::sample(std::span<Transform> out, std::span<float> scalars) { return sample(out, scalars, true); }

Status Player::sample(std::span<Transform> out, std::span<float> scalars, bool with_scalars) {
  if (out.size() != held_.size() || (with_scalars && scalars.size() != held_scalars_.size()))
    return Status::BadArgument;
  ++counters_.samples;
  const ClipView& v = clip_->view();
  // Exactly ClipSampler::sample: the same locate() and Sampler over buffers decoded by the same decoder (and for
  // scalar tracks ScalarTracks::sample over the same block bytes).
  const SamplePoint p = locate(v.frame_count(), v.sample_rate(), time_, looping_, rounding_);
  int32_t failed = -1;
  const uint32_t ba = clip_->view().block_of(p.frame_a), bb = clip_->view().block_of(p.frame_b);
  const Slot* a = find(ba, &failed);
  const Slot* b = a && bb == ba ? a : find(bb, &failed);
  animz::Status scalar_status = animz::Status::Ok;
  if (a && b && sampler_->sample(p, a->buffer, b->buffer, out) == animz::Status::Ok &&
      (!with_scalars || (scalar_status = clip_->scalars_.sample(p, a->bytes, b->bytes, scalars)) == animz::Status::Ok)) {
    copy(held_, out);
    if (with_scalars) copy(held_scalars_, scalars);
    primed_ = true;
    if (missing_) {
      missing_ = false;
      emit(EventKind::Recovered, Status::Ok, ba, "");
    }
    return Status::Ok;
  }
  copy(out, held_);
  if (with_scalars) copy(scalars, held_scalars_);
  Status failure = Status::NotReady;
  if (failed >= 0) {  // failed for good: the status says why (reported here if update() has not yet)
    report(uint32_t(failed));
    failure = ring_->slots[failed].error->status;
  } else if (scalar_status != animz::Status::Ok) {  // resident blocks whose scalar part is corrupt stay so
    failure = from_runtime(scalar_status);
  }
  ++counters_.misses;
  if (!primed_) ++counters_.startup_misses;
  streamer_->misses.fetch_add(1, std::memory_order_relaxed);
  if (!missing_) {
    missing_ = true;
    emit(EventKind::Miss, failure, a ? bb : ba,
         failure == Status::NotReady            ? "block not resident yet"
         : scalar_status != animz::Status::Ok ? "the block's scalar tracks do not fit in it"
                                                : last_error_.message);
  }
  return failure;
}

Status CrowdJob::run() {
  if (!validate()) return Status::BadArgument;
  misses = 0;
  for (size_t i = 0; i < players.size(); ++i) {
    players[i]->update(dt);
    if (!outputs.empty() && players[i]->sample(outputs[i]) != Status::Ok) ++misses;
  }
  return Status::Ok;
}

}  // namespace animz::streaming
