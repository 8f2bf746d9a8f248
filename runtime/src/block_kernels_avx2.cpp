// The AVX2 instantiation of kernels.inl. Every function in this file is compiled for AVX2 through the target
// attribute (not a file-wide -mavx2), and all have internal linkage but the one entry point, which the
// decoder calls only after checking the CPU.

#include <cstring>

#include "block_kernels.h"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))

#include <immintrin.h>

#define ANIMZ_TARGET __attribute__((target("avx2")))
#include "kernels.inl"

namespace animz::kernels {
namespace {

#define AVX2 ANIMZ_TARGET static inline

// Eight lanes: gathers read the block header's fields, variable shifts align them.
struct Avx2 {
  static constexpr uint32_t W = 8;
  static constexpr bool kReadsRaw = false;
  using F = __m256;
  using I = __m256i;
  AVX2 F loadf(const float* p) { return _mm256_loadu_ps(p); }
  AVX2 void storef(float* p, F v) { _mm256_storeu_ps(p, v); }
  AVX2 I loadi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  AVX2 void storei(uint32_t* p, I v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }
  AVX2 F setf(float v) { return _mm256_set1_ps(v); }
  AVX2 I seti(uint32_t v) { return _mm256_set1_epi32(int32_t(v)); }
  AVX2 I iota() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
  AVX2 F add(F a, F b) { return _mm256_add_ps(a, b); }
  AVX2 F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  AVX2 F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  AVX2 F div(F a, F b) { return _mm256_div_ps(a, b); }
  AVX2 F sqrt(F a) { return _mm256_sqrt_ps(a); }
  AVX2 F maxf(F a, F b) { return _mm256_max_ps(a, b); }
  AVX2 I cmpgtf(F a, F b) { return _mm256_castps_si256(_mm256_cmp_ps(a, b, _CMP_GT_OQ)); }
  AVX2 F blendf(F a, F b, I m) { return _mm256_blendv_ps(a, b, _mm256_castsi256_ps(m)); }
  AVX2 F cvtf(I a) { return _mm256_cvtepi32_ps(a); }
  AVX2 F castf(I a) { return _mm256_castsi256_ps(a); }
  AVX2 I casti(F a) { return _mm256_castps_si256(a); }
  AVX2 I addi(I a, I b) { return _mm256_add_epi32(a, b); }
  AVX2 I subi(I a, I b) { return _mm256_sub_epi32(a, b); }
  AVX2 I andi(I a, I b) { return _mm256_and_si256(a, b); }
  AVX2 I ori(I a, I b) { return _mm256_or_si256(a, b); }
  template <int N> AVX2 I srli(I a) { return _mm256_srli_epi32(a, N); }
  AVX2 I cmpeqi(I a, I b) { return _mm256_cmpeq_epi32(a, b); }
  AVX2 I cmpgti(I a, I b) { return _mm256_cmpgt_epi32(a, b); }
  AVX2 I maxi(I a, I b) { return _mm256_max_epi32(a, b); }
  AVX2 I blendi(I a, I b, I m) { return _mm256_blendv_epi8(a, b, m); }
  // A gather merges into its destination register, so one gather waits for whatever last wrote it; the
  // compiler reuses one register for all of them, chaining every gather to the one before. A zero the compiler
  // cannot see through makes it zero a fresh register (a dependency-breaking idiom) each time.
  AVX2 I fresh() {
    I z = _mm256_setzero_si256();
    __asm__ volatile("" : "+x"(z));
    return z;
  }
  AVX2 I gather(const uint8_t* p, I byte) {
    return _mm256_mask_i32gather_epi32(fresh(), reinterpret_cast<const int*>(p), byte, _mm256_set1_epi32(-1), 1);
  }
  // (1 << bits) - 1; sllv gives 0 for 32 bits, so raw lanes get ~0.
  AVX2 I masks(I bits) {
    const I one = _mm256_set1_epi32(1);
    return _mm256_sub_epi32(_mm256_sllv_epi32(one, bits), one);
  }
  // The words of 8 lanes as two halves of four 64-bit lanes: plain 8-byte loads (gathers are slower here),
  // clamped as frame_word() in block_kernels.cpp does (srlv gives 0 for a shift of 64).
  struct Words {
    I lo, hi;
  };
  AVX2 Words words(const BlockBytes& b, I pos) {
    const I byte = _mm256_min_epu32(_mm256_srli_epi32(pos, 3), _mm256_set1_epi32(int32_t(b.size - 8)));
    const I shift = _mm256_sub_epi32(pos, _mm256_slli_epi32(byte, 3));
    // Lane extracts rather than a store and reloads, which would wait on store forwarding.
    const __m128i lo4 = _mm256_castsi256_si128(byte), hi4 = _mm256_extracti128_si256(byte, 1);
    const uint32_t at[8] = {uint32_t(_mm_cvtsi128_si32(lo4)), uint32_t(_mm_extract_epi32(lo4, 1)),
                            uint32_t(_mm_extract_epi32(lo4, 2)), uint32_t(_mm_extract_epi32(lo4, 3)),
                            uint32_t(_mm_cvtsi128_si32(hi4)), uint32_t(_mm_extract_epi32(hi4, 1)),
                            uint32_t(_mm_extract_epi32(hi4, 2)), uint32_t(_mm_extract_epi32(hi4, 3))};
    uint64_t w[8];
    for (uint32_t i = 0; i < 8; ++i) std::memcpy(&w[i], b.data + at[i], 8);
    const I lo = _mm256_setr_epi64x(int64_t(w[0]), int64_t(w[1]), int64_t(w[2]), int64_t(w[3]));
    const I hi = _mm256_setr_epi64x(int64_t(w[4]), int64_t(w[5]), int64_t(w[6]), int64_t(w[7]));
    return {_mm256_srlv_epi64(lo, _mm256_cvtepu32_epi64(_mm256_castsi256_si128(shift))),
            _mm256_srlv_epi64(hi, _mm256_cvtepu32_epi64(_mm256_extracti128_si256(shift, 1)))};
  }
  // Shifted per lane and packed back to 32 bits.
  struct Split {
    I p1_lo, p1_hi, p2_lo, p2_hi;
  };
  AVX2 Split split_setup(I prefix0, I prefix1) {
    return {_mm256_cvtepu32_epi64(_mm256_castsi256_si128(prefix0)), _mm256_cvtepu32_epi64(_mm256_extracti128_si256(prefix0, 1)),
            _mm256_cvtepu32_epi64(_mm256_castsi256_si128(prefix1)), _mm256_cvtepu32_epi64(_mm256_extracti128_si256(prefix1, 1))};
  }
  AVX2 I pack(I lo, I hi) {
    const I even = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
    return _mm256_blend_epi32(_mm256_permutevar8x32_epi32(lo, even), _mm256_permutevar8x32_epi32(hi, even), 0xf0);
  }
  AVX2 void split(const BlockBytes&, const Words& w, const Split& s, I q[3]) {
    const I lo = w.lo, hi = w.hi;
    q[0] = pack(lo, hi);
    q[1] = pack(_mm256_srlv_epi64(lo, s.p1_lo), _mm256_srlv_epi64(hi, s.p1_hi));
    q[2] = pack(_mm256_srlv_epi64(lo, s.p2_lo), _mm256_srlv_epi64(hi, s.p2_hi));
  }
  AVX2 bool any(I m) { return !_mm256_testz_si256(m, m); }
  // As word_at() in block_kernels.cpp: the load clamped inside the block, the shift taking up the difference.
  AVX2 I extract(const uint8_t* p, uint32_t size, I pos, I mask) {
    const I byte = _mm256_min_epu32(_mm256_srli_epi32(pos, 3), _mm256_set1_epi32(int32_t(size - 4)));
    const I word = gather(p, byte);
    return _mm256_and_si256(_mm256_srlv_epi32(word, _mm256_sub_epi32(pos, _mm256_slli_epi32(byte, 3))), mask);
  }
  // Lanes' fields at bit positions bit[l..l+8) that all lie in the 32 bits from bit[l] (a lane vector's rates or
  // dropped components, neighbours in the header): one load and variable shifts, where a gather would cost more.
  AVX2 I fields(const uint8_t* p, uint32_t size, const uint32_t* bit, uint32_t l, I mask) {
    const uint32_t base = bit[l];
    const uint32_t byte = std::min(base >> 3, size - 4), shift = base - byte * 8;
    uint32_t w;
    std::memcpy(&w, p + byte, 4);
    const I window = _mm256_srlv_epi32(_mm256_set1_epi32(int32_t(w)), _mm256_set1_epi32(int32_t(shift)));
    return _mm256_and_si256(_mm256_srlv_epi32(window, _mm256_sub_epi32(loadi(bit + l), _mm256_set1_epi32(int32_t(base)))), mask);
  }
  // A 6-byte range record as two overlapping words, bytes 0-3 and 2-5, from each lane's 8 bytes (words()).
  // The records of 8 neighbouring lanes (LaneSetup::record_bit: 48 bytes from the first lane's) as two 16-byte
  // halves per 128-bit lane, picked apart by byte shuffles; the other path where the 48 bytes run past the block.
  AVX2 void records(const BlockBytes& b, I pos, I& lo, I& hi) {
    const uint32_t base = uint32_t(_mm256_cvtsi256_si32(pos)) >> 3;
    if (b.size >= 48 && base <= b.size - 48) {
      const uint8_t* q = b.data + base;
      // a: bytes 0-15 | 24-39, c: bytes 8-23 | 32-47 of the 48: lanes 0-3 in the low half, 4-7 in the high.
      const I a = _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q))),
                                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 24)), 1);
      const I c = _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 8))),
                                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(q + 32)), 1);
      // Lane j's bytes 0-3 (lo) and 2-5 (hi) at 6j: lanes 0, 1 from a, lanes 2, 3 from c (8 bytes on); -1 zeroes.
      const I lo_a = _mm256_setr_epi8(0, 1, 2, 3, 6, 7, 8, 9, -1, -1, -1, -1, -1, -1, -1, -1,
                                      0, 1, 2, 3, 6, 7, 8, 9, -1, -1, -1, -1, -1, -1, -1, -1);
      const I lo_c = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 4, 5, 6, 7, 10, 11, 12, 13,
                                      -1, -1, -1, -1, -1, -1, -1, -1, 4, 5, 6, 7, 10, 11, 12, 13);
      const I hi_a = _mm256_setr_epi8(2, 3, 4, 5, 8, 9, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1,
                                      2, 3, 4, 5, 8, 9, 10, 11, -1, -1, -1, -1, -1, -1, -1, -1);
      const I hi_c = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, 6, 7, 8, 9, 12, 13, 14, 15,
                                      -1, -1, -1, -1, -1, -1, -1, -1, 6, 7, 8, 9, 12, 13, 14, 15);
      lo = _mm256_or_si256(_mm256_shuffle_epi8(a, lo_a), _mm256_shuffle_epi8(c, lo_c));
      hi = _mm256_or_si256(_mm256_shuffle_epi8(a, hi_a), _mm256_shuffle_epi8(c, hi_c));
      return;
    }
    if (b.size < 8) {  // too small for 8-byte loads
      lo = extract(b.data, b.size, pos, _mm256_set1_epi32(-1));
      hi = extract(b.data, b.size, _mm256_add_epi32(pos, _mm256_set1_epi32(16)), _mm256_set1_epi32(-1));
      return;
    }
    const Words w = words(b, pos);
    lo = pack(w.lo, w.hi);
    hi = pack(_mm256_srli_epi64(w.lo, 16), _mm256_srli_epi64(w.hi, 16));
  }
  AVX2 void scatter(std::byte* pose, const uint32_t* offset, uint32_t l, const uint32_t* rotation, uint32_t lanes, F x,
                    F y, F z, F w) {
    // Transposed in 128-bit halves: q[i] holds lane i in its low half and lane i + 4 in its high half.
    const F xy0 = _mm256_unpacklo_ps(x, y), xy1 = _mm256_unpackhi_ps(x, y);
    const F zw0 = _mm256_unpacklo_ps(z, w), zw1 = _mm256_unpackhi_ps(z, w);
    const F q[4] = {_mm256_shuffle_ps(xy0, zw0, 0x44), _mm256_shuffle_ps(xy0, zw0, 0xee),
                    _mm256_shuffle_ps(xy1, zw1, 0x44), _mm256_shuffle_ps(xy1, zw1, 0xee)};
    for (uint32_t i = 0; i < 8 && l + i < lanes; ++i) {
      const __m128 v = i < 4 ? _mm256_castps256_ps128(q[i]) : _mm256_extractf128_ps(q[i - 4], 1);
      float* dst = reinterpret_cast<float*>(pose + offset[l + i]);
      if (rotation[l + i]) {
        _mm_storeu_ps(dst, v);
      } else {
        _mm_storel_pi(reinterpret_cast<__m64*>(dst), v);
        _mm_store_ss(dst + 2, _mm_movehl_ps(v, v));
      }
    }
  }
};

#undef AVX2

}  // namespace

const Kernels& avx2_kernels() {
  static constexpr Kernels set = kernel_set<Avx2>;
  return set;
}

}  // namespace animz::kernels

#else

namespace animz::kernels {
const Kernels& avx2_kernels() { return kernels(Isa::Scalar); }
}  // namespace animz::kernels

#endif
