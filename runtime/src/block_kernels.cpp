// The scalar reference and SSE2 instantiations of kernels.inl, and the choice between instruction sets.

#include <bit>
#include <cmath>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <emmintrin.h>
#define ANIMZ_X86 1
#endif

#define ANIMZ_TARGET
#include "kernels.inl"

namespace animz::kernels {
namespace {

// Reads the 32 bits at bit `pos` of a block, clamping the 4-byte load inside it: a field the load cannot start
// at lies in the block's last 4 bytes, so the shift takes up the difference.
inline uint32_t word_at(const uint8_t* p, uint32_t size, uint32_t pos) {
  const uint32_t byte = std::min(pos >> 3, size - 4), shift = pos - byte * 8;
  uint32_t w;
  std::memcpy(&w, p + byte, 4);
  return shift < 32 ? w >> shift : 0u;
}

// The 64 bits at bit `pos` of a block of at least 8 bytes, the load clamped inside it in the same way; the
// shift reaches 64 only for a lane with no bits.
inline uint64_t frame_word(const uint8_t* p, uint32_t size, uint32_t pos) {
  const uint32_t byte = std::min(pos >> 3, size - 8), shift = pos - byte * 8;
  uint64_t w;
  std::memcpy(&w, p + byte, 8);
  return shift < 64 ? w >> shift : 0u;
}

#ifdef ANIMZ_X86
constexpr uint32_t kDefaultNaN = 0xffc00000u;  // x86's "real indefinite"
#else
constexpr uint32_t kDefaultNaN = 0x7fc00000u;  // the IEEE default NaN of ARM and most others
#endif

inline uint32_t mask_of(uint32_t bits) { return bits >= 32 ? ~0u : (1u << bits) - 1u; }

// One lane.
struct Scalar {
  static constexpr uint32_t W = 1;
  static constexpr bool kReadsRaw = false;
  using F = float;
  using I = uint32_t;
  static F loadf(const float* p) { return *p; }
  static void storef(float* p, F v) { *p = v; }
  static I loadi(const uint32_t* p) { return *p; }
  static void storei(uint32_t* p, I v) { *p = v; }
  static F setf(float v) { return v; }
  static I seti(uint32_t v) { return v; }
  static I iota() { return 0; }
  static F add(F a, F b) { return a + b; }
  static F sub(F a, F b) { return a - b; }
  static F mul(F a, F b) { return a * b; }
  static F div(F a, F b) { return a / b; }
  static F sqrt(F a) { return std::sqrt(a); }
  static F maxf(F a, F b) { return a > b ? a : b; }  // as maxps: b when either is NaN
  static I cmpgtf(F a, F b) { return a > b ? ~0u : 0u; }
  static F blendf(F a, F b, I m) { return m ? b : a; }
  static F cvtf(I a) { return float(int32_t(a)); }
  static F castf(I a) { return std::bit_cast<float>(a); }
  static I casti(F a) { return std::bit_cast<uint32_t>(a); }
  static I addi(I a, I b) { return a + b; }
  static I subi(I a, I b) { return a - b; }
  static I andi(I a, I b) { return a & b; }
  static I ori(I a, I b) { return a | b; }
  template <int N> static I srli(I a) { return a >> N; }
  static I cmpeqi(I a, I b) { return a == b ? ~0u : 0u; }
  static I cmpgti(I a, I b) { return int32_t(a) > int32_t(b) ? ~0u : 0u; }
  static I maxi(I a, I b) { return int32_t(a) > int32_t(b) ? a : b; }
  static I blendi(I a, I b, I m) { return m ? b : a; }
  static I masks(I bits) { return mask_of(bits); }
  static bool any(I m) { return m != 0; }
  static I extract(const uint8_t* p, uint32_t size, I pos, I mask) { return word_at(p, size, pos) & mask; }
  // A frame's word holds its three components at bit offsets 0, prefix 0 and prefix 1.
  using Words = uint64_t;
  static Words words(const BlockBytes& b, I pos) { return frame_word(b.data, b.size, pos); }
  struct Split {
    uint32_t p1, p2;
  };
  static Split split_setup(I prefix0, I prefix1) { return {prefix0, prefix1}; }
  static void split(const BlockBytes&, Words w, const Split& s, I q[3]) {
    q[0] = uint32_t(w), q[1] = uint32_t(w >> s.p1), q[2] = uint32_t(w >> s.p2);
  }
  static I fields(const uint8_t* p, uint32_t size, const uint32_t* bit, uint32_t l, I mask) {
    return extract(p, size, bit[l], mask);
  }
  static void records(const BlockBytes& b, I pos, I& lo, I& hi) {
    lo = word_at(b.data, b.size, pos), hi = word_at(b.data, b.size, pos + 16);
  }
  static void scatter(std::byte* pose, const uint32_t* offset, uint32_t l, const uint32_t* rotation, uint32_t lanes,
                      F x, F y, F z, F w) {
    if (l >= lanes) return;
    const float v[4] = {x, y, z, w};
    std::memcpy(pose + offset[l], v, rotation[l] ? 16 : 12);
  }
};

// One lane whose words are bit positions: each component is read on its own, up to 32 bits at any position,
// with loads bounded by the block. Raw float32 components (mask ~0) are taken as they are.
struct ScalarRaw : Scalar {
  static constexpr bool kReadsRaw = true;
  // A raw sample as a float, any NaN replaced by the one the CPU makes for an invalid operation. A NaN's bits
  // after arithmetic depend on which operand the compiler put first; with a single NaN value in play they
  // cannot, so every path (playback, seek, one joint) turns a corrupt clip into the same poses.
  static F raw_value(I q) { return (q & 0x7fffffffu) > 0x7f800000u ? std::bit_cast<float>(kDefaultNaN) : std::bit_cast<float>(q); }
  using Words = uint32_t;
  static Words words(const BlockBytes&, I pos) { return pos; }
  static uint32_t read32(const BlockBytes& b, uint32_t pos) {
    const uint32_t byte = pos >> 3;
    uint64_t w = 0;
    if (byte < b.size) std::memcpy(&w, b.data + byte, std::min<uint32_t>(8, b.size - byte));
    return uint32_t(w >> (pos & 7u));
  }
  static void split(const BlockBytes& b, Words pos, const Split& s, I q[3]) {
    q[0] = read32(b, pos), q[1] = read32(b, pos + s.p1), q[2] = read32(b, pos + s.p2);
  }
};

#ifdef ANIMZ_X86

// Four lanes. SSE2 has no gather, variable shift or 32-bit min/max: those go lane by lane or through masks.
struct Sse2 {
  static constexpr uint32_t W = 4;
  static constexpr bool kReadsRaw = false;
  using F = __m128;
  using I = __m128i;
  static F loadf(const float* p) { return _mm_loadu_ps(p); }
  static void storef(float* p, F v) { _mm_storeu_ps(p, v); }
  static I loadi(const uint32_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
  static void storei(uint32_t* p, I v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
  static F setf(float v) { return _mm_set1_ps(v); }
  static I seti(uint32_t v) { return _mm_set1_epi32(int32_t(v)); }
  static I iota() { return _mm_setr_epi32(0, 1, 2, 3); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F div(F a, F b) { return _mm_div_ps(a, b); }
  static F sqrt(F a) { return _mm_sqrt_ps(a); }
  static F maxf(F a, F b) { return _mm_max_ps(a, b); }
  static I cmpgtf(F a, F b) { return _mm_castps_si128(_mm_cmpgt_ps(a, b)); }
  static F blendf(F a, F b, I m) {
    const F mf = _mm_castsi128_ps(m);
    return _mm_or_ps(_mm_and_ps(mf, b), _mm_andnot_ps(mf, a));
  }
  static F cvtf(I a) { return _mm_cvtepi32_ps(a); }
  static F castf(I a) { return _mm_castsi128_ps(a); }
  static I casti(F a) { return _mm_castps_si128(a); }
  static I addi(I a, I b) { return _mm_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm_sub_epi32(a, b); }
  static I andi(I a, I b) { return _mm_and_si128(a, b); }
  static I ori(I a, I b) { return _mm_or_si128(a, b); }
  template <int N> static I srli(I a) { return _mm_srli_epi32(a, N); }
  static I cmpeqi(I a, I b) { return _mm_cmpeq_epi32(a, b); }
  static I cmpgti(I a, I b) { return _mm_cmpgt_epi32(a, b); }
  static I blendi(I a, I b, I m) { return _mm_or_si128(_mm_and_si128(m, b), _mm_andnot_si128(m, a)); }
  static I maxi(I a, I b) { return blendi(b, a, cmpgti(a, b)); }
  static I masks(I bits) {
    alignas(16) uint32_t x[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(x), bits);
    return _mm_setr_epi32(int32_t(mask_of(x[0])), int32_t(mask_of(x[1])), int32_t(mask_of(x[2])), int32_t(mask_of(x[3])));
  }
  // SSE2 shifts both 64-bit halves by one count, so the split goes lane by lane.
  struct Words {
    uint64_t w[4];
  };
  static Words words(const BlockBytes& b, I pos) {
    alignas(16) uint32_t x[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(x), pos);
    return {{frame_word(b.data, b.size, x[0]), frame_word(b.data, b.size, x[1]), frame_word(b.data, b.size, x[2]),
             frame_word(b.data, b.size, x[3])}};
  }
  struct Split {
    alignas(16) uint32_t p1[4], p2[4];
  };
  static Split split_setup(I prefix0, I prefix1) {
    Split s;
    _mm_store_si128(reinterpret_cast<__m128i*>(s.p1), prefix0);
    _mm_store_si128(reinterpret_cast<__m128i*>(s.p2), prefix1);
    return s;
  }
  static void split(const BlockBytes&, const Words& words, const Split& s, I q[3]) {
    const uint64_t* w = words.w;
    q[0] = _mm_setr_epi32(int32_t(w[0]), int32_t(w[1]), int32_t(w[2]), int32_t(w[3]));
    q[1] = _mm_setr_epi32(int32_t(w[0] >> s.p1[0]), int32_t(w[1] >> s.p1[1]), int32_t(w[2] >> s.p1[2]), int32_t(w[3] >> s.p1[3]));
    q[2] = _mm_setr_epi32(int32_t(w[0] >> s.p2[0]), int32_t(w[1] >> s.p2[1]), int32_t(w[2] >> s.p2[2]), int32_t(w[3] >> s.p2[3]));
  }
  static bool any(I m) { return _mm_movemask_epi8(m) != 0; }
  static I extract(const uint8_t* p, uint32_t size, I pos, I mask) {
    alignas(16) uint32_t x[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(x), pos);
    const I w = _mm_setr_epi32(int32_t(word_at(p, size, x[0])), int32_t(word_at(p, size, x[1])),
                               int32_t(word_at(p, size, x[2])), int32_t(word_at(p, size, x[3])));
    return _mm_and_si128(w, mask);
  }
  static I fields(const uint8_t* p, uint32_t size, const uint32_t* bit, uint32_t l, I mask) {
    return extract(p, size, loadi(bit + l), mask);
  }
  static void records(const BlockBytes& b, I pos, I& lo, I& hi) {
    lo = extract(b.data, b.size, pos, seti(~0u)), hi = extract(b.data, b.size, addi(pos, seti(16)), seti(~0u));
  }
  static void scatter(std::byte* pose, const uint32_t* offset, uint32_t l, const uint32_t* rotation, uint32_t lanes,
                      F x, F y, F z, F w) {
    _MM_TRANSPOSE4_PS(x, y, z, w);
    const F q[4] = {x, y, z, w};
    for (uint32_t i = 0; i < 4 && l + i < lanes; ++i) {
      float* dst = reinterpret_cast<float*>(pose + offset[l + i]);
      if (rotation[l + i]) {
        _mm_storeu_ps(dst, q[i]);
      } else {
        _mm_storel_pi(reinterpret_cast<__m64*>(dst), q[i]);
        _mm_store_ss(dst + 2, _mm_movehl_ps(q[i], q[i]));
      }
    }
  }
};

#endif

}  // namespace

void decode_group_raw(const BlockBytes& bytes, const LaneBlock& blk, uint32_t g, uint32_t groups, uint32_t f0,
                      uint32_t f1, float* rows) {
  decode_group<ScalarRaw>(bytes, blk, g, groups, f0, f1, rows);
}

void seek_group_raw(const BlockBytes& bytes, const LaneBlock& blk, const SampleArgs& args, uint32_t g, uint32_t fa,
                    uint32_t fb) {
  seek_groups<ScalarRaw>(bytes, blk, args, g, 1, fa, fb);
}

void seek_lane(const BlockBytes& bytes, const LaneBlock& blk, uint32_t lane, uint32_t fa, uint32_t fb, float alpha,
               const uint32_t* rotation, float out[4]) {
  const LaneState<ScalarRaw> st = lane_state<ScalarRaw>(blk, lane);
  const uint32_t pos = frame_bit(st, fa);
  float a[4], b[4];
  frame_value(bytes, st, pos, a);
  if (fb == fa)
    for (uint32_t c = 0; c < 4; ++c) b[c] = a[c];
  else
    frame_value(bytes, st, pos + st.stride, b);
  blend<ScalarRaw>(a, b, alpha, lane, rotation, out);
}

void sample_lane(const float* a, const float* b, float alpha, uint32_t lane, const uint32_t* rotation, float out[4]) {
  const SampleArgs args{a, b, alpha, 0, lane + 1, rotation, nullptr, nullptr};
  blend_lanes<Scalar>(args, lane, out);
}

const Kernels& kernels(Isa isa) {
  static constexpr Kernels scalar = kernel_set<Scalar>;
#ifdef ANIMZ_X86
  static constexpr Kernels sse2 = kernel_set<Sse2>;
  if (isa == Isa::Sse2) return sse2;
  if (isa == Isa::Avx2) return avx2_kernels();
#endif
  return scalar;
}

}  // namespace animz::kernels
