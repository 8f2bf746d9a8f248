// Scalar tracks (docs/scalar_tracks.md): classification (default 0, constant, animated), clip ranges, per-block
// bit rates chosen so every frame is within the track's precision, and the bytes of record 7 and of each block's
// scalar part (docs/FORMAT.md). Decoded with the runtime's arithmetic (detail/quantize.h), so what is checked here
// is what ScalarTracks plays.
#include <animz/runtime/detail/quantize.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codec.h"

namespace animz::offline::codec {

using namespace format;

namespace {

struct Bits {
  std::vector<uint8_t>& out;
  uint64_t bit;
  void put(uint32_t value, uint32_t bits) {
    for (uint32_t i = 0; i < bits; ++i, ++bit) {
      if ((bit >> 3) >= out.size()) out.push_back(0);
      if ((value >> i) & 1u) out[bit >> 3] |= uint8_t(1u << (bit & 7));
    }
  }
};

template <typename T>
void put(std::vector<uint8_t>& out, const T& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

struct TrackCode {
  uint32_t kind = kDefault;
  float value[kMaxScalarComponents] = {};  // constant
  float min[kMaxScalarComponents] = {}, extent[kMaxScalarComponents] = {};  // animated
};

// One animated track in one block at one rate: its 2-byte records, its samples, and whether every frame decodes
// within the precision.
struct BlockCode {
  uint8_t record[2 * kMaxScalarComponents] = {};
  std::vector<uint32_t> q;  // frame-major, components
  bool fits = true;
};

BlockCode encode(const ScalarTrack& t, const TrackCode& code, uint32_t first, uint32_t frames, uint32_t rate) {
  BlockCode out;
  const uint32_t n = t.components, bits = kBitRates[rate];
  out.q.assign(size_t(frames) * n, 0);
  for (uint32_t c = 0; c < n; ++c) {
    const float cmin = code.min[c], cext = code.extent[c];
    float lo = INFINITY, hi = -INFINITY;
    for (uint32_t f = 0; f < frames; ++f) {
      const float v = t.values[size_t(first + f) * n + c];
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    auto norm = [&](float v) { return cext > 0.0f ? std::clamp((double(v) - cmin) / double(cext), 0.0, 1.0) : 0.0; };
    detail::Affine a;
    if (rate == kRateFloat) {
      for (uint32_t f = 0; f < frames; ++f) std::memcpy(&out.q[size_t(f) * n + c], &t.values[size_t(first + f) * n + c], 4);
      continue;
    }
    if (rate == kRateConstant) {
      const uint32_t u = uint32_t(std::lround(0.5 * (norm(lo) + norm(hi)) * 65535.0));
      out.record[2 * c] = uint8_t(u & 0xff), out.record[2 * c + 1] = uint8_t(u >> 8);
      a = detail::constant_affine(cmin, cext);
      for (uint32_t f = 0; f < frames; ++f)
        out.fits &= std::fabs(detail::dequantize(a, u) - t.values[size_t(first + f) * n + c]) <= t.precision;
      continue;
    }
    // The block's range as a fraction of the clip's, rounded outward to 8 bits.
    int l = std::clamp(int(std::floor(norm(lo) * 255.0)), 0, 255), h = std::clamp(int(std::ceil(norm(hi) * 255.0)), 0, 255);
    if (h == l) {
      if (h < 255) ++h; else --l;
    }
    out.record[2 * c] = uint8_t(l), out.record[2 * c + 1] = uint8_t(h - l);
    a = detail::block_affine(cmin, cext, uint32_t(l), uint32_t(h - l), bits);
    const uint32_t levels = (1u << bits) - 1u;
    for (uint32_t f = 0; f < frames; ++f) {
      const float v = t.values[size_t(first + f) * n + c];
      uint32_t q = uint32_t(std::clamp(std::lround(a.scale > 0.0f ? (double(v) - a.offset) / a.scale : 0.0), 0l, long(levels)));
      for (uint32_t cand : {q - 1, q + 1})  // the integer whose float decoding is nearest
        if (cand <= levels && std::fabs(detail::dequantize(a, cand) - v) < std::fabs(detail::dequantize(a, q) - v)) q = cand;
      out.q[size_t(f) * n + c] = q;
      out.fits &= std::fabs(detail::dequantize(a, q) - v) <= t.precision;
    }
  }
  return out;
}

}  // namespace

void check_scalar_tracks(const Clip& clip, const std::string& what) {
  if (clip.scalars.size() > kMaxScalarTracks) throw Error(what + ": more than 65535 scalar tracks");
  for (const ScalarTrack& t : clip.scalars) {
    const std::string where = what + ": scalar track '" + t.name + "'";
    if (t.name.size() > 65535) throw Error(where + ": the name is longer than 65535 bytes");
    if (t.components < 1 || t.components > kMaxScalarComponents)
      throw Error(where + ": " + std::to_string(t.components) + " components (1 to 4)");
    if (!(t.precision > 0.0f) || !std::isfinite(t.precision)) throw Error(where + ": the precision must be positive and finite");
    if (t.values.size() != size_t(clip.frame_count) * t.components)
      throw Error(where + ": " + std::to_string(t.values.size()) + " values, expected frames x components = " +
                  std::to_string(size_t(clip.frame_count) * t.components));
    for (size_t i = 0; i < t.values.size(); ++i)
      if (!std::isfinite(t.values[i]))
        throw Error(where + ", frame " + std::to_string(i / t.components) + ": NaN or infinite value");
  }
}

ScalarParts encode_scalars(const Clip& clip, uint32_t blocks, uint32_t block_frames) {
  ScalarParts out;
  if (clip.scalars.empty()) return out;
  const uint32_t frames = clip.frame_count;
  std::vector<TrackCode> codes(clip.scalars.size());
  put(out.record, uint16_t(clip.scalars.size()));
  for (size_t i = 0; i < clip.scalars.size(); ++i) {
    const ScalarTrack& t = clip.scalars[i];
    TrackCode& code = codes[i];
    const uint32_t n = t.components;
    float lo[kMaxScalarComponents], hi[kMaxScalarComponents];
    bool zero = true, constant = true;
    for (uint32_t c = 0; c < n; ++c) {
      lo[c] = INFINITY, hi[c] = -INFINITY;
      for (uint32_t f = 0; f < frames; ++f) lo[c] = std::min(lo[c], t.values[size_t(f) * n + c]), hi[c] = std::max(hi[c], t.values[size_t(f) * n + c]);
      zero &= std::fabs(lo[c]) <= t.precision && std::fabs(hi[c]) <= t.precision;
      code.value[c] = float(0.5 * (double(lo[c]) + hi[c]));
      constant &= hi[c] - code.value[c] <= t.precision && code.value[c] - lo[c] <= t.precision;
      float ext = hi[c] - lo[c];
      while (lo[c] + ext < hi[c]) ext = std::nextafter(ext, INFINITY);
      code.min[c] = lo[c], code.extent[c] = ext;
    }
    code.kind = zero ? kDefault : constant ? kConstant : kAnimated;
    put(out.record, uint16_t(t.name.size()));
    out.record.insert(out.record.end(), t.name.begin(), t.name.end());
    put(out.record, uint8_t(n));
    put(out.record, uint8_t(code.kind));
    put(out.record, t.precision);
    for (uint32_t c = 0; c < n && code.kind == kConstant; ++c) put(out.record, code.value[c]);
    for (uint32_t c = 0; c < n && code.kind == kAnimated; ++c) put(out.record, code.min[c]), put(out.record, code.extent[c]);
  }
  // Each block: the lowest rate per animated track that keeps every frame within its precision (frames suffice:
  // a lerp of two errors within it stays within it, so every midpoint does too).
  out.parts.resize(blocks);
  for (uint32_t b = 0; b < blocks; ++b) {
    const uint32_t first = b * block_frames, count = std::min(block_frames, frames - first);
    std::vector<uint32_t> rates;
    std::vector<BlockCode> chosen;
    for (size_t i = 0; i < clip.scalars.size(); ++i) {
      if (codes[i].kind != kAnimated) continue;
      uint32_t rate = 0;
      BlockCode c = encode(clip.scalars[i], codes[i], first, count, rate);
      while (!c.fits && rate < kRateFloat) c = encode(clip.scalars[i], codes[i], first, count, ++rate);
      rates.push_back(rate);
      chosen.push_back(std::move(c));
    }
    std::vector<uint8_t>& part = out.parts[b];
    Bits header{part, 0};
    for (uint32_t r : rates) header.put(r, kRateBits);
    part.resize((header.bit + 7) / 8);
    for (size_t k = 0, i = 0; i < clip.scalars.size(); ++i)
      if (codes[i].kind == kAnimated) {
        part.insert(part.end(), chosen[k].record, chosen[k].record + 2 * clip.scalars[i].components);
        ++k;
      }
    Bits body{part, uint64_t(part.size()) * 8};
    for (size_t k = 0; k < chosen.size(); ++k)
      if (rates[k] != kRateConstant)
        for (uint32_t q : chosen[k].q) body.put(q, kBitRates[rates[k]]);
    part.resize((body.bit + 7) / 8);
  }
  return out;
}

}  // namespace animz::offline::codec
