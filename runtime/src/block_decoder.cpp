#include <animz/runtime/block_decoder.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/quantize.h>

#include <cstring>

#include "block_kernels.h"
#include "byte_io.h"

namespace animz {

using namespace format;

void BlockBuffer::reserve(const ClipView& clip) {
  data_.assign(size_t(clip.animated_count()) * kTrackFloats, 0.0f);
  clear();
}

Isa best_isa() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return Isa::Avx2;
  return Isa::Sse2;
#else
  return Isa::Scalar;
#endif
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::Auto: return "auto";
    case Isa::Scalar: return "scalar";
    case Isa::Sse2: return "sse2";
    case Isa::Avx2: return "avx2";
  }
  return "?";
}

Status Decoder::init(const ClipView& clip, const DecoderOptions& options) {
  clip_ = &clip;
  options_ = options;
  const Isa best = best_isa();
  isa_ = options.isa == Isa::Auto ? best : options.isa;
  if (isa_ == Isa::Avx2 && best != Isa::Avx2) return Status::BadArgument;
  if (isa_ == Isa::Sse2 && best == Isa::Scalar) return Status::BadArgument;
  const uint32_t n = clip.animated_count();
  tracks_.resize(n);
  if (Status s = clip.animated_tracks(tracks_); s != Status::Ok) return s;
  verified_.assign(clip.block_count(), 0);
  rate_.assign(n, 0);
  dropped_.assign(n, 0);
  bit_.assign(n, 0);
  bits_.assign(size_t(n) * 3, 0);
  // Per clip: the block header's size and every track's clip range, gathered so parse() reads them in order.
  uint32_t rotations = 0;
  for (const AnimatedTrack& t : tracks_) rotations += t.sub_track == kRotation;
  const uint64_t header_bits = uint64_t(n) * kRateBits + (clip.flags() & kFlagDropLargest ? uint64_t(rotations) * 2 : 0);
  header_bytes_ = uint32_t((header_bits + 7) / 8);
  clip_ranges_.assign(size_t(n) * 8, 0.0f);
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < tracks_[i].range_components; ++c)
      clip.clip_range(tracks_[i].clip_range + c, clip_ranges_[size_t(i) * 8 + 2 * c], clip_ranges_[size_t(i) * 8 + 2 * c + 1]);
  affine_.assign(size_t(n) * 6, 0.0f);
  return Status::Ok;
}

// Reads block b's rates and ranges into the per-track state, checking that every sample lies inside the block.
Status Decoder::parse(uint32_t b, std::span<const std::byte> bytes) {
  if (!clip_ || b >= clip_->block_count()) return Status::BadArgument;
  const BlockRange range = clip_->block_range(b);
  if (bytes.size() != range.size) return Status::BadArgument;
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
  if (options_.verify_checksums && !verified_[b]) {
    if (checksum(p, bytes.size()) != range.checksum) return Status::ChecksumMismatch;
    verified_[b] = 1;
  }
  const uint32_t n = uint32_t(tracks_.size());
  const bool drop_largest = clip_->flags() & kFlagDropLargest;
  const uint64_t ranges = header_bytes_;
  uint64_t bit = (ranges + uint64_t(n) * kRangeRecordBytes) * 8;
  if (bit > uint64_t(bytes.size()) * 8) return Status::Corrupt;
  const uint32_t frames = clip_->block_frames(b);
  uint64_t drop_bit = uint64_t(n) * kRateBits;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t rate = (p[i >> 1] >> ((i & 1u) * 4)) & 0xfu;
    const AnimatedTrack& t = tracks_[i];
    uint32_t dropped = 3;
    if (t.sub_track == kRotation && drop_largest) {
      dropped = (p[drop_bit >> 3] >> (drop_bit & 7u)) & 3u;  // 2-bit fields never straddle a byte
      drop_bit += 2;
    }
    rate_[i] = uint8_t(rate);
    dropped_[i] = uint8_t(dropped);
    bit_[i] = bit;
    // The clip ranges of the three stored components skip the dropped one.
    const uint8_t* rec = p + ranges + uint64_t(i) * kRangeRecordBytes;
    float mn[3], ext[3], width[3];
    const float* range = &clip_ranges_[size_t(i) * 8];
    for (uint32_t k = 0; k < 3; ++k) {
      const uint32_t c = t.range_components == 4 && k >= dropped ? k + 1 : k;
      mn[k] = range[2 * c];
      ext[k] = range[2 * c + 1];
      width[k] = detail::block_extent(ext[k], rec[2 * k + 1]);
    }
    uint32_t bits[3] = {32, 32, 32};
    if (rate == kRateConstant) bits[0] = bits[1] = bits[2] = 0;
    else if (rate != kRateFloat) detail::component_bits(width, kBitRates[rate], bits);
    float* affine = &affine_[size_t(i) * 6];
    for (uint32_t k = 0; k < 3; ++k) {
      bits_[size_t(i) * 3 + k] = uint8_t(bits[k]);
      detail::Affine a;
      if (rate == kRateConstant)
        a = {detail::dequantize(detail::constant_affine(mn[k], ext[k]), uint32_t(rec[2 * k]) | (uint32_t(rec[2 * k + 1]) << 8)), 0.0f};
      else if (rate != kRateFloat)
        a = detail::block_affine(mn[k], ext[k], rec[2 * k], rec[2 * k + 1], bits[k]);
      affine[2 * k] = a.offset;
      affine[2 * k + 1] = a.scale;
    }
    bit += uint64_t(frames) * (bits[0] + bits[1] + bits[2]);
  }
  if (bit > uint64_t(bytes.size()) * 8) return Status::Corrupt;
  return Status::Ok;
}

Status Decoder::decode_block(uint32_t b, std::span<const std::byte> bytes, BlockBuffer& out) {
  if (Status s = parse(b, bytes); s != Status::Ok) return s;
  if (out.capacity_tracks() < tracks_.size()) return Status::BadArgument;
  const uint32_t frames = clip_->block_frames(b);
  const kernels::BlockInput in{reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), frames};
  for (uint32_t i = 0; i < tracks_.size(); ++i) {
    const kernels::TrackInput t = kernels::TrackInput{{bits_[i * 3], bits_[i * 3 + 1], bits_[i * 3 + 2]}, rate_[i] == kRateConstant, dropped_[i],
                            tracks_[i].sub_track == kRotation, bit_[i], &affine_[size_t(i) * 6]};
    float* dst = out.track(i);
    if (isa_ == Isa::Avx2)
      kernels::decode_track_avx2(in, t, dst);
    else if (isa_ == Isa::Sse2)
      kernels::decode_track_sse2(in, t, dst);
    else
      kernels::decode_track_scalar(in, t, 0, frames, dst);
  }
  out.block_ = b;
  out.valid_ = (1u << frames) - 1u;
  return Status::Ok;
}

Status Decoder::decode_frames(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, uint32_t count,
                              BlockBuffer& out) {
  if (Status s = parse(b, bytes); s != Status::Ok) return s;
  const uint32_t frames = clip_->block_frames(b);
  if (count == 0 || count > 2 || frame >= frames || frame + count > frames) return Status::BadArgument;
  if (out.capacity_tracks() < tracks_.size()) return Status::BadArgument;
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
  const uint64_t size = bytes.size();
  // One or two frames of every track: the generic kernels' per-track setup would cost more than the reads.
  for (uint32_t i = 0; i < tracks_.size(); ++i) {
    const uint8_t* bits = &bits_[size_t(i) * 3];
    const float* affine = &affine_[size_t(i) * 6];
    const uint32_t stride = uint32_t(bits[0]) + bits[1] + bits[2];
    const bool rotation = tracks_[i].sub_track == kRotation;
    const uint32_t dropped = dropped_[i];
    float* dst = out.track(i);
    uint64_t at = bit_[i] + uint64_t(frame) * stride;
    for (uint32_t f = frame; f < frame + count; ++f, at += stride) {
      float v[3];
      uint64_t pos = at;
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t w = bits[k];
        if (w == 0 || rate_[i] == kRateConstant) {
          v[k] = affine[2 * k];
        } else if (w == 32) {
          const uint32_t u = detail::read_bits(p, size, pos, 32);
          std::memcpy(&v[k], &u, 4);
        } else {
          v[k] = detail::dequantize({affine[2 * k], affine[2 * k + 1]}, detail::read_bits(p, size, pos, w));
        }
        pos += w;
      }
      const uint32_t s1 = rotation && dropped <= 0 ? 1 : 0, s2 = rotation && dropped <= 1 ? 2 : 1,
                     s3 = rotation && dropped <= 2 ? 3 : 2;
      dst[s1 * 16 + f] = v[0];
      dst[s2 * 16 + f] = v[1];
      dst[s3 * 16 + f] = v[2];
      if (rotation) dst[dropped * 16 + f] = detail::rebuild_component(v[0], v[1], v[2]);
    }
  }
  if (out.block_ != b) out.valid_ = 0;
  out.block_ = b;
  out.valid_ |= ((1u << count) - 1u) << frame;
  return Status::Ok;
}

Status Decoder::block_rates(uint32_t b, std::span<const std::byte> bytes, std::span<uint8_t> rates) {
  if (rates.size() != tracks_.size()) return Status::BadArgument;
  if (Status s = parse(b, bytes); s != Status::Ok) return s;
  if (!rates.empty()) std::memcpy(rates.data(), rate_.data(), rates.size());  // no animated track: both are null
  return Status::Ok;
}

}  // namespace animz
