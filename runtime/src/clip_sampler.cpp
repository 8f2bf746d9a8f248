#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_sampler.h>

namespace animz {

Status ClipSampler::init(const ClipView& clip, const DecoderOptions& options, std::span<const Transform> rest_pose,
                         PoseWrite write) {
  still_ = ready_ = false;
  if (clip.size() < clip.file_size()) return Status::BadArgument;
  if (Status s = decoder_.init(clip, options); s != Status::Ok) return s;
  if (Status s = sampler_.init(clip, rest_pose, options.isa, write); s != Status::Ok) return s;
  for (BlockBuffer& b : buffers_) b.reserve(clip);
  // Nothing animated: blocks hold no samples, so the only way a pose could fail is a block's checksum. Checked
  // here once (the writer's blocks are empty: no cost); if one fails, the calls take the usual path and report it
  // for the times that need that block, as they would for any clip.
  still_ = clip.animated_count() == 0;
  for (uint32_t b = 0; still_ && options.verify_checksums && b < clip.block_count(); ++b) {
    const std::span<const std::byte> bytes = clip.block_bytes(b);
    still_ = checksum(bytes.data(), bytes.size()) == clip.block_range(b).checksum;
  }
  ready_ = true;
  return Status::Ok;
}

// Whether b holds frame in its block decoded whole (a seek leaves single frames in the buffers).
inline bool ClipSampler::whole(const BlockBuffer& b, uint32_t frame) const {
  return b.holds(frame) && b.valid_frames() == BlockBuffer::frame_mask(0, clip().block_frames(b.block()));
}

Status ClipSampler::load(uint32_t frame, const BlockBuffer*& out) {
  for (uint32_t i = 0; i < 2; ++i) {
    const BlockBuffer& b = buffers_[i];
    if (whole(b, frame)) {
      victim_ = i ^ 1u;  // never evict the block just used: a pose may need it and the next one together
      out = &b;
      return Status::Ok;
    }
  }
  BlockBuffer& b = buffers_[victim_];
  victim_ ^= 1u;
  const uint32_t block = clip().block_of(frame);
  if (Status s = decoder_.decode_block(block, b); s != Status::Ok) {
    b.clear();
    return s;
  }
  out = &b;
  return Status::Ok;
}

// Inline, with the most common pose first: both frames in the block the last pose used (the loop in
// load(frame) would find it too, and leave victim_ as it is). At most one buffer holds a block whole.
inline Status ClipSampler::load(uint32_t frame_a, const BlockBuffer*& a, const BlockBuffer*& b, uint32_t frame_b) {
  const BlockBuffer& last = buffers_[victim_ ^ 1u];
  if (whole(last, frame_a) && last.holds(frame_b)) {
    a = b = &last;
    return Status::Ok;
  }
  if (Status s = load(frame_a, a); s != Status::Ok) return s;
  if (a->holds(frame_b)) {  // most poses: both frames in one block
    b = a;
    return Status::Ok;
  }
  return load(frame_b, b);
}

Status ClipSampler::sample(double t, Looping looping, Rounding rounding, std::span<Transform> out) {
  if (still_) return sampler_.sample_still(out);
  const SamplePoint p = locate(clip().frame_count(), clip().sample_rate(), t, looping, rounding);
  const BlockBuffer *a = nullptr, *b = nullptr;
  if (Status s = load(p.frame_a, a, b, p.frame_b); s != Status::Ok) return s;
  if (!ready_ || out.size() != sampler_.base_pose().size() || !a->holds(p.frame_a) || !b->holds(p.frame_b))
    return sampler_.sample(p, *a, *b, out);  // its checks say what is wrong
  sampler_.blend(p.frame_a, p.frame_b, p.alpha, *a, *b, out);
  return Status::Ok;
}

Status ClipSampler::sample_joint(double t, Looping looping, uint32_t joint, Transform& out) {
  if (still_) return sampler_.sample_still_joint(joint, out);
  const SamplePoint p = locate(clip().frame_count(), clip().sample_rate(), t, looping);
  const BlockBuffer *a = nullptr, *b = nullptr;
  if (Status s = load(p.frame_a, a, b, p.frame_b); s != Status::Ok) return s;
  return sampler_.sample_joint(p, *a, *b, joint, out);
}

Status ClipSampler::seek(double t, Looping looping, Rounding rounding, std::span<Transform> out) {
  if (still_) return sampler_.sample_still(out);
  const SamplePoint p = locate(clip().frame_count(), clip().sample_rate(), t, looping, rounding);
  const uint32_t ba = clip().block_of(p.frame_a), bb = clip().block_of(p.frame_b);
  if (ba == bb && p.frame_b >= p.frame_a) return sampler_.sample_block(decoder_, ba, clip().block_bytes(ba), p, out);
  // The two frames lie in neighbouring blocks (or, wrapping, the last and the first): one frame of each.
  Status s;
  const uint32_t fa = p.frame_a - clip().block_first_frame(ba), fb = p.frame_b - clip().block_first_frame(bb);
  buffers_[0].clear();
  buffers_[1].clear();
  if ((s = decoder_.decode_frames(ba, clip().block_bytes(ba), fa, 1, buffers_[0])) != Status::Ok) return s;
  if ((s = decoder_.decode_frames(bb, clip().block_bytes(bb), fb, 1, buffers_[1])) != Status::Ok) return s;
  return sampler_.sample(p, buffers_[0], buffers_[1], out);
}

Status ClipSampler::seek_joint(double t, Looping looping, uint32_t joint, Transform& out) {
  if (still_) return sampler_.sample_still_joint(joint, out);
  const SamplePoint p = locate(clip().frame_count(), clip().sample_rate(), t, looping);
  const uint32_t ba = clip().block_of(p.frame_a), bb = clip().block_of(p.frame_b);
  if (ba == bb && p.frame_b >= p.frame_a)
    return sampler_.sample_block_joint(decoder_, ba, clip().block_bytes(ba), p, joint, out);
  return sample_joint(t, looping, joint, out);
}

}  // namespace animz
