#include <animz/runtime/block_decoder.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/inspect.h>

#include <cstring>
#include <type_traits>

#include "block_kernels.h"
#include "lane_layout.h"

namespace animz {

using namespace format;

namespace {

// The rows of Decoder's per-lane tables.
// kRecord0 and kRecord1 are not the clip's but the header parse's: the range records pass 1 reads for pass 2, in
// one set of rows whatever keep_headers keeps.
enum SetupWord : uint32_t { kRateBit, kDropBit, kDropMask, kRecordBit, kValid, kRecord0, kRecord1, kSetupWords };
enum BlockWord : uint32_t {
  kRate, kDropped, kStride, kPrefix0, kPrefix1, kMask0, kMask1, kMask2, kStart, kBlockWords
};
constexpr uint32_t kSetupFloats = 8;  // clip min and extent of 4 components
constexpr uint32_t kBlockFloats = 6;  // offset and scale of 3 components
// The largest block parse() accepts, so that bit positions fit 32 bits; a valid block is far smaller.
constexpr uint32_t kMaxBlockBytes = 1u << 28;

using lanes::table_width;

// The per-block rows as the kernels see them; width = table_width(groups).
kernels::LaneBlock lane_rows(uint32_t* words, float* floats, uint8_t* raw, uint32_t* records, uint32_t width) {
  return {words + kRate * width,
          words + kDropped * width,
          words + kStride * width,
          {words + kPrefix0 * width, words + kPrefix1 * width},
          {words + kMask0 * width, words + kMask1 * width, words + kMask2 * width},
          {records, records + width},
          {floats, floats + 2 * width, floats + 4 * width},
          {floats + width, floats + 3 * width, floats + 5 * width},
          words + kStart * width,
          raw};
}

}  // namespace

const float* BlockBuffer::rows() const {
  const auto p = reinterpret_cast<uintptr_t>(data_.data());
  return reinterpret_cast<const float*>((p + 63) & ~uintptr_t(63));
}

void BlockBuffer::reserve(const ClipView& clip) {
  lanes::Layout l;
  if (lanes::layout(clip, l) != Status::Ok) l = {};
  groups_ = l.groups;
  frames_ = clip.block_frames();
  tracks_ = l.lanes;
  data_.assign(lanes::buffer_floats(groups_, frames_) + 16, 0.0f);  // 16 more for the 64-byte alignment
  clear();
}

size_t BlockBuffer::bytes_for(const ClipView& clip) {
  const uint32_t groups = (clip.animated_count() + lanes::kWidth - 1) / lanes::kWidth;
  return (lanes::buffer_floats(groups, clip.block_frames()) + 16) * sizeof(float);
}


Isa best_isa() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return Isa::Avx2;
  return Isa::Sse2;
#else
  return Isa::Scalar;
#endif
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::Auto: return "auto";
    case Isa::Scalar: return "scalar";
    case Isa::Sse2: return "sse2";
    case Isa::Avx2: return "avx2";
  }
  return "?";
}

Status resolve_isa(Isa requested, Isa& out) {
  const Isa best = best_isa();
  out = requested == Isa::Auto ? best : requested;
  if (out == Isa::Avx2 && best != Isa::Avx2) return Status::BadArgument;
  if (out == Isa::Sse2 && best == Isa::Scalar) return Status::BadArgument;
  return Status::Ok;
}

static_assert(std::is_trivially_copyable_v<ClipView>, "Decoder keeps its ClipView by value");

Status Decoder::init(const ClipView& clip, const DecoderOptions& options) {
  clip_ = clip;
  options_ = options;
  if (Status s = resolve_isa(options.isa, isa_); s != Status::Ok) return s;
  lanes::Layout l;
  if (Status s = lanes::layout(clip, l); s != Status::Ok) return s;
  const uint32_t n = l.lanes, width = table_width(l.groups);
  track_count_ = n;
  groups_ = l.groups;
  verified_.assign(clip.block_count(), 0);
  parsed_block_ = kNoParse;
  const bool drop_largest = clip.flags() & kFlagDropLargest;
  uint64_t rotations = 0;
  for (uint32_t lane = 0; lane < n; ++lane) rotations += l.rotation[lane] & 1u;
  const uint64_t header_bits = uint64_t(n) * kRateBits + (drop_largest ? rotations * 2 : 0);
  header_bytes_ = uint32_t((header_bits + 7) / 8);
  setup_words_.assign(size_t(kSetupWords) * width, 0);
  setup_floats_.assign(size_t(kSetupFloats) * width, 0.0f);
  // One set of per-block rows, or with keep_headers one per block.
  const size_t slots = options.keep_headers ? clip.block_count() : 1;
  block_words_.assign(size_t(kBlockWords) * width * slots, 0);
  block_floats_.assign(size_t(kBlockFloats) * width * slots, 0.0f);
  raw_.assign(size_t(groups_) * slots, 0);
  kept_.assign(options.keep_headers ? clip.block_count() : 0, 0);
  slot_ = 0;
  uint32_t rotations_before = 0;
  for (uint32_t lane = 0; lane < width; ++lane) {
    uint32_t* w = &setup_words_[lane];
    // A rotation's dropped component sits at 2 bits per rotation after the rates, in file order. Every lane
    // holds the position of the next rotation's field, so that a lane vector's fields start at its first lane's.
    if (drop_largest) w[kDropBit * width] = n * kRateBits + rotations_before * 2;
    // Records are 6 bytes apart in lane order, padding lanes too (their fields are masked off or meet zero clip
    // ranges), so that a lane vector's records are one run of bytes.
    w[kRecordBit * width] = (header_bytes_ + lane * kRangeRecordBytes) * 8;
    if (lane >= n) continue;
    const inspect::AnimatedTrack& t = l.tracks[lane];
    w[kRateBit * width] = lane * kRateBits;
    if (t.sub_track == kRotation && drop_largest) {
      w[kDropMask * width] = ~0u;
      ++rotations_before;
    }
    w[kValid * width] = ~0u;
    for (uint32_t c = 0; c < t.range_components; ++c)
      inspect::clip_range(clip, t.clip_range + c, setup_floats_[(2 * c) * width + lane], setup_floats_[(2 * c + 1) * width + lane]);
  }
  return Status::Ok;
}

kernels::LaneBlock Decoder::lane_block() {
  const uint32_t width = table_width(groups_);
  return lane_rows(block_words_.data() + size_t(slot_) * kBlockWords * width,
                   block_floats_.data() + size_t(slot_) * kBlockFloats * width, raw_.data() + size_t(slot_) * groups_,
                   setup_words_.data() + kRecord0 * width, width);
}

kernels::LaneSetup Decoder::lane_setup() const {
  const uint32_t width = table_width(groups_);
  const uint32_t* sw = setup_words_.data();
  const float* sf = setup_floats_.data();
  return {sw + kRateBit * width, sw + kDropBit * width, sw + kDropMask * width, sw + kRecordBit * width, sw + kValid * width,
          {sf, sf + 2 * width, sf + 4 * width, sf + 6 * width},
          {sf + width, sf + 3 * width, sf + 5 * width, sf + 7 * width}};
}

// Reads block b's rates and ranges into the per-lane state, checking that every sample lies inside the block.
Status Decoder::parse(uint32_t b, std::span<const std::byte> bytes) {
  if (b >= clip_.block_count()) return Status::BadArgument;
  const BlockRange range = clip_.block_range(b);
  if (bytes.size() != range.size) return Status::BadArgument;
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
  if (options_.verify_checksums && !verified_[b]) {
    if (checksum(p, bytes.size()) != range.checksum) return Status::ChecksumMismatch;
    verified_[b] = 1;
  }
  const kernels::Kernels& k = kernels::kernels(isa_);
  if (options_.keep_headers) {
    slot_ = b;
    if (kept_[b]) return Status::Ok;
  } else {
    // The same block from the same bytes again (scrubbing, a seek then playback): its header is parsed already.
    if (b == parsed_block_ && p == parsed_data_) return Status::Ok;
    parsed_block_ = kNoParse;
  }
  const uint32_t n = track_count_;
  if (n == 0) return Status::Ok;
  const uint64_t first_sample = (uint64_t(header_bytes_) + uint64_t(n) * kRangeRecordBytes) * 8;
  if (first_sample > uint64_t(bytes.size()) * 8 || bytes.size() >= kMaxBlockBytes) return Status::Corrupt;
  const kernels::LaneBlock blk = lane_block();
  const kernels::LaneSetup setup = lane_setup();
  k.parse({p, uint32_t(bytes.size())}, setup, blk, groups_);
  if (bytes.size() < 8) std::memset(blk.raw, 1, groups_);  // too small for 8-byte loads
  // Samples follow in file order, each track's frames one after another.
  const uint32_t frames = clip_.block_frames(b);
  uint64_t bit = first_sample;
  for (uint32_t lane = 0; lane < n; ++lane) {
    blk.start[lane] = uint32_t(bit);
    bit += uint64_t(frames) * blk.stride[lane];
  }
  if (bit > uint64_t(bytes.size()) * 8) return Status::Corrupt;
  k.affines(setup, blk, groups_);
  if (options_.keep_headers) kept_[b] = 1;
  parsed_block_ = b;
  parsed_data_ = p;
  return Status::Ok;
}

Status Decoder::decode_block(uint32_t b, std::span<const std::byte> bytes, BlockBuffer& out) {
  return decode_frames(b, bytes, 0, clip_.block_frames(b), out);
}

Status Decoder::decode_frames(uint32_t b, std::span<const std::byte> bytes, uint32_t frame, uint32_t count,
                              BlockBuffer& out) {
  if (Status s = parse(b, bytes); s != Status::Ok) return s;
  const uint32_t frames = clip_.block_frames(b);
  if (count == 0 || frame >= frames || count > frames - frame) return Status::BadArgument;
  if (out.groups_ != groups_ || out.tracks() != track_count_ || out.frames_ != clip_.block_frames())
    return Status::BadArgument;
  if (groups_ > 0) {
    const kernels::LaneBlock blk = lane_block();
    kernels::kernels(isa_).decode({reinterpret_cast<const uint8_t*>(bytes.data()), uint32_t(bytes.size())}, blk,
                                  groups_, frame, frame + count, out.rows());
  }
  if (out.block_ != b || count == frames) out.valid_ = 0;
  out.block_ = b;
  out.valid_ |= BlockBuffer::frame_mask(frame, count);
  return Status::Ok;
}

size_t Decoder::bytes() const {
  return verified_.size() +
         (setup_words_.size() + block_words_.size()) * sizeof(uint32_t) +
         (setup_floats_.size() + block_floats_.size()) * sizeof(float) + raw_.size() + kept_.size();
}

}  // namespace animz
