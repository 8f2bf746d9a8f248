#include <animz/runtime/detail/quantize.h>
#include <animz/runtime/scalar_tracks.h>

#include <cmath>
#include <cstring>

#include "byte_io.h"

namespace animz {

using namespace format;
using io::load;

Status ScalarTracks::init(const ClipView& clip) {
  clip_ = &clip;
  tracks_.clear();
  ranges_.clear();
  range_first_.clear();
  animated_ = animated_components_ = values_ = block_offsets_ = 0;
  const std::span<const std::byte> r = clip.scalar_record();
  if (r.empty()) return clip.track_type() == kScalarsOnly ? Status::Corrupt : Status::Ok;
  const std::byte* p = r.data();
  const uint64_t size = r.size();
  uint64_t at = 2;
  if (size < at) return Status::Corrupt;
  const uint32_t count = load<uint16_t>(p);
  if (count == 0) return Status::Corrupt;
  tracks_.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    if (at + 2 > size) return Status::Corrupt;
    const uint32_t len = load<uint16_t>(p + at);
    at += 2;
    if (at + len + 6 > size) return Status::Corrupt;
    ScalarTrackInfo t;
    t.name = {reinterpret_cast<const char*>(p + at), len};
    at += len;
    t.components = load<uint8_t>(p + at);
    const uint32_t kind = load<uint8_t>(p + at + 1);
    t.precision = load<float>(p + at + 2);
    at += 6;
    if (t.components < 1 || t.components > kMaxScalarComponents || kind > kAnimated) return Status::Corrupt;
    if (!(t.precision > 0.0f) || !std::isfinite(t.precision)) return Status::Corrupt;
    t.kind = TrackKind(kind);
    t.first = values_;
    values_ += t.components;
    range_first_.push_back(uint32_t(ranges_.size()));
    const uint32_t floats = kind == kAnimated ? 2 * t.components : kind == kConstant ? t.components : 0;
    if (at + uint64_t(floats) * 4 > size) return Status::Corrupt;
    for (uint32_t k = 0; k < floats; ++k) {
      const float x = load<float>(p + at + k * 4);
      if (!std::isfinite(x) || (kind == kAnimated && k % 2 == 1 && x < 0.0f)) return Status::Corrupt;
      ranges_.push_back(x);
    }
    at += uint64_t(floats) * 4;
    animated_ += kind == kAnimated;
    animated_components_ += kind == kAnimated ? t.components : 0;
    tracks_.push_back(t);
  }
  if (at + uint64_t(clip.block_count()) * 4 != size) return Status::Corrupt;
  block_offsets_ = uint32_t(at);
  for (uint32_t b = 0; b < clip.block_count(); ++b)
    if (load<uint32_t>(p + at + b * 4) > clip.block_range(b).size) return Status::Corrupt;
  return Status::Ok;
}

Status ScalarTracks::decode_frame(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, float* out, bool blend,
                                  float alpha) const {
  if (bytes.size() != clip_->block_range(b).size) return Status::BadArgument;
  const uint32_t start = load<uint32_t>(clip_->scalar_record().data() + block_offsets_ + b * 4);
  const uint8_t* blk = reinterpret_cast<const uint8_t*>(bytes.data()) + start;
  const uint64_t size = bytes.size() - start;  // init() checked start <= the block's size
  const uint32_t frames = clip_->block_frames(b);
  // Rates (4 bits per animated track), then 2 bytes per animated component, then the samples.
  const uint64_t rates_bytes = (uint64_t(animated_) * kRateBits + 7) / 8;
  uint64_t records = rates_bytes;
  uint64_t bit = (records + uint64_t(animated_components_) * 2) * 8;
  if (bit > size * 8) return Status::Corrupt;
  // The samples must end inside the block before any is read.
  uint64_t end = bit;
  for (uint32_t i = 0, a = 0; i < tracks_.size(); ++i) {
    if (tracks_[i].kind != kAnimated) continue;
    const uint32_t rate = (blk[a / 2] >> ((a % 2) * 4)) & 0xfu;
    end += uint64_t(kBitRates[rate]) * tracks_[i].components * frames;
    ++a;
  }
  if (end > size * 8) return Status::Corrupt;
  for (uint32_t i = 0, a = 0; i < tracks_.size(); ++i) {
    const ScalarTrackInfo& t = tracks_[i];
    const float* range = ranges_.data() + range_first_[i];
    float* o = out + t.first;
    auto put = [&](uint32_t c, float v) { o[c] = blend ? o[c] + (v - o[c]) * alpha : v; };
    if (t.kind != kAnimated) {  // default: 0; constant: its value (the same at both frames)
      if (!blend)
        for (uint32_t c = 0; c < t.components; ++c) o[c] = t.kind == kConstant ? range[c] : 0.0f;
      continue;
    }
    const uint32_t rate = (blk[a / 2] >> ((a % 2) * 4)) & 0xfu, bits = kBitRates[rate];
    ++a;
    const uint8_t* rec = blk + records;
    records += uint64_t(t.components) * 2;
    const uint64_t at = bit + uint64_t(frame) * t.components * bits;
    for (uint32_t c = 0; c < t.components; ++c) {
      const float min = range[2 * c], extent = range[2 * c + 1];
      if (rate == kRateConstant) {
        put(c, detail::dequantize(detail::constant_affine(min, extent), uint32_t(rec[2 * c]) | uint32_t(rec[2 * c + 1]) << 8));
      } else {
        const uint32_t q = detail::read_bits(blk, size, at + uint64_t(c) * bits, bits);
        if (rate == kRateFloat) {
          float v;
          std::memcpy(&v, &q, 4);
          put(c, v + 0.0f);  // a NaN decodes as the CPU's default NaN, as in transform blocks
        } else {
          put(c, detail::dequantize(detail::block_affine(min, extent, rec[2 * c], rec[2 * c + 1], bits), q));
        }
      }
    }
    bit += uint64_t(bits) * t.components * frames;
  }
  return Status::Ok;
}

Status ScalarTracks::sample(const SamplePoint& p, std::span<const std::byte> block_a, std::span<const std::byte> block_b,
                            std::span<float> out) const {
  if (!clip_ || out.size() != values_ || p.frame_a >= clip_->frame_count() || p.frame_b >= clip_->frame_count())
    return Status::BadArgument;
  if (tracks_.empty()) return Status::Ok;
  const uint32_t ba = clip_->block_of(p.frame_a), bb = clip_->block_of(p.frame_b);
  // Frame a into out, then frame b blended in: out + (b - out) * alpha, as the sampler lerps translations.
  Status s = decode_frame(ba, block_a, p.frame_a - clip_->block_first_frame(ba), out.data(), false, 0.0f);
  if (s == Status::Ok && p.frame_b != p.frame_a && p.alpha != 0.0f)
    s = decode_frame(bb, block_b, p.frame_b - clip_->block_first_frame(bb), out.data(), true, p.alpha);
  return s;
}

Status ScalarTracks::sample(double t, Looping looping, Rounding rounding, std::span<float> out) const {
  if (!clip_) return Status::BadArgument;
  const SamplePoint p = locate(clip_->frame_count(), clip_->sample_rate(), t, looping, rounding);
  const std::span<const std::byte> a = clip_->block_bytes(clip_->block_of(p.frame_a));
  const std::span<const std::byte> b = clip_->block_bytes(clip_->block_of(p.frame_b));
  if (clip_->block_range(clip_->block_of(p.frame_a)).size != 0 && a.empty()) return Status::BadArgument;
  return sample(p, a, b, out);
}

}  // namespace animz
