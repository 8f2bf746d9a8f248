// animz runtime: the simplest way to play a clip held in memory. A Decoder, a Sampler and two block buffers;
// for streaming from disk with prefetching see streaming/.
#pragma once

#include <animz/runtime/sampler.h>

namespace animz {

class ClipSampler {
 public:
  // The view must hold the whole file; the sampler keeps a copy of the view (Decoder::init), so only the
  // file's bytes must outlive it, and the sampler may be moved. Allocates two block buffers.
  // `write` says which sub-tracks every pose call writes (PoseWrite::Stored: only the ones the clip stores; the
  // engine keeps its bind pose in the output for the rest).
  Status init(const ClipView& clip, const DecoderOptions& options = {}, std::span<const Transform> rest_pose = {},
              PoseWrite write = PoseWrite::All);

  // Playback: the pose at t, decoding whole blocks and keeping the last two, so playing forward or backward
  // decodes each block once. Cost: O(joints) per pose plus one block decode per ClipView::block_frames() frames.
  // A clip with nothing animated costs only the base-pose copy (Sampler::sample_still), and nothing with
  // PoseWrite::Stored when every sub-track is at the bind pose.
  Status sample(double t, Looping looping, Rounding rounding, std::span<Transform> out);
  Status sample_joint(double t, Looping looping, uint32_t joint, Transform& out);

  // Random access: decodes only the one or two frames t needs, straight into out (Sampler::sample_block).
  // Cost: O(animated sub-tracks) to read the block's rates and ranges, plus 2 frames of samples. Playback
  // after a seek decodes whole blocks again.
  Status seek(double t, Looping looping, Rounding rounding, std::span<Transform> out);
  // One joint at a random time: the block's rates and ranges, then that joint's sub-tracks only.
  Status seek_joint(double t, Looping looping, uint32_t joint, Transform& out);

  // Empties the two block buffers (their memory stays): the next sample() decodes its blocks again, as the
  // first one after init() does. A few stores; the decoder's state (checksums verified, the last header parsed)
  // is kept. For benchmarks that count every block decode of a pass, and for tools that want a cold start.
  void evict_blocks() {
    for (BlockBuffer& b : buffers_) b.clear();
    victim_ = 0;
  }

  const ClipView& clip() const { return decoder_.clip(); }
  Decoder& decoder() { return decoder_; }
  const Sampler& sampler() const { return sampler_; }

 private:
  bool whole(const BlockBuffer& b, uint32_t frame) const;
  Status load(uint32_t frame, const BlockBuffer*& out);
  // The buffers holding frame_a and frame_b (the same one when a block holds both).
  Status load(uint32_t frame_a, const BlockBuffer*& a, const BlockBuffer*& b, uint32_t frame_b);

  Decoder decoder_;
  Sampler sampler_;
  // A clip with nothing animated whose blocks (empty, as the writer makes them) all pass their checksums: every
  // call writes the still pose straight away, as decoding its blocks could not fail or change it.
  bool still_ = false;
  // init() succeeded: the buffers are reserved for the clip the sampler was built for, so a pose skips
  // Sampler::sample's checks of their layout (it still checks that they hold its frames). The decoder cannot
  // break that: it decodes only into buffers of its own clip's layout.
  bool ready_ = false;
  BlockBuffer buffers_[2];
  uint32_t victim_ = 0;
};

}  // namespace animz
