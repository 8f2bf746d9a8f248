#include <animz/runtime/detail/quantize.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codec.h"

namespace animz::offline::codec {

using namespace format;

void prepare_rotation(const Quat* frames, uint32_t count, bool drop_largest, BlockSamples& out) {
  uint32_t best = 3;
  if (drop_largest) {
    float best_min = -1.0f;
    for (uint32_t c = 0; c < 4; ++c) {
      float m = 2.0f;
      for (uint32_t f = 0; f < count; ++f) m = std::min(m, std::fabs((&frames[f].x)[c]));
      if (m > best_min) best_min = m, best = c;
    }
  }
  out.dropped = best;
  for (uint32_t f = 0; f < count; ++f) {
    const float* q = &frames[f].x;
    const float sign = q[best] < 0.0f ? -1.0f : 1.0f;
    for (uint32_t c = 0; c < 4; ++c) out.v[c][f] = sign * q[c];
  }
}

namespace {

// The components a sub-track stores, in order, and their clip range indices.
uint32_t kept_component(bool rotation, uint32_t dropped, uint32_t k) { return rotation && k >= dropped ? k + 1 : k; }

}  // namespace

void encode_track(const TrackPlan& sub, bool rotation, const BlockSamples& s, uint32_t frames, uint32_t rate,
                  EncodedTrack& out) {
  // Only what the rate leaves unwritten is cleared: the record and widths (the samples past `frames` are never read).
  out.rate = rate;
  std::fill(std::begin(out.bits), std::end(out.bits), uint8_t(0));
  std::fill(std::begin(out.record), std::end(out.record), uint8_t(0));
  uint32_t comp[3];
  float vmin[3], vmax[3];
  for (uint32_t k = 0; k < 3; ++k) {
    comp[k] = kept_component(rotation, s.dropped, k);
    vmin[k] = vmax[k] = s.v[comp[k]][0];
    for (uint32_t f = 1; f < frames; ++f)
      vmin[k] = std::min(vmin[k], s.v[comp[k]][f]), vmax[k] = std::max(vmax[k], s.v[comp[k]][f]);
  }
  // Normalised against the clip range, in double so the outward rounding below is exact.
  auto norm = [&](uint32_t k, float v) {
    const float cext = sub.range_extent[comp[k]];
    return cext > 0.0f ? (double(v) - sub.range_min[comp[k]]) / double(cext) : 0.0;
  };
  if (rate == kRateFloat) {
    for (uint32_t k = 0; k < 3; ++k) {
      out.bits[k] = 32;
      for (uint32_t f = 0; f < frames; ++f) {
        std::memcpy(&out.q[f * 3 + k], &s.v[comp[k]][f], 4);
        out.decoded[comp[k]][f] = s.v[comp[k]][f];
      }
    }
  } else if (rate == kRateConstant) {
    for (uint32_t k = 0; k < 3; ++k) {
      const double mid = std::clamp(0.5 * (norm(k, vmin[k]) + norm(k, vmax[k])), 0.0, 1.0);
      const uint32_t u = uint32_t(std::lround(mid * 65535.0));
      out.record[2 * k] = uint8_t(u & 0xff);
      out.record[2 * k + 1] = uint8_t(u >> 8);
      const float v = detail::dequantize(detail::constant_affine(sub.range_min[comp[k]], sub.range_extent[comp[k]]), u);
      for (uint32_t f = 0; f < frames; ++f) out.decoded[comp[k]][f] = v;
    }
  } else {
    // Block ranges, rounded outward to 8 bits so every sample still normalises into [0, 1].
    float extent[3];
    for (uint32_t k = 0; k < 3; ++k) {
      int lo = std::clamp(int(std::floor(std::clamp(norm(k, vmin[k]), 0.0, 1.0) * 255.0)), 0, 255);
      int hi = std::clamp(int(std::ceil(std::clamp(norm(k, vmax[k]), 0.0, 1.0) * 255.0)), 0, 255);
      if (hi == lo) {  // a zero extent could not hold the rounding of the minimum
        if (hi < 255) ++hi; else --lo;
      }
      out.record[2 * k] = uint8_t(lo);
      out.record[2 * k + 1] = uint8_t(hi - lo);
      extent[k] = detail::block_extent(sub.range_extent[comp[k]], uint32_t(hi - lo));
    }
    uint32_t bits[3];
    detail::component_bits(extent, kBitRates[rate], bits);
    for (uint32_t k = 0; k < 3; ++k) {
      out.bits[k] = uint8_t(bits[k]);
      const detail::Affine a = detail::block_affine(sub.range_min[comp[k]], sub.range_extent[comp[k]], out.record[2 * k],
                                                    out.record[2 * k + 1], bits[k]);
      const uint32_t levels = bits[k] ? (1u << bits[k]) - 1u : 0u;
      for (uint32_t f = 0; f < frames; ++f) {
        const float v = s.v[comp[k]][f];
        const double qd = a.scale > 0.0f ? (double(v) - a.offset) / a.scale : 0.0;
        uint32_t q = uint32_t(std::clamp(std::lround(qd), 0l, long(levels)));
        // Keep the integer whose decoded value is nearest, as float arithmetic decodes it.
        float best = std::fabs(detail::dequantize(a, q) - v);
        for (uint32_t cand : {q - 1, q + 1})
          if (cand <= levels) {
            const float e = std::fabs(detail::dequantize(a, cand) - v);
            if (e < best) best = e, q = cand;
          }
        out.q[f * 3 + k] = q;
        out.decoded[comp[k]][f] = detail::dequantize(a, q);
      }
    }
  }
  if (rotation) {
    const uint32_t w = s.dropped;
    for (uint32_t f = 0; f < frames; ++f)
      out.decoded[w][f] = detail::rebuild_component(out.decoded[comp[0]][f], out.decoded[comp[1]][f], out.decoded[comp[2]][f]);
  }
}

namespace {

struct BitWriter {
  std::vector<uint8_t>& out;
  uint64_t bit = 0;
  // The low `bits` bits of value, least significant first, a byte at a time.
  void put(uint32_t value, uint32_t bits) {
    if (bits == 0) return;
    const uint64_t end = bit + bits;
    if (((end + 7) >> 3) > out.size()) out.resize((end + 7) >> 3, 0);
    uint64_t v = (uint64_t(value) & ((uint64_t(1) << bits) - 1)) << (bit & 7);
    for (size_t at = bit >> 3; v; ++at, v >>= 8) out[at] |= uint8_t(v);
    bit = end;
  }
};

}  // namespace

std::vector<uint8_t> write_block(const Plan& plan, uint32_t frames, const std::vector<EncodedTrack>& tracks,
                                 const std::vector<BlockSamples>& samples) {
  std::vector<uint8_t> out;
  BitWriter header{out};
  for (const EncodedTrack& t : tracks) header.put(t.rate, kRateBits);
  if (plan.flags & kFlagDropLargest)
    for (size_t i = 0; i < tracks.size(); ++i)
      if (plan.animated[i] % 3 == kRotation) header.put(samples[i].dropped, 2);
  out.resize((header.bit + 7) / 8);
  for (const EncodedTrack& t : tracks) out.insert(out.end(), t.record, t.record + kRangeRecordBytes);
  BitWriter body{out, uint64_t(out.size()) * 8};
  for (const EncodedTrack& t : tracks) {
    if (t.rate == kRateConstant) continue;
    for (uint32_t i = 0; i < frames * 3; ++i) body.put(t.q[i], t.bits[i % 3]);
  }
  out.resize((body.bit + 7) / 8);
  return out;
}

void rotation_clip_range(float lo, float hi, TrackPlan& sub, uint32_t c) {
  using detail::rotation_range_extent;
  using detail::rotation_range_min;
  int64_t qmin = std::clamp<int64_t>(int64_t(std::floor((double(lo) + 1.0) / detail::kRangeStep)), 0, 65535);
  while (qmin > 0 && rotation_range_min(uint32_t(qmin)) > lo) --qmin;
  while (qmin < 65535 && rotation_range_min(uint32_t(qmin + 1)) <= lo) ++qmin;
  const float min = rotation_range_min(uint32_t(qmin));
  int64_t qext = std::clamp<int64_t>(int64_t(std::ceil((double(hi) - min) / detail::kRangeStep)), 0, 65535 - qmin);
  while (qext > 0 && min + rotation_range_extent(uint32_t(qext - 1)) >= hi) --qext;
  while (qext < 65535 - qmin && min + rotation_range_extent(uint32_t(qext)) < hi) ++qext;
  sub.range_code[c][0] = uint16_t(qmin);
  sub.range_code[c][1] = uint16_t(qext);
  sub.range_min[c] = min;
  sub.range_extent[c] = rotation_range_extent(uint32_t(qext));
}

}  // namespace animz::offline::codec
