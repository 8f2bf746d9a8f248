// animz runtime: the simplest way to play a clip held in memory. A Decoder, a Sampler and two block buffers;
// for streaming from disk with prefetching see streaming/.
#pragma once

#include <animz/runtime/sampler.h>

namespace animz {

class ClipSampler {
 public:
  // The view must hold the whole file; the sampler keeps a copy of the view (Decoder::init), so only the
  // file's bytes must outlive it, and the sampler may be moved. Allocates two block buffers.
  Status init(const ClipView& clip, const DecoderOptions& options = {}, std::span<const Transform> rest_pose = {});

  // Playback: the pose at t, decoding whole blocks and keeping the last two, so playing forward or backward
  // decodes each block once. Cost: O(joints) per pose plus one block decode per ClipView::block_frames() frames.
  Status sample(double t, Looping looping, Rounding rounding, std::span<Transform> out);
  Status sample_joint(double t, Looping looping, uint32_t joint, Transform& out);

  // Random access: decodes only the one or two frames t needs, straight into out (Sampler::sample_block).
  // Cost: O(animated sub-tracks) to read the block's rates and ranges, plus 2 frames of samples. Playback
  // after a seek decodes whole blocks again.
  Status seek(double t, Looping looping, Rounding rounding, std::span<Transform> out);
  // One joint at a random time: the block's rates and ranges, then that joint's sub-tracks only.
  Status seek_joint(double t, Looping looping, uint32_t joint, Transform& out);

  const ClipView& clip() const { return decoder_.clip(); }
  Decoder& decoder() { return decoder_; }
  const Sampler& sampler() const { return sampler_; }

 private:
  Status load(uint32_t frame, const BlockBuffer*& out);
  // The buffers holding frame_a and frame_b (the same one when a block holds both).
  Status load(uint32_t frame_a, const BlockBuffer*& a, const BlockBuffer*& b, uint32_t frame_b);

  Decoder decoder_;
  Sampler sampler_;
  BlockBuffer buffers_[2];
  uint32_t victim_ = 0;
};

}  // namespace animz
