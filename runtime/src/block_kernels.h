// The inner loops of block decoding: one animated sub-track at a time, scalar, SSE2 and AVX2. All three
// perform the same float operations in the same order (see detail/quantize.h), so they agree bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace animz::kernels {

struct BlockInput {
  const uint8_t* data;
  size_t size;
  uint32_t frames;
};

struct TrackInput {
  uint32_t bits[3];      // per stored component per frame; 32 = raw float32
  bool constant;         // one value for the block: affine offsets hold it
  uint32_t dropped;      // rebuilt rotation component (3 = w), unused for translation and scale
  bool rotation;
  uint64_t bit;          // first sample bit
  const float* affine;   // 3 x (offset, scale)
};

// Writes frames [first, end) of the track into dst (4 x 16 floats, component-major).
void decode_track_scalar(const BlockInput& in, const TrackInput& t, uint32_t first, uint32_t end, float* dst);
void decode_track_sse2(const BlockInput& in, const TrackInput& t, float* dst);
void decode_track_avx2(const BlockInput& in, const TrackInput& t, float* dst);

// Bits per frame, and the bit offset of stored component k within a frame.
inline uint32_t stride(const TrackInput& t) { return t.bits[0] + t.bits[1] + t.bits[2]; }
inline uint32_t prefix(const TrackInput& t, uint32_t k) { return k == 0 ? 0 : k == 1 ? t.bits[0] : t.bits[0] + t.bits[1]; }

// The component slot that kept component k of a track goes to.
inline uint32_t slot(const TrackInput& t, uint32_t k) { return t.rotation && k >= t.dropped ? k + 1 : k; }

}  // namespace animz::kernels
