// animz runtime: decodes one block (ClipView::block_frames() frames, at most format::kMaxBlockFrames) of a
// compressed clip into a caller-owned buffer.
#pragma once

#include <animz/runtime/clip_view.h>

#include <cstdint>
#include <span>
#include <vector>

namespace animz {

namespace kernels {
struct LaneBlock;
struct LaneSetup;
}
namespace inspect {
struct Access;
}

// The decoded frames of one block, laid out for SIMD sampling: animated sub-tracks are put in lanes (in file
// order) grouped by 8, and each frame is a row of groups, each group its 8 lanes' x values, then y, z and w
// (translations and scales leave w unused).
// docs/runtime.md draws it.
class BlockBuffer {
 public:
  static constexpr uint32_t kNoBlock = 0xffffffffu;

  // Sizes the buffer for a clip: 32 bytes per frame of a block (ClipView::block_frames(), 16 by default) per
  // group of 8 animated sub-tracks. The only allocation; do it at setup.
  void reserve(const ClipView& clip);
  // Bytes reserve() allocates for a clip.
  static size_t bytes_for(const ClipView& clip);
  // Marks the buffer empty (keeps its memory).
  void clear() { block_ = kNoBlock; valid_ = 0; }

  uint32_t block() const { return block_; }
  uint32_t first_frame() const { return block_ * frames_; }
  // Frames per block of the clip the buffer was reserved for.
  uint32_t block_frames() const { return frames_; }
  // Bit f is set when frame f of the block has been decoded.
  uint32_t valid_frames() const { return valid_; }
  // The valid_frames() mask of frames [first, first + count) of a block (first + count <= format::kMaxBlockFrames).
  static constexpr uint32_t frame_mask(uint32_t first, uint32_t count) {
    return (count >= format::kMaxBlockFrames ? ~0u : (1u << count) - 1u) << first;
  }
  static_assert(format::kMaxBlockFrames <= 32, "valid_frames() is a 32-bit mask");
  // Whether the buffer holds clip frame clip_frame decoded.
  bool holds(uint32_t clip_frame) const {
    return block_ != kNoBlock && clip_frame >= first_frame() && clip_frame - first_frame() < frames_ &&
           ((valid_ >> (clip_frame - first_frame())) & 1u);
  }
  // Animated sub-tracks and lane groups the buffer was reserved for.
  uint32_t tracks() const { return tracks_; }
  uint32_t groups() const { return groups_; }
  // All decoded values in the layout above: block_frames() rows of groups() x 32 floats. 64-byte aligned.
  std::span<const float> floats() const { return {rows(), size_t(groups_) * 32 * frames_}; }
  size_t bytes() const { return data_.size() * sizeof(float); }

 private:
  friend class Decoder;
  friend class Sampler;
  friend struct inspect::Access;  // inspect::value
  const float* rows() const;
  float* rows() { return const_cast<float*>(static_cast<const BlockBuffer*>(this)->rows()); }
  const float* row(uint32_t f) const { return rows() + size_t(f) * groups_ * 32; }

  std::vector<float> data_;
  uint32_t tracks_ = 0;
  uint32_t groups_ = 0;
  uint32_t frames_ = 1;
  uint32_t block_ = kNoBlock;
  uint32_t valid_ = 0;
};

// Instruction set of the block decoder; all give bit-identical results.
enum class Isa : uint8_t { Auto, Scalar, Sse2, Avx2 };
// The best instruction set this CPU runs.
Isa best_isa();
const char* isa_name(Isa isa);

struct DecoderOptions {
  bool verify_checksums = true;  // each block's checksum is checked the first time this decoder decodes it
  Isa isa = Isa::Auto;
  // Keep every block's parsed header, not only the last one: repeated random access (seeks, scrubbing,
  // motion matching) then skips the header parse, which is most of a seek, at about 60 bytes per animated
  // sub-track per block (Decoder::bytes(); 1.5x the compressed size of the CMU clips). Only for clips whose
  // bytes stay in place and unchanged, such as a whole file in memory; not for streaming.
  bool keep_headers = false;
};

// A decoding context. One per thread: it holds per-block scratch and the set of blocks already verified. After
// init() it never allocates, locks or throws.
class Decoder {
 public:
  // Binds the decoder to a clip. The decoder keeps its own copy of the view (ClipView is a small trivially
  // copyable value), so the view passed in may go away and the decoder may be moved; the clip's bytes must
  // outlive it. Allocates O(animated sub-tracks + blocks).
  Status init(const ClipView& clip, const DecoderOptions& options = {});

  // Decodes every frame of block b from `bytes`, the block's own bytes (ClipView::block_range says where they
  // are in the file). Fails with ChecksumMismatch, Corrupt (rates or sizes impossible) or BadArgument. The
  // header parsed last is kept for the next call on the same block and bytes, so the bytes must not change
  // in between. Cost: the block's header (O(animated sub-tracks)), then O(animated sub-tracks) per frame, plus
  // the checksum on first use (docs/performance.md has the measured figures). No allocation.
  Status decode_block(uint32_t b, std::span<const std::byte> bytes, BlockBuffer& out);
  // Same, reading the block from the view, which must hold the whole file.
  Status decode_block(uint32_t b, BlockBuffer& out) { return decode_block(b, clip_.block_bytes(b), out); }

  // Decodes only frames [frame, frame + count) of block b (frame is relative to the block), for seeks and
  // scrubbing: every sample's bit offset follows from the block's rates, so nothing else is read. Other
  // frames of `out` are marked invalid unless out already holds block b. Cost: the block header as in
  // decode_block, plus count frames.
  Status decode_frames(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, uint32_t count, BlockBuffer& out);

  // The decoder's copy of the view it was bound to (an empty view before init()).
  const ClipView& clip() const { return clip_; }
  Isa isa() const { return isa_; }
  // Heap bytes the decoder holds after init(): a byte per block and about 120 per animated sub-track (with
  // keep_headers, about 60 more per animated sub-track per block).
  size_t bytes() const;

 private:
  friend class Sampler;
  friend struct inspect::Access;  // inspect::block_rates
  Status parse(uint32_t b, std::span<const std::byte> bytes);
  // The per-lane state parse() fills, and the clip's that it reads.
  kernels::LaneBlock lane_block();
  kernels::LaneSetup lane_setup() const;

  ClipView clip_;
  DecoderOptions options_;
  Isa isa_ = Isa::Scalar;
  uint32_t track_count_ = 0;  // animated sub-tracks (lanes)
  uint32_t groups_ = 0;
  uint32_t header_bytes_ = 0;
  std::vector<uint8_t> verified_;
  // Per lane, one row of groups x 8 entries per field: the clip's setup (kernels::LaneSetup) and what
  // parse() reads from a block (kernels::LaneBlock).
  std::vector<uint32_t> setup_words_, block_words_;
  std::vector<float> setup_floats_, block_floats_;
  std::vector<uint8_t> raw_;
  std::vector<uint8_t> kept_;  // keep_headers: the blocks whose rows are parsed
  uint32_t slot_ = 0;          // the rows lane_block() gives: 0, or with keep_headers the block's own
  // The block whose header the tables hold, and the bytes it was read from.
  static constexpr uint32_t kNoParse = 0xffffffffu;
  uint32_t parsed_block_ = kNoParse;
  const uint8_t* parsed_data_ = nullptr;
};

}  // namespace animz
