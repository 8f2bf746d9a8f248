// animz runtime: decodes one block (up to 16 frames) of a compressed clip into a caller-owned buffer.
#pragma once

#include <animz/runtime/clip_view.h>

#include <cstdint>
#include <span>
#include <vector>

namespace animz {

// The decoded frames of one block: for every animated sub-track, 4 components x 16 frames of float32
// (structure of arrays: all 16 x values, then y, z, w; translations and scales leave w unused).
class BlockBuffer {
 public:
  static constexpr uint32_t kNoBlock = 0xffffffffu;
  static constexpr uint32_t kTrackFloats = 4 * format::kBlockFrames;

  // Sizes the buffer for a clip: 256 bytes per animated sub-track. The only allocation; do it at setup.
  void reserve(const ClipView& clip);
  // Marks the buffer empty (keeps its memory).
  void clear() { block_ = kNoBlock; valid_ = 0; }

  uint32_t block() const { return block_; }
  uint32_t first_frame() const { return block_ * format::kBlockFrames; }
  // Bit f is set when frame f of the block has been decoded.
  uint32_t valid_frames() const { return valid_; }
  bool holds(uint32_t clip_frame) const {
    return block_ != kNoBlock && clip_frame >= first_frame() && clip_frame - first_frame() < 16 &&
           ((valid_ >> (clip_frame - first_frame())) & 1u);
  }
  // The 4 x 16 values of animated sub-track `track` (file order, see ClipView::animated_tracks).
  const float* track(uint32_t track) const { return data_.data() + size_t(track) * kTrackFloats; }
  float* track(uint32_t track) { return data_.data() + size_t(track) * kTrackFloats; }
  size_t capacity_tracks() const { return data_.size() / kTrackFloats; }
  size_t bytes() const { return data_.size() * sizeof(float); }

 private:
  friend class Decoder;
  std::vector<float> data_;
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
};

// A decoding context. One per thread: it holds per-block scratch and the set of blocks already verified. After
// init() it never allocates, locks or throws.
class Decoder {
 public:
  // Binds the decoder to a clip (which must outlive it). Allocates O(animated sub-tracks + blocks).
  Status init(const ClipView& clip, const DecoderOptions& options = {});

  // Decodes every frame of block b from `bytes`, the block's own bytes (ClipView::block_range says where they
  // are in the file). Fails with ChecksumMismatch, Corrupt (rates or sizes impossible) or BadArgument.
  // Cost: about 1 ns per animated component per frame (AVX2), plus the checksum on first use.
  Status decode_block(uint32_t b, std::span<const std::byte> bytes, BlockBuffer& out);
  // Same, reading the block from the view, which must hold the whole file.
  Status decode_block(uint32_t b, BlockBuffer& out) { return decode_block(b, clip_->block_bytes(b), out); }

  // Decodes only frames [frame, frame + count) of block b (frame is relative to the block; count 1 or 2),
  // for seeks and scrubbing: every sample's bit offset follows from the block's rates, so nothing else is
  // read. Other frames of `out` are marked invalid unless out already holds block b.
  Status decode_frames(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, uint32_t count, BlockBuffer& out);

  // The 4-bit rate index (format::kBitRates) of every animated sub-track in block b, for tools.
  Status block_rates(uint32_t b, std::span<const std::byte> bytes, std::span<uint8_t> rates);

  const ClipView& clip() const { return *clip_; }
  std::span<const AnimatedTrack> tracks() const { return tracks_; }
  Isa isa() const { return isa_; }

 private:
  Status parse(uint32_t b, std::span<const std::byte> bytes);

  const ClipView* clip_ = nullptr;
  DecoderOptions options_;
  Isa isa_ = Isa::Scalar;
  std::vector<AnimatedTrack> tracks_;
  std::vector<uint8_t> verified_;
  // Per animated sub-track, filled by parse(): rate index, dropped component, first sample bit, affines.
  std::vector<uint8_t> rate_, dropped_;
  std::vector<uint64_t> bit_;
  std::vector<uint8_t> bits_;  // 3 component widths per sub-track
  std::vector<float> affine_;  // 3 x (offset, scale) per sub-track
  std::vector<float> clip_ranges_;  // 4 x (min, extent) per sub-track
  uint32_t header_bytes_ = 0;
};

}  // namespace animz
