// The one definition of the block decoder's and sampler's inner loops, over a lane type O: Scalar (1 lane),
// Sse2 (4) or Avx2 (8), each providing the same small set of operations. Included by block_kernels.cpp and
// block_kernels_avx2.cpp after they define ANIMZ_TARGET (the instruction set the functions are compiled for)
// and their lane types. Every instantiation performs the same IEEE operations in the same order on each lane,
// which is what makes the instruction sets agree bit for bit and match detail/quantize.h, the compressor's
// scalar form of the same arithmetic. Everything here has internal linkage, so the linker can never hand an
// AVX2-compiled copy to code running on a CPU without AVX2.

#include <animz/runtime/detail/quantize.h>

#include <cstring>

#include "block_kernels.h"
#include "lane_layout.h"

namespace animz::kernels {
namespace {

// The helpers below are inlined whatever the compiler's size heuristics say: one called out of line passes its
// lane vectors through memory, which costs more than its work (a seek took 1.5x as long when frame_value was).
#define ANIMZ_INLINE ANIMZ_TARGET inline __attribute__((always_inline))

// Two lane vectors side by side, over consecutive lanes of the per-lane tables (not of block buffer rows,
// where a group's next lanes are a component away). A seek is a long chain of dependent operations per lane;
// going through two vectors op by op interleaves two independent chains,
// which the CPU overlaps.
template <class O>
struct Pair {
  static constexpr uint32_t W = 2 * O::W;
  struct F {
    typename O::F a, b;
  };
  struct I {
    typename O::I a, b;
  };
  ANIMZ_TARGET static F loadf(const float* p) { return {O::loadf(p), O::loadf(p + O::W)}; }
  ANIMZ_TARGET static I loadi(const uint32_t* p) { return {O::loadi(p), O::loadi(p + O::W)}; }
  ANIMZ_TARGET static F setf(float v) { return {O::setf(v), O::setf(v)}; }
  ANIMZ_TARGET static I seti(uint32_t v) { return {O::seti(v), O::seti(v)}; }
  ANIMZ_TARGET static F add(F x, F y) { return {O::add(x.a, y.a), O::add(x.b, y.b)}; }
  ANIMZ_TARGET static F mul(F x, F y) { return {O::mul(x.a, y.a), O::mul(x.b, y.b)}; }
  ANIMZ_TARGET static F div(F x, F y) { return {O::div(x.a, y.a), O::div(x.b, y.b)}; }
  ANIMZ_TARGET static F maxf(F x, F y) { return {O::maxf(x.a, y.a), O::maxf(x.b, y.b)}; }
  ANIMZ_TARGET static I cmpgtf(F x, F y) { return {O::cmpgtf(x.a, y.a), O::cmpgtf(x.b, y.b)}; }
  ANIMZ_TARGET static F blendf(F x, F y, I m) { return {O::blendf(x.a, y.a, m.a), O::blendf(x.b, y.b, m.b)}; }
  ANIMZ_TARGET static F cvtf(I x) { return {O::cvtf(x.a), O::cvtf(x.b)}; }
  ANIMZ_TARGET static I addi(I x, I y) { return {O::addi(x.a, y.a), O::addi(x.b, y.b)}; }
  ANIMZ_TARGET static I andi(I x, I y) { return {O::andi(x.a, y.a), O::andi(x.b, y.b)}; }
  ANIMZ_TARGET static I cmpeqi(I x, I y) { return {O::cmpeqi(x.a, y.a), O::cmpeqi(x.b, y.b)}; }
  static constexpr bool kReadsRaw = O::kReadsRaw;
  ANIMZ_TARGET static F sub(F x, F y) { return {O::sub(x.a, y.a), O::sub(x.b, y.b)}; }
  ANIMZ_TARGET static F sqrt(F x) { return {O::sqrt(x.a), O::sqrt(x.b)}; }
  ANIMZ_TARGET static I ori(I x, I y) { return {O::ori(x.a, y.a), O::ori(x.b, y.b)}; }
  struct Words {
    typename O::Words a, b;
  };
  ANIMZ_TARGET static Words words(const BlockBytes& bytes, I pos) { return {O::words(bytes, pos.a), O::words(bytes, pos.b)}; }
  struct Split {
    typename O::Split a, b;
  };
  ANIMZ_TARGET static Split split_setup(I p0, I p1) { return {O::split_setup(p0.a, p1.a), O::split_setup(p0.b, p1.b)}; }
  ANIMZ_TARGET static void split(const BlockBytes& bytes, const Words& w, const Split& s, I q[3]) {
    typename O::I qa[3], qb[3];
    O::split(bytes, w.a, s.a, qa);
    O::split(bytes, w.b, s.b, qb);
    for (uint32_t k = 0; k < 3; ++k) q[k] = {qa[k], qb[k]};
  }
  ANIMZ_TARGET static void scatter(std::byte* pose, const uint32_t* offset, uint32_t l, const uint32_t* rotation,
                                   uint32_t lanes, F x, F y, F z, F w) {
    O::scatter(pose, offset, l, rotation, lanes, x.a, y.a, z.a, w.a);
    O::scatter(pose, offset, l + O::W, rotation, lanes, x.b, y.b, z.b, w.b);
  }
};

// A block header is parsed in two passes over the lane vectors: the first gives what the lanes' first sample bits
// follow from (the decoder sums them in file order), the second each component's affine. Measured as fast as
// one pass doing both (docs/performance.md), and each reads as one step of detail/quantize.h.

// Stored component k of lanes [l, l + O::W) is clip range component k + 1 once past the dropped one. (A function,
// not a lambda: a lambda would not be compiled for ANIMZ_TARGET.)
template <class O>
ANIMZ_INLINE typename O::F clip_range(const float* const* table, uint32_t l, uint32_t k, typename O::I dropped) {
  return O::blendf(O::loadf(table[k] + l), O::loadf(table[k + 1] + l), O::cmpgti(O::seti(k + 1), dropped));
}

// Pass 1, lanes [l, l + O::W): rate, dropped component and range record (as two overlapping little-endian
// words, bytes 0-3 and 2-5), and from them each component's bits (as its mask), their offsets in a frame and the
// frame's stride. Returns whether one of the lanes stores raw float32 samples.
template <class O>
ANIMZ_INLINE bool parse_bits(const BlockBytes& bytes, const LaneSetup& s, const LaneBlock& blk, uint32_t l) {
  using F = typename O::F;
  using I = typename O::I;
  const uint8_t* p = bytes.data;
  const uint32_t size = bytes.size;
  // Lanes are in file order, so a vector's rates (and its dropped components) are neighbours in the header.
  const I rate = O::andi(O::fields(p, size, s.rate_bit, l, O::seti(15)), O::loadi(s.valid + l));
  const I dropped = O::blendi(O::seti(3), O::fields(p, size, s.drop_bit, l, O::seti(3)), O::loadi(s.drop_mask + l));
  I lo, hi;
  O::records(bytes, O::loadi(s.record_bit + l), lo, hi);
  const I ext_q[3] = {O::andi(O::template srli<8>(lo), O::seti(0xff)), O::template srli<24>(lo), O::template srli<24>(hi)};
  const I is_constant = O::cmpeqi(rate, O::seti(format::kRateConstant));
  const I is_raw = O::cmpeqi(rate, O::seti(format::kRateFloat));
  const I top = O::addi(rate, O::seti(2));  // kBitRates[r] = r + 2 for the quantised rates 1..14
  const F zero = O::setf(0.0f);
  F width[3];
  for (uint32_t k = 0; k < 3; ++k)
    width[k] = O::mul(clip_range<O>(s.clip_ext, l, k, dropped), O::mul(O::cvtf(ext_q[k]), O::setf(detail::kInv255)));
  // detail::component_bits, lane-wise.
  const I widest = O::casti(O::maxf(width[0], O::maxf(width[1], width[2])));
  const I mantissa = O::seti(0x7fffffu);
  I stride = O::seti(0);
  for (uint32_t k = 0; k < 3; ++k) {
    const I e = O::casti(width[k]);
    const I shift = O::addi(O::subi(O::template srli<23>(widest), O::template srli<23>(e)),
                            O::cmpgti(O::andi(e, mantissa), O::andi(widest, mantissa)));  // minus 1 when true
    I bits = O::maxi(O::subi(top, O::maxi(shift, O::seti(0))), O::seti(0));
    bits = O::andi(bits, O::cmpgtf(width[k], zero));
    bits = O::blendi(O::blendi(bits, O::seti(0), is_constant), O::seti(32), is_raw);
    O::storei(blk.mask[k] + l, O::masks(bits));
    if (k < 2) O::storei(blk.prefix[k] + l, O::addi(stride, bits));
    stride = O::addi(stride, bits);
  }
  O::storei(blk.rate + l, rate);
  O::storei(blk.dropped + l, dropped);
  O::storei(blk.record[0] + l, lo);
  O::storei(blk.record[1] + l, hi);
  O::storei(blk.stride + l, stride);
  return O::any(is_raw);
}

// Pass 2, lanes [l, l + O::W): each component's affine, value = offset + scale * q, from pass 1's fields
// (detail::block_affine and detail::constant_affine).
template <class O>
ANIMZ_INLINE void parse_affines(const LaneSetup& s, const LaneBlock& blk, uint32_t l) {
  using F = typename O::F;
  using I = typename O::I;
  const I dropped = O::loadi(blk.dropped + l);
  const I lo = O::loadi(blk.record[0] + l), hi = O::loadi(blk.record[1] + l);
  const I byte = O::seti(0xff);
  const I min_q[3] = {O::andi(lo, byte), O::andi(O::template srli<16>(lo), byte), O::andi(O::template srli<16>(hi), byte)};
  const I ext_q[3] = {O::andi(O::template srli<8>(lo), byte), O::template srli<24>(lo), O::template srli<24>(hi)};
  const I is_constant = O::cmpeqi(O::loadi(blk.rate + l), O::seti(format::kRateConstant));
  const F inv255 = O::setf(detail::kInv255), zero = O::setf(0.0f);
  for (uint32_t k = 0; k < 3; ++k) {
    const F cmin = clip_range<O>(s.clip_min, l, k, dropped), cext = clip_range<O>(s.clip_ext, l, k, dropped);
    const F bmin = O::mul(O::cvtf(min_q[k]), inv255), bext = O::mul(O::cvtf(ext_q[k]), inv255);
    const I mask = O::loadi(blk.mask[k] + l);
    const I no_bits = O::cmpeqi(mask, O::seti(0));
    F off = O::add(cmin, O::mul(cext, bmin));
    // Components with no bits sit mid-range, and constant tracks hold a 16-bit value: most lanes have
    // neither, so each is computed only when some lane needs it.
    if (O::any(no_bits)) {
      const F middle = O::add(cmin, O::mul(cext, O::add(bmin, O::mul(bext, O::setf(0.5f)))));
      off = O::blendf(off, middle, no_bits);
      if (O::any(is_constant)) {
        const I word = k == 0 ? O::andi(lo, O::seti(0xffff)) : O::template srli<16>(k == 1 ? lo : hi);
        const F constant = O::add(cmin, O::mul(O::mul(cext, O::setf(detail::kInv65535)), O::cvtf(word)));
        off = O::blendf(off, constant, is_constant);
      }
    }
    // 1 / (2^bits - 1) divided out: the same correctly rounded quotient as detail::kInverseLevels. The
    // divisor is kept non-zero so that no lane raises a division-by-zero exception an engine may trap.
    const F levels = O::cvtf(O::blendi(mask, O::seti(1), no_bits));
    O::storef(blk.offset[k] + l, off);
    O::storef(blk.scale[k] + l, O::blendf(O::mul(O::mul(cext, bext), O::div(O::setf(1.0f), levels)), zero, no_bits));
  }
}

// What decoding lanes [l, l + O::W) of a parsed block needs, loaded once for all the frames it decodes.
template <class O>
struct LaneState {
  typename O::Split split;
  typename O::I stride, start, mask[3];
  typename O::F offset[3], scale[3];
  typename O::I d0, d1, d2, d3, d01;  // dropped component 0, 1, 2, 3, and 0 or 1
};

template <class O>
ANIMZ_INLINE LaneState<O> lane_state(const LaneBlock& blk, uint32_t l) {
  LaneState<O> st;
  st.split = O::split_setup(O::loadi(blk.prefix[0] + l), O::loadi(blk.prefix[1] + l));
  st.stride = O::loadi(blk.stride + l);
  st.start = O::loadi(blk.start + l);
  for (uint32_t k = 0; k < 3; ++k) {
    st.mask[k] = O::loadi(blk.mask[k] + l);
    st.offset[k] = O::loadf(blk.offset[k] + l);
    st.scale[k] = O::loadf(blk.scale[k] + l);
  }
  const typename O::I dropped = O::loadi(blk.dropped + l);
  st.d0 = O::cmpeqi(dropped, O::seti(0)), st.d1 = O::cmpeqi(dropped, O::seti(1));
  st.d2 = O::cmpeqi(dropped, O::seti(2)), st.d3 = O::cmpeqi(dropped, O::seti(3));
  st.d01 = O::ori(st.d0, st.d1);
  return st;
}

// The first sample bit of frame f.
template <class O>
ANIMZ_INLINE typename O::I frame_bit(const LaneState<O>& st, uint32_t f) {
  typename O::I pos = st.start;
  for (uint32_t i = 0; i < f; ++i) pos = O::addi(pos, st.stride);
  return pos;
}

// One frame of the lanes, from its first sample bit: read the lane's word (O::words: the 64 bits from that
// bit, which hold all three components, at most 48 bits past a shift of at most 7; ScalarRaw reads each
// component on its own instead), split it into the components, dequantise and rebuild the dropped one.
template <class O>
ANIMZ_INLINE void frame_value(const BlockBytes& bytes, const LaneState<O>& st, typename O::I pos,
                                     typename O::F out[4]) {
  using F = typename O::F;
  typename O::I q[3];
  O::split(bytes, O::words(bytes, pos), st.split, q);
  F v[3];
  for (uint32_t k = 0; k < 3; ++k) {
    q[k] = O::andi(q[k], st.mask[k]);
    v[k] = O::add(st.offset[k], O::mul(st.scale[k], O::cvtf(q[k])));
    if constexpr (O::kReadsRaw) v[k] = O::blendf(v[k], O::raw_value(q[k]), O::cmpeqi(st.mask[k], O::seti(~0u)));
  }
  // detail::rebuild_component: the dropped component is the largest, hence non-negative.
  const F d = O::sqrt(O::maxf(
      O::sub(O::sub(O::sub(O::setf(1.0f), O::mul(v[0], v[0])), O::mul(v[1], v[1])), O::mul(v[2], v[2])), O::setf(0.0f)));
  out[0] = O::blendf(v[0], d, st.d0);
  out[1] = O::blendf(O::blendf(v[1], d, st.d1), v[0], st.d0);
  out[2] = O::blendf(O::blendf(v[2], d, st.d2), v[1], st.d01);
  out[3] = O::blendf(v[2], d, st.d3);
}

// Frames [f0, f1) of lanes [sub, sub + O::W) of group g, written as component-major rows.
template <class O>
ANIMZ_INLINE void decode_lanes(const BlockBytes& bytes, const LaneBlock& blk, uint32_t g, uint32_t groups,
                                      uint32_t sub, uint32_t f0, uint32_t f1, float* rows) {
  const LaneState<O> st = lane_state<O>(blk, g * lanes::kWidth + sub);
  typename O::I pos = frame_bit(st, f0);
  float* row = rows + (size_t(f0) * groups + g) * lanes::kRowFloats + sub;
  for (uint32_t f = f0; f < f1; ++f, row += size_t(groups) * lanes::kRowFloats) {
    typename O::F v[4];
    frame_value(bytes, st, pos, v);
    pos = O::addi(pos, st.stride);
    for (uint32_t c = 0; c < 4; ++c) O::storef(row + c * lanes::kWidth, v[c]);
  }
}

template <class O>
ANIMZ_TARGET void decode_group(const BlockBytes& bytes, const LaneBlock& blk, uint32_t g, uint32_t groups, uint32_t f0,
                               uint32_t f1, float* rows) {
  for (uint32_t sub = 0; sub < lanes::kWidth; sub += O::W) decode_lanes<O>(bytes, blk, g, groups, sub, f0, f1, rows);
}

// Lanes [l, l + O::W) of a pose from their values at two frames: nlerp on the shortest path for rotations,
// lerp for vectors (w unused).
template <class O>
ANIMZ_INLINE void blend(const typename O::F a[4], const typename O::F b_in[4], float t, uint32_t l,
                               const uint32_t* rotation_mask, typename O::F out[4]) {
  using F = typename O::F;
  using I = typename O::I;
  const I rotation = O::loadi(rotation_mask + l);
  const F dot = O::add(O::add(O::add(O::mul(a[0], b_in[0]), O::mul(a[1], b_in[1])), O::mul(a[2], b_in[2])), O::mul(a[3], b_in[3]));
  const F one = O::setf(1.0f), alpha = O::setf(t);
  const F sign = O::blendf(one, O::setf(-1.0f), O::andi(rotation, O::cmpgtf(O::setf(0.0f), dot)));
  F v[4];
  for (uint32_t c = 0; c < 4; ++c) v[c] = O::add(a[c], O::mul(O::sub(O::mul(b_in[c], sign), a[c]), alpha));
  const F length2 = O::add(O::add(O::add(O::mul(v[0], v[0]), O::mul(v[1], v[1])), O::mul(v[2], v[2])), O::mul(v[3], v[3]));
  const F inv = O::blendf(one, O::div(one, O::sqrt(length2)), rotation);
  for (uint32_t c = 0; c < 4; ++c) out[c] = O::mul(v[c], inv);
}

// Lanes [l, l + O::W) of a pose from two block buffers' rows.
template <class O>
ANIMZ_INLINE void blend_lanes(const SampleArgs& args, uint32_t l, typename O::F out[4]) {
  const size_t at = size_t(l / lanes::kWidth) * lanes::kRowFloats + l % lanes::kWidth;
  typename O::F a[4], b[4];
  for (uint32_t c = 0; c < 4; ++c) a[c] = O::loadf(args.a + at + c * lanes::kWidth), b[c] = O::loadf(args.b + at + c * lanes::kWidth);
  blend<O>(a, b, args.alpha, l, args.rotation, out);
}

// Pass 1 over every lane. The lane tables hold a multiple of 16 lanes (lanes::kParseWidth), so vectors may run
// past the last group.
template <class O>
ANIMZ_TARGET void parse_all(const BlockBytes& bytes, const LaneSetup& setup, const LaneBlock& blk, uint32_t groups) {
  for (uint32_t g = 0; g < groups; ++g) blk.raw[g] = 0;
  for (uint32_t l = 0; l < groups * lanes::kWidth; l += O::W) {
    if (!parse_bits<O>(bytes, setup, blk, l)) continue;
    for (uint32_t g = l / lanes::kWidth; g < groups && g * lanes::kWidth < l + O::W; ++g) blk.raw[g] = 1;
  }
}

// Pass 2 over every lane, into the tables.
template <class O>
ANIMZ_TARGET void affines_all(const LaneSetup& setup, const LaneBlock& blk, uint32_t groups) {
  for (uint32_t l = 0; l < groups * lanes::kWidth; l += O::W) parse_affines<O>(setup, blk, l);
}

template <class O>
ANIMZ_TARGET void decode_all(const BlockBytes& bytes, const LaneBlock& blk, uint32_t groups, uint32_t f0, uint32_t f1,
                             float* rows) {
  for (uint32_t g = 0; g < groups; ++g) {
    if (blk.raw[g])
      decode_group_raw(bytes, blk, g, groups, f0, f1, rows);
    else
      decode_group<O>(bytes, blk, g, groups, f0, f1, rows);
  }
}

// Groups [g, g + count) of a pose straight from a parsed block's frames fa and fb (fb is fa or fa + 1), with
// no block buffer between.
template <class O>
ANIMZ_TARGET void seek_groups(const BlockBytes& bytes, const LaneBlock& blk, const SampleArgs& args, uint32_t g,
                              uint32_t count, uint32_t fa, uint32_t fb) {
  for (uint32_t sub = 0; sub < count * lanes::kWidth; sub += O::W) {
    const uint32_t l = g * lanes::kWidth + sub;
    if (l >= args.lanes) return;
    const LaneState<O> st = lane_state<O>(blk, l);
    const typename O::I pos = frame_bit(st, fa);
    typename O::F a[4], b[4], v[4];
    frame_value(bytes, st, pos, a);
    if (fb == fa)  // a pose on a frame: blended with itself, as Sampler::sample does, but decoded once
      for (uint32_t c = 0; c < 4; ++c) b[c] = a[c];
    else
      frame_value(bytes, st, O::addi(pos, st.stride), b);
    blend<O>(a, b, args.alpha, l, args.rotation, v);
    O::scatter(args.pose, args.offset, l, args.rotation, args.lanes, v[0], v[1], v[2], v[3]);
  }
}

// Two groups at a time where neither holds raw lanes: a seek is one long chain of dependent operations per
// group, and interleaving two lets the CPU overlap them.
template <class O>
ANIMZ_TARGET void seek_all(const BlockBytes& bytes, const LaneBlock& blk, const SampleArgs& args, uint32_t fa,
                           uint32_t fb) {
  for (uint32_t g = 0; g < args.groups;) {
    if (blk.raw[g]) {
      seek_group_raw(bytes, blk, args, g, fa, fb);
      ++g;
    } else if (g + 1 < args.groups && !blk.raw[g + 1]) {
      seek_groups<Pair<O>>(bytes, blk, args, g, 2, fa, fb);
      g += 2;
    } else {
      seek_groups<O>(bytes, blk, args, g, 1, fa, fb);
      ++g;
    }
  }
}

template <class O>
ANIMZ_TARGET void sample_all(const SampleArgs& a) {
  for (uint32_t l = 0; l < a.lanes; l += O::W) {
    typename O::F v[4];
    blend_lanes<O>(a, l, v);
    O::scatter(a.pose, a.offset, l, a.rotation, a.lanes, v[0], v[1], v[2], v[3]);
  }
}

template <class O>
constexpr Kernels kernel_set{&parse_all<O>, &affines_all<O>, &decode_all<O>, &sample_all<O>, &seek_all<O>};

}  // namespace
}  // namespace animz::kernels
