// animz streaming: a player per playing clip. It owns a ring of decoded blocks, asks the streamer for the blocks
// its next poses will need (in its play direction, far enough ahead for its speed), and samples poses with the
// runtime's locate() and Sampler, so a pose equals ClipSampler::sample at the same time bit for bit.
//
// Late-block policy: sample() never waits. When a pose needs a block that is not resident yet (or that failed),
// the player writes its last good pose instead (before its first good pose: the clip's base pose, i.e. its rest
// pose with the constant tracks applied), returns NotReady (or the failure's status), counts a miss and reports
// the start of each run of misses through the streamer's event callback.
#pragma once

#include <animz/runtime/sampler.h>
#include <animz/streaming/streamer.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace animz::streaming {

namespace detail {
struct Ring;
struct Slot;
}

inline constexpr uint32_t kMaxRingBlocks = 32;

struct PlayerOptions {
  uint32_t ring_blocks = 4;             // N decoded blocks: 2 (the two blocks around a boundary) to kMaxRingBlocks
  Looping looping = Looping::Wrap;      // as ClipSampler::sample
  Rounding rounding = Rounding::None;
  double start_time = 0.0;              // seconds
  float speed = 1.0f;                   // clip seconds per second of update(); negative plays backwards
  double update_interval = 1.0 / 60.0;  // expected seconds between updates, until update() measures it; it sets
                                        // how far apart the blocks of the next poses are at high speeds
  uint32_t max_retries = 2;             // re-reads of a block that failed before the player gives up on it
                                        // (until the next seek)
  std::span<const Transform> rest_pose = {};  // the engine's bind pose (joint_count entries), else the clip's own
};

// One player's counters. Plain numbers, updated by the player's own thread only.
struct PlayerCounters {
  uint64_t samples = 0;         // sample() calls
  uint64_t misses = 0;          // of them, poses held (block late or failed)
  uint64_t startup_misses = 0;  // of the misses, those before the first good pose after creation or a seek
  uint64_t requests = 0;        // block requests sent to the streamer
  uint64_t failures = 0;        // blocks that came back failed
  uint32_t resident_blocks = 0; // ring slots holding a decoded block at the last update
};

class Player {
 public:
  // Cancels the player's queued requests and returns its ring to the streamer. If a worker is decoding into the
  // ring right now, waits for that one block (microseconds); never waits for I/O.
  ~Player();
  Player(const Player&) = delete;
  Player& operator=(const Player&) = delete;

  // Advances the time by dt * speed() (dt: seconds of wall time, >= 0; Clamp stops at the clip's ends, Wrap
  // runs on), collects blocks that finished or failed, and requests the blocks the next poses need. Never
  // blocks, locks or allocates. Cost: O(ring_blocks) plus one clock read.
  void update(double dt);

  // Jumps to time t (seconds) and requests its blocks at once. O(1) through the block index: the block is
  // frame / 16. Requests for blocks no longer needed are cancelled. Cost: as update().
  void seek(double t);

  // The pose at time() (joint_count transforms, local space): Ok with the exact pose; NotReady when a block is not
  // resident yet, or the failure's status (IoError, Truncated, ChecksumMismatch, Corrupt) when it failed for
  // good; in both cases out gets the held pose (see the policy above). BadArgument if out has the wrong size.
  // Never blocks, locks or allocates. Cost: O(joints) plus a copy of the pose.
  Status sample(std::span<Transform> out);
  // The same, and the clip's scalar tracks at the same time into scalars (clip().scalar_tracks().value_count()
  // floats, as ScalarTracks::sample writes them, bit for bit), from the same blocks: both fresh or both held (the
  // held values start at 0, the tracks' default); Corrupt (and the held pose and values) when the blocks are
  // resident but their scalar part is corrupt. BadArgument if either span has the wrong size. Never blocks,
  // locks or allocates. Cost: as sample(out), plus ScalarTracks::sample's.
  Status sample(std::span<Transform> out, std::span<float> scalars);

  // Whether sample() would return a fresh pose now. Cost: O(ring_blocks).
  bool ready() const;

  void set_speed(float speed) { speed_ = speed; }
  float speed() const { return speed_; }
  double time() const { return time_; }
  Looping looping() const { return looping_; }
  Rounding rounding() const { return rounding_; }
  uint32_t ring_blocks() const { return ring_count_; }
  const StreamClip& clip() const { return *clip_; }
  const PlayerCounters& counters() const { return counters_; }
  // The last block failure this player saw (Ok if none).
  const StreamError& last_error() const { return last_error_; }
  // The pose sample() writes when it cannot give a fresh one.
  std::span<const Transform> held_pose() const { return held_; }
  std::span<const float> held_scalars() const { return held_scalars_; }

 private:
  friend class Streamer;
  friend struct Streamer::Impl;
  Player() = default;

  void refresh(bool force);
  Status sample(std::span<Transform> out, std::span<float> scalars, bool with_scalars);
  void plan(const SamplePoint& p, int64_t now);
  void add_window(uint32_t block, int64_t due);
  bool request(uint32_t slot, uint32_t block, int64_t due);
  const detail::Slot* find(uint32_t block, int32_t* failed) const;
  void report(uint32_t slot);
  void emit(EventKind kind, Status status, uint32_t block, const char* message) const;

  Streamer::Impl* streamer_ = nullptr;
  StreamClip* clip_ = nullptr;
  detail::Ring* ring_ = nullptr;
  uint32_t ring_count_ = 0;
  const Sampler* sampler_ = nullptr;
  std::unique_ptr<Sampler> own_sampler_;  // only with a custom rest pose
  std::vector<Transform> held_;
  std::vector<float> held_scalars_;
  // Scratch for refresh(): the window of blocks wanted, when each is due, which slot has it.
  std::array<uint32_t, kMaxRingBlocks> window_{};
  std::array<int64_t, kMaxRingBlocks> due_{};
  std::array<int32_t, kMaxRingBlocks> holder_{};
  std::array<uint8_t, kMaxRingBlocks> keep_{};
  uint32_t window_count_ = 0;
  // The last full refresh: its current blocks and speed, and whether every window block was then resident. While
  // these hold, nothing can change without this thread (a Ready slot is only rewritten by its owner), so update()
  // stops after one locate().
  uint32_t settled_a_ = BlockBuffer::kNoBlock, settled_b_ = BlockBuffer::kNoBlock;
  float settled_speed_ = 0.0f;
  bool settled_ = false;
  double time_ = 0.0, end_time_ = 0.0, dt_estimate_ = 1.0 / 60.0, dt_mean_ = 1.0 / 60.0;
  float speed_ = 1.0f;
  Looping looping_ = Looping::Wrap;
  Rounding rounding_ = Rounding::None;
  uint32_t max_retries_ = 2;
  bool primed_ = false;   // a good pose since creation or the last seek
  bool missing_ = false;  // in a run of misses
  PlayerCounters counters_;
  StreamError last_error_;
};

// An ozz-style job over a crowd: updates every player by dt and samples it into its output. Players are
// independent, so a game splits a crowd into several jobs, one per thread.
struct CrowdJob {
  std::span<Player* const> players;
  double dt = 0.0;
  // One pose per player, or empty to update without sampling.
  std::span<const std::span<Transform>> outputs;
  // Filled by run(): poses that were held this time.
  uint32_t misses = 0;

  // Whether outputs is empty or has one span per player. Cost: O(1).
  bool validate() const { return outputs.empty() || outputs.size() == players.size(); }
  // Updates (and samples) every player. BadArgument if !validate(). Cost: the players' update + sample.
  Status run();
};

}  // namespace animz::streaming
