// The compressor's internal model of a clip being encoded (not part of the public API).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/compress.h>
#include <animz/runtime/format.h>

#include <array>
#include <cstdint>
#include <vector>

namespace animz::offline::codec {

// What the classification decided for one sub-track, and what every block needs of it.
struct TrackPlan {
  format::TrackKind kind = format::kAnimated;
  float value[3] = {0, 0, 0};  // constant: the stored components (rotations: the three kept)
  uint32_t dropped = 3;        // constant rotation: the rebuilt component
  float range_min[4] = {0, 0, 0, 0};  // animated: clip range per component
  float range_extent[4] = {0, 0, 0, 0};
  uint16_t range_code[4][2] = {};  // rotations: the stored (min, extent) codes the two floats decode from
};

// A rotation component's clip range as version 2 stores it (detail::rotation_range_min): the codes of the
// smallest range whose decoded min <= lo and min + extent >= hi, and the floats they decode to.
void rotation_clip_range(float lo, float hi, TrackPlan& sub, uint32_t component);

struct Plan {
  uint32_t joints = 0, frames = 0, blocks = 0, flags = 0;
  uint32_t block_frames = format::kBlockFrames;  // frames per block (the last may hold fewer)
  std::vector<TrackPlan> sub;          // joint * 3 + sub-track
  std::vector<uint32_t> animated;     // sub-track indices of the animated ones, in file order
};

// One animated sub-track's samples in one block, ready to quantise: for rotations, every frame flipped so the
// dropped component is non-negative.
struct BlockSamples {
  uint32_t dropped = 3;
  float v[4][format::kMaxBlockFrames] = {};
};

// One animated sub-track encoded at one rate: the 6-byte range record, the integer samples (3 per frame,
// frame-major) and what the runtime will decode from them.
struct EncodedTrack {
  uint32_t rate = 0;
  uint8_t bits[3] = {};  // per stored component (see detail::component_bits)
  uint8_t record[format::kRangeRecordBytes] = {};
  uint32_t q[3 * format::kMaxBlockFrames] = {};
  float decoded[4][format::kMaxBlockFrames] = {};
};

// Chooses the dropped component for a block (the one whose smallest magnitude over the block is largest) and
// flips each frame into that component's positive hemisphere.
void prepare_rotation(const Quat* frames, uint32_t count, bool drop_largest, BlockSamples& out);

// Encodes samples at rate (a format::kBitRates index) against the clip range; decoded is bit-exact with the
// runtime's decoder.
void encode_track(const TrackPlan& sub, bool rotation, const BlockSamples& samples, uint32_t frames, uint32_t rate,
                  EncodedTrack& out);

// The bytes of one block: rate nibbles, dropped components, range records, then the samples.
std::vector<uint8_t> write_block(const Plan& plan, uint32_t frames, const std::vector<EncodedTrack>& tracks,
                                 const std::vector<BlockSamples>& samples);

// Scalar tracks' record 7 (without the blocks' part offsets, which write_file appends) and each block's scalar
// part, appended to the block's transform bytes (docs/FORMAT.md). Empty when the clip has no scalar tracks.
struct ScalarParts {
  std::vector<uint8_t> record;
  std::vector<std::vector<uint8_t>> parts;  // per block
};
// Throws Error naming `what` for a scalar track of 0 or more than 4 components, a bad precision, a wrong number of
// values or a non-finite one. Cost: O(values).
void check_scalar_tracks(const Clip& clip, const std::string& what);
ScalarParts encode_scalars(const Clip& clip, uint32_t blocks, uint32_t block_frames);

// The whole file: metadata, block index and blocks. metric: the metric record to write (none when null).
// With scalar tracks, each block is its transform bytes followed by scalars.parts[b].
std::vector<std::byte> write_file(const Plan& plan, const Clip& clip, const CompressSettings& settings,
                                  const std::vector<std::vector<uint8_t>>& blocks, const MetricRecord* metric,
                                  const ScalarParts& scalars = {});

}  // namespace animz::offline::codec
