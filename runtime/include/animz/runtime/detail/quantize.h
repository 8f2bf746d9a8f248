// animz runtime internals shared with the compressor: the arithmetic that turns stored integers back into
// floats. The compressor evaluates candidates with these same functions, so what it measures is bit for bit
// what the runtime plays. Every SIMD path repeats exactly these operations in this order.
#pragma once

#include <animz/runtime/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace animz::detail {

// value = offset + scale * q, for an integer sample q.
struct Affine {
  float offset = 0.0f;
  float scale = 0.0f;
};

inline constexpr float kInv255 = 1.0f / 255.0f;
inline constexpr float kInv65535 = 1.0f / 65535.0f;
// Version 2 stores a rotation component's clip range as two u16 codes: min = code * kRangeStep - 1 and
// extent = code * kRangeStep, with min code + extent code <= 65535 (the range stays inside [-1, 1]).
inline constexpr float kRangeStep = 2.0f / 65535.0f;
inline float rotation_range_min(uint32_t code) { return float(code) * kRangeStep - 1.0f; }
inline float rotation_range_extent(uint32_t code) { return float(code) * kRangeStep; }

// 1 / (2^bits - 1) for the quantised widths (1 to 16 bits), computed at compile time (the same correctly
// rounded quotient a run-time division gives).
inline constexpr float kInverseLevels[17] = {
    0.0f,           1.0f / 1.0f,     1.0f / 3.0f,     1.0f / 7.0f,     1.0f / 15.0f,    1.0f / 31.0f,
    1.0f / 63.0f,   1.0f / 127.0f,   1.0f / 255.0f,   1.0f / 511.0f,   1.0f / 1023.0f,  1.0f / 2047.0f,
    1.0f / 4095.0f, 1.0f / 8191.0f,  1.0f / 16383.0f, 1.0f / 32767.0f, 1.0f / 65535.0f};
inline float inverse_levels(uint32_t bits) { return kInverseLevels[bits]; }

// Width of a block's range for a component: the clip extent times the block's 8-bit extent.
inline float block_extent(float clip_extent, uint32_t extent_q) { return clip_extent * (float(extent_q) * kInv255); }

// The affine of an animated component in a block: the clip range narrowed by the block's 8-bit range, spread
// over 2^bits - 1 steps. With 0 bits the component sits at the middle of its block range.
inline Affine block_affine(float clip_min, float clip_extent, uint32_t min_q, uint32_t extent_q, uint32_t bits) {
  const float block_min = float(min_q) * kInv255;
  const float block_ext = float(extent_q) * kInv255;
  if (bits == 0) return {clip_min + clip_extent * (block_min + block_ext * 0.5f), 0.0f};
  return {clip_min + clip_extent * block_min, (clip_extent * block_ext) * inverse_levels(bits)};
}

// Bits of each of a sub-track's three stored components at a block's rate: the component with the widest
// block range gets the rate's bits and each halving of the range one bit less, so all three end up with about
// the same absolute precision, which is what the error metric sees. Derived from the stored ranges, so it
// costs no header bits. extents come from block_extent().
inline void component_bits(const float extent[3], uint32_t bits, uint32_t out[3]) {
  const float widest = std::max(extent[0], std::max(extent[1], extent[2]));
  const uint32_t w = std::bit_cast<uint32_t>(widest);
  for (int k = 0; k < 3; ++k) {
    if (!(extent[k] > 0.0f)) {
      out[k] = 0;
      continue;
    }
    // floor(log2(widest / extent)) from the exponent and mantissa fields: exact for normal floats, and a
    // fixed rule for the rest, the same on both sides; libm's ilogb would cost more than the samples.
    const uint32_t e = std::bit_cast<uint32_t>(extent[k]);
    const int shift = int(w >> 23) - int(e >> 23) - ((w & 0x7fffffu) < (e & 0x7fffffu) ? 1 : 0);
    out[k] = shift <= 0 ? bits : (bits > uint32_t(shift) ? bits - uint32_t(shift) : 0u);
  }
}

// The affine of a component constant within a block: a 16-bit value across the clip range.
inline Affine constant_affine(float clip_min, float clip_extent) { return {clip_min, clip_extent * kInv65535}; }

inline float dequantize(const Affine& a, uint32_t q) { return a.offset + a.scale * float(q); }

// The dropped (largest, hence non-negative) component of a unit quaternion from the other three.
inline float rebuild_component(float a, float b, float c) {
  const float d = 1.0f - a * a - b * b - c * c;
  return d > 0.0f ? std::sqrt(d) : 0.0f;
}

// A rotation from its three kept components (in x, y, z, w order, skipping `dropped`).
inline void rebuild_rotation(const float kept[3], uint32_t dropped, float out[4]) {
  uint32_t k = 0;
  for (uint32_t c = 0; c < 4; ++c)
    if (c != dropped) out[c] = kept[k++];
  out[dropped] = rebuild_component(kept[0], kept[1], kept[2]);
}

// Reads `bits` (<= 32) bits at bit position `pos`, LSB first, from data of `size` bytes. The caller has checked
// that pos + bits <= size * 8.
inline uint32_t read_bits(const uint8_t* data, uint64_t size, uint64_t pos, uint32_t bits) {
  static_assert(std::endian::native == std::endian::little, "the bit stream is read with little-endian loads");
  const uint64_t byte = pos >> 3;
  uint64_t word = 0;
  if (byte + 8 <= size)
    std::memcpy(&word, data + byte, 8);
  else
    std::memcpy(&word, data + byte, size_t(size - byte));
  word >>= (pos & 7u);
  return bits == 32 ? uint32_t(word) : uint32_t(word & ((1ull << bits) - 1ull));
}

}  // namespace animz::detail
