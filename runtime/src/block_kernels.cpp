#include "block_kernels.h"

#include <animz/runtime/detail/quantize.h>

#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ANIMZ_X86 1
#endif

namespace animz::kernels {

namespace {

inline float bits_to_float(uint32_t u) {
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

void rebuild_scalar(const TrackInput& t, uint32_t first, uint32_t end, float* dst) {
  const float* a = dst + slot(t, 0) * 16;
  const float* b = dst + slot(t, 1) * 16;
  const float* c = dst + slot(t, 2) * 16;
  float* w = dst + t.dropped * 16;
  for (uint32_t f = first; f < end; ++f) w[f] = detail::rebuild_component(a[f], b[f], c[f]);
}

}  // namespace

void decode_track_scalar(const BlockInput& in, const TrackInput& t, uint32_t first, uint32_t end, float* dst) {
  const uint64_t step = stride(t);
  for (uint32_t k = 0; k < 3; ++k) {
    float* out = dst + slot(t, k) * 16;
    const detail::Affine a{t.affine[2 * k], t.affine[2 * k + 1]};
    const uint32_t bits = t.bits[k];
    const uint64_t start = t.bit + prefix(t, k);
    if (t.constant || bits == 0) {
      for (uint32_t f = first; f < end; ++f) out[f] = a.offset;
    } else if (bits == 32) {
      for (uint32_t f = first; f < end; ++f) out[f] = bits_to_float(detail::read_bits(in.data, in.size, start + f * step, 32));
    } else {
      for (uint32_t f = first; f < end; ++f)
        out[f] = detail::dequantize(a, detail::read_bits(in.data, in.size, start + f * step, bits));
    }
  }
  if (t.rotation) rebuild_scalar(t, first, end, dst);
}

#ifdef ANIMZ_X86

void decode_track_sse2(const BlockInput& in, const TrackInput& t, float* dst) {
  if (t.constant || t.bits[0] == 32) return decode_track_scalar(in, t, 0, in.frames, dst);
  const uint32_t whole = in.frames & ~3u;
  const uint64_t step = stride(t);
  for (uint32_t k = 0; k < 3; ++k) {
    float* out = dst + slot(t, k) * 16;
    const __m128 offset = _mm_set1_ps(t.affine[2 * k]), scale = _mm_set1_ps(t.affine[2 * k + 1]);
    const uint32_t bits = t.bits[k];
    const uint64_t start = t.bit + prefix(t, k);
    for (uint32_t f = 0; f < whole; f += 4) {
      int32_t q[4];
      for (uint32_t l = 0; l < 4; ++l)
        q[l] = bits ? int32_t(detail::read_bits(in.data, in.size, start + (f + l) * step, bits)) : 0;
      // Built from registers: a 16-byte reload of four 4-byte stores would stall on store forwarding.
      const __m128 v = _mm_add_ps(offset, _mm_mul_ps(scale, _mm_cvtepi32_ps(_mm_setr_epi32(q[0], q[1], q[2], q[3]))));
      _mm_storeu_ps(out + f, v);
    }
  }
  if (whole < in.frames) decode_track_scalar(in, t, whole, in.frames, dst);  // the tail, rebuilt there too
  if (!t.rotation) return;
  const __m128 one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
  const float* a = dst + slot(t, 0) * 16;
  const float* b = dst + slot(t, 1) * 16;
  const float* c = dst + slot(t, 2) * 16;
  float* w = dst + t.dropped * 16;
  for (uint32_t f = 0; f < whole; f += 4) {
    const __m128 x = _mm_loadu_ps(a + f), y = _mm_loadu_ps(b + f), z = _mm_loadu_ps(c + f);
    const __m128 d = _mm_sub_ps(_mm_sub_ps(_mm_sub_ps(one, _mm_mul_ps(x, x)), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
    _mm_storeu_ps(w + f, _mm_sqrt_ps(_mm_max_ps(d, zero)));
  }
}

__attribute__((target("avx2"))) void decode_track_avx2(const BlockInput& in, const TrackInput& t, float* dst) {
  // A 32-bit gather reads 4 bytes at each sample's first byte; the block's last samples fall back to scalar.
  const uint32_t step = stride(t);
  const uint64_t last_byte = (t.bit + uint64_t(in.frames) * step) >> 3;
  if (t.constant || t.bits[0] == 32 || last_byte + 4 > in.size) return decode_track_scalar(in, t, 0, in.frames, dst);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const auto* bytes = reinterpret_cast<const int*>(in.data);
  for (uint32_t k = 0; k < 3; ++k) {
    float* out = dst + slot(t, k) * 16;
    const __m256 offset = _mm256_set1_ps(t.affine[2 * k]), scale = _mm256_set1_ps(t.affine[2 * k + 1]);
    const uint32_t bits = t.bits[k];
    if (bits == 0) {
      for (uint32_t f = 0; f < in.frames; ++f) out[f] = t.affine[2 * k];
      continue;
    }
    const __m256i mask = _mm256_set1_epi32(int32_t((1u << bits) - 1u));
    const int32_t base = int32_t(t.bit + prefix(t, k));  // blocks are far below 2^31 bits
    for (uint32_t f = 0; f < in.frames; f += 8) {
      const __m256i frame = _mm256_add_epi32(lane, _mm256_set1_epi32(int32_t(f)));
      const __m256i pos = _mm256_add_epi32(_mm256_set1_epi32(base), _mm256_mullo_epi32(frame, _mm256_set1_epi32(int32_t(step))));
      const __m256i live = _mm256_cmpgt_epi32(_mm256_set1_epi32(int32_t(in.frames)), frame);
      const __m256i word = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), bytes, _mm256_srli_epi32(pos, 3), live, 1);
      const __m256i q = _mm256_and_si256(_mm256_srlv_epi32(word, _mm256_and_si256(pos, _mm256_set1_epi32(7))), mask);
      const __m256 v = _mm256_add_ps(offset, _mm256_mul_ps(scale, _mm256_cvtepi32_ps(q)));
      if (f + 8 <= in.frames) {
        _mm256_storeu_ps(out + f, v);
      } else {
        alignas(32) float tmp[8];
        _mm256_store_ps(tmp, v);
        std::memcpy(out + f, tmp, (in.frames - f) * sizeof(float));
      }
    }
  }
  if (!t.rotation) return;
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const float* a = dst + slot(t, 0) * 16;
  const float* b = dst + slot(t, 1) * 16;
  const float* c = dst + slot(t, 2) * 16;
  float* w = dst + t.dropped * 16;
  uint32_t f = 0;
  for (; f + 8 <= in.frames; f += 8) {
    const __m256 x = _mm256_loadu_ps(a + f), y = _mm256_loadu_ps(b + f), z = _mm256_loadu_ps(c + f);
    const __m256 d =
        _mm256_sub_ps(_mm256_sub_ps(_mm256_sub_ps(one, _mm256_mul_ps(x, x)), _mm256_mul_ps(y, y)), _mm256_mul_ps(z, z));
    _mm256_storeu_ps(w + f, _mm256_sqrt_ps(_mm256_max_ps(d, zero)));
  }
  for (; f < in.frames; ++f) w[f] = detail::rebuild_component(a[f], b[f], c[f]);
}

#else

void decode_track_sse2(const BlockInput& in, const TrackInput& t, float* dst) {
  decode_track_scalar(in, t, 0, in.frames, dst);
}
void decode_track_avx2(const BlockInput& in, const TrackInput& t, float* dst) {
  decode_track_scalar(in, t, 0, in.frames, dst);
}

#endif

}  // namespace animz::kernels
