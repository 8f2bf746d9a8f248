// animz runtime: a validated, read-only view of a compressed clip over bytes the caller owns.
#pragma once

#include <animz/runtime/format.h>
#include <animz/runtime/status.h>
#include <animz/runtime/transform.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace animz {

namespace inspect {
struct Access;
}

// Where a block's bytes are in the file.
struct BlockRange {
  uint64_t offset = 0;
  uint32_t size = 0;
  uint32_t checksum = 0;
};

class ClipView {
 public:
  // Validates the header, every section and the block index (offsets increasing and inside file_size) and
  // checks the metadata checksum. Reads every version from format::kOldestVersion to format::kVersion.
  // `bytes` must hold at least the metadata (metadata_size bytes); it may hold the whole file, in which case
  // blocks can be read straight from it. Nothing is copied; bytes must outlive the view. Safe for untrusted
  // input: every failure is a Status. Cost: O(joints + blocks + metadata records), no allocation.
  static Status open(std::span<const std::byte> bytes, ClipView& out);
  // What the first bytes of a file (format::kPeekBytes, or the whole file when shorter) say its sizes are,
  // after the checks open() makes on them (magic, version, header size, metadata_size >= header and <=
  // file_size). Lets a reader fetch exactly the bytes a file claims, and report a short file or trailing
  // bytes, before reading the rest. Truncated when `header` holds less than the version's fixed header (64
  // bytes for version 1, 32 for version 2). Safe for untrusted input; O(1).
  static Status peek_sizes(std::span<const std::byte> header, uint32_t& metadata_size, uint64_t& file_size);

  // The file's format version (format::kVersion or an older one this runtime reads).
  uint16_t version() const { return version_; }
  format::TrackType track_type() const { return format::TrackType(track_type_); }
  uint32_t joint_count() const { return joint_count_; }
  uint32_t frame_count() const { return frame_count_; }
  uint32_t block_count() const { return block_count_; }
  float sample_rate() const { return sample_rate_; }
  // Seconds from the first frame to the last.
  float duration() const { return frame_count_ > 1 ? float(frame_count_ - 1) / sample_rate_ : 0.0f; }
  uint32_t flags() const { return flags_; }
  // An additive clip: its default sub-tracks are the identity, not the rest pose (format::kFlagAdditive).
  bool additive() const { return (flags_ & format::kFlagAdditive) != 0; }
  uint32_t metadata_size() const { return metadata_size_; }
  uint64_t file_size() const { return file_size_; }
  uint64_t skeleton_hash() const { return skeleton_hash_; }
  uint32_t animated_count() const { return animated_count_; }
  uint32_t constant_count() const { return constant_count_; }

  // The clip's name and the file it was made from, as the compressor was given them (UTF-8, not checked);
  // empty when not recorded (always, in version 1). They point into the view's bytes.
  std::string_view clip_name() const { return text(name_offset_, name_size_); }
  std::string_view source_name() const { return text(source_offset_, source_size_); }
  // Seconds: where the clip's first frame was on its source's timeline (0 when not recorded).
  double start_time() const { return start_time_; }

  // Frames per block (16 unless the writer chose otherwise; at most format::kMaxBlockFrames).
  uint32_t block_frames() const { return block_frames_; }
  // First frame of block b, its frame count (block_frames(), or fewer for the last block) and the block that
  // holds a frame.
  uint32_t block_first_frame(uint32_t b) const { return b * block_frames_; }
  uint32_t block_frames(uint32_t b) const {
    const uint32_t rest = b < block_count_ ? frame_count_ - b * block_frames_ : 0;
    return rest < block_frames_ ? rest : block_frames_;
  }
  uint32_t block_of(uint32_t frame) const { return frame / block_frames_; }
  BlockRange block_range(uint32_t b) const;
  // The block's bytes when the view holds the whole file, else an empty span.
  std::span<const std::byte> block_bytes(uint32_t b) const;

  format::TrackKind kind(uint32_t joint, uint32_t sub_track) const;
  // Writes every constant sub-track's value into pose (joint_count entries); other sub-tracks are untouched.
  Status apply_constants(std::span<Transform> pose) const;

  // The scalar-track record's body (format::v2::kScalarTracks), empty when the clip has none; ScalarTracks::init
  // validates it (animz/runtime/scalar_tracks.h).
  std::span<const std::byte> scalar_record() const { return {bytes_ + scalar_offset_, scalar_size_}; }

  // The embedded skeleton, when kFlagSkeleton is set.
  bool has_skeleton() const { return skeleton_offset_ != 0; }
  int32_t parent(uint32_t joint) const;
  Transform rest(uint32_t joint) const;
  std::string_view joint_name(uint32_t joint) const;

  const std::byte* data() const { return bytes_; }
  size_t size() const { return size_; }

 private:
  friend struct inspect::Access;  // inspect.h: the clip ranges, animated sub-tracks and section sizes, for tools
  static Status open_v1(const std::byte* p, uint64_t size, ClipView& v);
  static Status open_v2(const std::byte* p, uint64_t size, ClipView& v);
  // The sections from kinds to the skeleton, laid out alike in every version (v1 pads kinds and drops to 4).
  Status open_sections(uint64_t at, bool pad, uint32_t skeleton_offset);
  std::string_view text(uint32_t offset, uint32_t size) const {
    return {reinterpret_cast<const char*>(bytes_) + offset, size};
  }

  const std::byte* bytes_ = nullptr;
  size_t size_ = 0;
  uint16_t version_ = 0;
  uint8_t track_type_ = 0;
  uint32_t flags_ = 0, joint_count_ = 0, frame_count_ = 0, block_count_ = 0, block_frames_ = 1;
  uint32_t animated_count_ = 0, constant_count_ = 0, metadata_size_ = 0;
  float sample_rate_ = 0.0f;
  uint64_t file_size_ = 0, skeleton_hash_ = 0;
  double start_time_ = 0.0;
  uint32_t header_size_ = 0, records_end_ = 0;
  uint32_t name_offset_ = 0, name_size_ = 0, source_offset_ = 0, source_size_ = 0;
  uint32_t scalar_offset_ = 0, scalar_size_ = 0;
  uint32_t kinds_offset_ = 0, const_index_offset_ = 0, constants_offset_ = 0, ranges_offset_ = 0;
  // The block index: u32 start offsets of blocks 1 .. count-1 from block_offsets_ (block 0 starts at
  // metadata_size, the last ends at file_size), then count u32 checksums from block_checksums_.
  uint32_t block_index_offset_ = 0, block_offsets_ = 0, block_checksums_ = 0, block_index_end_ = 0;
  uint32_t skeleton_offset_ = 0, names_offset_ = 0, skeleton_end_ = 0;
  uint32_t const_rotation_count_ = 0;
  uint32_t rotation_pairs_ = 0;  // version 2: rotation clip range pairs stored as u16 codes
};

// FNV-1a 64 over the joint names, parents and rest pose: identifies the skeleton a clip was compressed for, so
// an engine can check that its own skeleton matches. names and rest hold joint_count entries.
uint64_t skeleton_hash(std::span<const std::string_view> names, std::span<const int32_t> parents,
                       std::span<const Transform> rest);

}  // namespace animz
