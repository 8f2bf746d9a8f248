// The lossy source played through animz::streaming, for the panel's resident-block and miss counters.
#include "compressed_source.h"

#include <animz/streaming/player.h>
#include <animz/streaming/streamer.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace animz::view {

namespace {

using namespace animz::streaming;
using Status = animz::streaming::Status;  // not animz::Status: the streamer's calls report these

class StreamedPoseSource final : public PoseSource {
 public:
  StreamedPoseSource(std::vector<std::byte> bytes, const std::string& path, const Clip& clip, std::string label,
                     bool wait)
      : size_(bytes.size()), label_(std::move(label)), wait_(wait), joints_(clip.joint_count()) {
    exact_ = decode_source(bytes, clip, label_);
    StreamError error;
    check(streamer_.start({}, &error), error, "start");
    std::unique_ptr<Source> source;
    if (path.empty()) source = memory_source(std::move(bytes));
    else check(open_streamed_file(path, source, &error), error, "open");
    check(streamer_.open_clip(std::move(source), clip_, &error), error, "open_clip");
    PlayerOptions options;
    options.looping = Looping::Clamp;  // the viewer wraps its own time; the player follows it
    if (!clip_->view().has_skeleton()) options.rest_pose = clip.skeleton.rest;
    check(streamer_.create_player(*clip_, options, player_, &error), error, "create_player");
  }

  void sample(double t, Transform* local) override {
    // Small steps play (so the player prefetches ahead in the direction of play); jumps seek.
    const double step = t - player_->time();
    if (std::fabs(step) > 0.5) {
      player_->seek(t);
    } else {
      player_->set_speed(step < 0.0 ? -1.0f : 1.0f);
      player_->update(std::fabs(step));
    }
    for (int i = 0; wait_ && !player_->ready() && i < 4000; ++i) {  // at most ~2 s
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      player_->update(0.0);
    }
    // NotReady (or a failed block) still writes the held pose: draw it, count the miss.
    player_->sample(std::span<Transform>(local, joints_));
  }

  std::string label() const override { return label_ + ", streamed"; }
  uint64_t size_bytes() const override { return size_; }
  std::vector<float> block_bit_rates() const override { return exact_->block_bit_rates(); }
  uint32_t block_frames() const override { return exact_->block_frames(); }
  StreamStats stream_stats() const override {
    const PlayerCounters& c = player_->counters();
    return {true, c.resident_blocks, clip_->view().block_count(), c.misses};
  }
  PoseSource& analysis() override { return *exact_; }
  // The Player holds decoded transforms only: scalar tracks come from the same bytes, decoded directly.
  void sample_scalars(double t, float* out) override { exact_->sample_scalars(t, out); }

 private:
  void check(Status s, const StreamError& error, const char* what) const {
    if (s != Status::Ok) throw Error(label_ + ": streaming " + what + ": " + (error.message[0] ? error.message : describe(s)));
  }

  uint64_t size_;
  std::string label_;
  bool wait_;
  uint32_t joints_;
  std::unique_ptr<PoseSource> exact_;  // the same bytes through ClipSampler, for analysis
  // Declared in this order so that the player goes before the streamer that owns its ring.
  Streamer streamer_;
  StreamClip* clip_ = nullptr;
  std::unique_ptr<Player> player_;
};

}  // namespace

std::unique_ptr<PoseSource> stream_source(std::vector<std::byte> bytes, const std::string& path, const Clip& clip,
                                          std::string label, bool wait_for_blocks) {
  return std::make_unique<StreamedPoseSource>(std::move(bytes), path, clip, std::move(label), wait_for_blocks);
}

}  // namespace animz::view
