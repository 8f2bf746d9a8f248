// The inner loops of block decoding and pose sampling, over lanes of 8 animated sub-tracks (lane_layout.h),
// for each instruction set. All perform the same IEEE float operations in the same order on every lane, so
// they agree bit for bit; kernels.inl holds the one definition they are instantiated from.
#pragma once

#include <animz/runtime/block_decoder.h>

#include <cstddef>
#include <cstdint>

namespace animz {
// The instruction set `requested` resolves to on this CPU (Auto: the best); BadArgument when it cannot run.
Status resolve_isa(Isa requested, Isa& out);
}  // namespace animz

namespace animz::kernels {

// Per lane, from the clip (Decoder::init): groups * 8 entries each, zero for padding lanes.
struct LaneSetup {
  const uint32_t* rate_bit;    // bit position of the lane's 4-bit rate in a block
  const uint32_t* drop_bit;    // bit position of its 2-bit dropped component
  const uint32_t* drop_mask;   // ~0 for rotations that drop their largest component; the others rebuild w
  const uint32_t* record_bit;  // bit position of its 6-byte range record: 48 bits apart from lane to lane
  const uint32_t* valid;       // ~0 for lanes that hold a track
  const float* clip_min[4];    // clip range per component (0 past the stored ones)
  const float* clip_ext[4];
};

// Per lane, for one block: Kernels::parse writes the words but start, which follows from every lane's stride
// in file order, and Kernels::affines the offsets and scales.
struct LaneBlock {
  uint32_t* rate;       // 4-bit rate index
  uint32_t* dropped;    // rebuilt component: 0..3, 3 (w) for translations and scales
  uint32_t* stride;     // bits per frame
  uint32_t* prefix[2];  // bit offsets of stored components 1 and 2 within a frame
  uint32_t* mask[3];    // (1 << bits) - 1 per stored component; ~0 for raw float32
  uint32_t* record[2];  // the 6-byte range record as two words: bytes 0-3 and 2-5
  float* offset[3];     // value = offset + scale * q
  float* scale[3];
  uint32_t* start;      // first sample bit
  uint8_t* raw;         // per group: decode_group_raw reads it (raw float32 lanes, or a block under 8 bytes)
};

// A block's bytes; size >= 4 (a block holds at least one 6-byte range record).
struct BlockBytes {
  const uint8_t* data;
  uint32_t size;
};

struct SampleArgs {
  const float* a;            // frame_a's rows in its block buffer
  const float* b;            // frame_b's rows
  float alpha;               // pose = lerp(a, b, alpha)
  uint32_t groups, lanes;
  const uint32_t* rotation;  // per lane, padded to a multiple of 16: ~0 for rotations (nlerp), 0 for vectors (lerp)
  const uint32_t* offset;    // per lane: byte offset of its quaternion or vector in the pose
  std::byte* pose;
};

struct Kernels {
  // Pass 1 of a block header parse: every group's rates, dropped components and range records, each
  // component's bits and each lane's stride (block.raw too).
  void (*parse)(const BlockBytes& bytes, const LaneSetup& setup, const LaneBlock& block, uint32_t groups);
  // Pass 2: every lane's offsets and scales, from pass 1's fields.
  void (*affines)(const LaneSetup& setup, const LaneBlock& block, uint32_t groups);
  // Decodes frames [f0, f1) of every group of a parsed block into rows (a block buffer).
  void (*decode)(const BlockBytes& bytes, const LaneBlock& block, uint32_t groups, uint32_t f0, uint32_t f1,
                 float* rows);
  // Blends and writes every lane's value into the pose.
  void (*sample)(const SampleArgs& args);
  // Decodes frames fa and fb (fb is fa or fa + 1) of a parsed block and blends them straight into the pose;
  // args.a and args.b are unused.
  void (*seek)(const BlockBytes& bytes, const LaneBlock& block, const SampleArgs& args, uint32_t fa, uint32_t fb);
};

const Kernels& kernels(Isa isa);
const Kernels& avx2_kernels();  // block_kernels_avx2.cpp; the scalar ones when the compiler cannot target AVX2

// Groups holding raw float32 lanes, and every group of a block under 8 bytes, take this scalar decode, which
// reads each component on its own with loads bounded by the block.
void decode_group_raw(const BlockBytes& bytes, const LaneBlock& block, uint32_t g, uint32_t groups, uint32_t f0,
                         uint32_t f1, float* rows);

void seek_group_raw(const BlockBytes& bytes, const LaneBlock& block, const SampleArgs& args, uint32_t g, uint32_t fa,
                    uint32_t fb);
// One lane of Kernels::seek, for single-joint seeks: its value (4 floats, w unused for vectors) at frames fa
// and fb blended by alpha; rotation is SampleArgs::rotation.
void seek_lane(const BlockBytes& bytes, const LaneBlock& block, uint32_t lane, uint32_t fa, uint32_t fb, float alpha,
               const uint32_t* rotation, float out[4]);

// One lane's blended value (4 floats; w unused for vectors), for single-joint sampling: a and b are the rows
// of frame_a and frame_b; rotation is SampleArgs::rotation.
void sample_lane(const float* a, const float* b, float alpha, uint32_t lane, const uint32_t* rotation, float out[4]);

}  // namespace animz::kernels
