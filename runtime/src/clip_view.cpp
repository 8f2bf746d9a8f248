#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_view.h>

#include <cmath>
#include <cstring>

#include <animz/runtime/detail/quantize.h>

#include "byte_io.h"

namespace animz {

using namespace format;
using io::load;

namespace {
double square(float x) { return double(x) * double(x); }
}  // namespace

const char* describe(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::Truncated: return "file is truncated";
    case Status::BadMagic: return "not an animz clip (bad magic)";
    case Status::UnsupportedVersion: return "unsupported format version";
    case Status::Corrupt: return "file is corrupt (impossible count, offset or value)";
    case Status::ChecksumMismatch: return "checksum mismatch";
    case Status::BadArgument: return "bad argument";
    case Status::NoRestPose: return "clip needs a rest pose: it has no skeleton section and none was given";
  }
  return "unknown status";
}

namespace {

// A LEB128 unsigned integer of at most 5 bytes below end; false when it runs past end or overflows 32 bits.
bool read_varint(const std::byte* p, uint64_t& at, uint64_t end, uint32_t& out) {
  uint64_t v = 0;
  for (uint32_t i = 0; i < 5; ++i) {
    if (at >= end) return false;
    const uint8_t b = load<uint8_t>(p + at++);
    v |= uint64_t(b & 0x7fu) << (7 * i);
    if (!(b & 0x80u)) {
      out = uint32_t(v);
      return v <= 0xffffffffu;
    }
  }
  return false;
}

}  // namespace

Status ClipView::peek_sizes(std::span<const std::byte> header, uint32_t& metadata_size, uint64_t& file_size) {
  metadata_size = 0;
  file_size = 0;
  const std::byte* p = header.data();
  const uint64_t size = header.size();
  if (size < 4 || std::memcmp(p, kMagic, 4) != 0) return size < 4 ? Status::Truncated : Status::BadMagic;
  if (size < 6) return Status::Truncated;
  const uint16_t version = load<uint16_t>(p + 4);
  uint32_t m = 0, header_size = 0;
  uint64_t f = 0;
  if (version == 1) {
    header_size = v1::kHeaderSize;
    if (size < header_size) return Status::Truncated;
    if (load<uint16_t>(p + v1::kHeaderSizeOffset) != v1::kHeaderSize) return Status::Corrupt;
    m = load<uint32_t>(p + v1::kMetadataSizeOffset);
    f = load<uint64_t>(p + v1::kFileSizeOffset);
  } else if (version == 2) {
    header_size = v2::kHeaderSize;
    if (size < header_size) return Status::Truncated;
    m = load<uint32_t>(p + v2::kMetadataSizeOffset);
    f = load<uint32_t>(p + v2::kFileSizeOffset);
  } else {
    return Status::UnsupportedVersion;
  }
  if (m < header_size || f < m) return Status::Corrupt;
  metadata_size = m;
  file_size = f;
  return Status::Ok;
}

// The one place that dispatches on the version: each reads its header into the view, then the sections.
Status ClipView::open(std::span<const std::byte> bytes, ClipView& out) {
  out = ClipView{};
  const std::byte* p = bytes.data();
  const uint64_t size = bytes.size();
  if (size < 4 || std::memcmp(p, kMagic, 4) != 0) return size < 4 ? Status::Truncated : Status::BadMagic;
  if (size < 6) return Status::Truncated;
  ClipView v;
  v.bytes_ = p;
  v.size_ = size_t(size);
  v.version_ = load<uint16_t>(p + 4);
  Status s = Status::UnsupportedVersion;
  if (v.version_ == 1) s = open_v1(p, size, v);
  else if (v.version_ == 2) s = open_v2(p, size, v);
  if (s == Status::Ok) out = v;
  return s;
}

// The checks every version makes of its header fields, once they are in the view.
static Status check_header(const ClipView& v, uint32_t block_count) {
  // A clip of scalar tracks only has no joint; every other has at least one.
  if ((v.joint_count() == 0) != (v.track_type() == kScalarsOnly)) return Status::Corrupt;
  if (v.joint_count() > kMaxJoints || v.frame_count() == 0) return Status::Corrupt;
  // Also refuses NaN; a denormal rate would make the duration infinite (found by fuzz_streaming).
  if (!(v.sample_rate() >= float(kMinSampleRate) && v.sample_rate() <= float(kMaxSampleRate))) return Status::Corrupt;
  if (v.block_frames() == 0 || v.block_frames() > kMaxBlockFrames) return Status::Corrupt;
  if (block_count != (uint64_t(v.frame_count()) + v.block_frames() - 1) / v.block_frames()) return Status::Corrupt;
  return Status::Ok;
}

Status ClipView::open_v1(const std::byte* p, uint64_t size, ClipView& v) {
  using namespace v1;
  if (size < kHeaderSize) return Status::Truncated;
  if (load<uint16_t>(p + kHeaderSizeOffset) != kHeaderSize) return Status::Corrupt;
  v.header_size_ = v.records_end_ = kHeaderSize;
  v.flags_ = load<uint32_t>(p + kFlagsOffset);
  v.joint_count_ = load<uint32_t>(p + kJointCountOffset);
  v.frame_count_ = load<uint32_t>(p + kFrameCountOffset);
  v.sample_rate_ = load<float>(p + kSampleRateOffset);
  v.block_frames_ = v1::kBlockFrames;
  v.block_count_ = load<uint32_t>(p + kBlockCountOffset);
  v.animated_count_ = load<uint32_t>(p + kAnimatedCountOffset);
  v.constant_count_ = load<uint32_t>(p + kConstantCountOffset);
  v.metadata_size_ = load<uint32_t>(p + kMetadataSizeOffset);
  v.file_size_ = load<uint64_t>(p + kFileSizeOffset);
  v.skeleton_hash_ = load<uint64_t>(p + kSkeletonHashOffset);
  const uint32_t skeleton_offset = load<uint32_t>(p + kSkeletonOffset);

  if ((v.flags_ & ~kKnownFlags) != 0) return Status::Corrupt;
  if (Status s = check_header(v, v.block_count_); s != Status::Ok) return s;
  if (uint64_t(v.animated_count_) + v.constant_count_ > uint64_t(v.joint_count_) * 3) return Status::Corrupt;
  if (v.metadata_size_ < kHeaderSize || v.file_size_ < v.metadata_size_) return Status::Corrupt;
  if (size < v.metadata_size_) return Status::Truncated;
  if (metadata_checksum(p, v.metadata_size_) != load<uint32_t>(p + kMetadataChecksumOffset))
    return Status::ChecksumMismatch;
  // Counts the header states: open_sections() recounts them from the kinds.
  const uint32_t animated = v.animated_count_, constant = v.constant_count_;
  if (Status s = v.open_sections(kHeaderSize, true, skeleton_offset); s != Status::Ok) return s;
  if (animated != v.animated_count_ || constant != v.constant_count_) return Status::Corrupt;
  // Version 1's index also lists block 0's start and the file's end.
  if (load<uint32_t>(p + v.block_index_offset_) != v.metadata_size_ ||
      load<uint32_t>(p + v.block_offsets_ + (v.block_count_ - 1) * 4) != v.file_size_)
    return Status::Corrupt;
  return Status::Ok;
}

Status ClipView::open_v2(const std::byte* p, uint64_t size, ClipView& v) {
  using namespace v2;
  if (size < kHeaderSize) return Status::Truncated;
  v.header_size_ = kHeaderSize;
  v.flags_ = load<uint16_t>(p + kFlagsOffset);
  v.track_type_ = load<uint8_t>(p + kTrackTypeOffset);
  v.block_frames_ = load<uint8_t>(p + kBlockFramesOffset);
  v.joint_count_ = load<uint16_t>(p + kJointCountOffset);
  v.frame_count_ = load<uint32_t>(p + kFrameCountOffset);
  v.sample_rate_ = load<float>(p + kSampleRateOffset);
  v.metadata_size_ = load<uint32_t>(p + kMetadataSizeOffset);
  v.file_size_ = load<uint32_t>(p + kFileSizeOffset);
  if ((v.flags_ & ~kKnownFlags) != 0) return Status::Corrupt;
  if (v.track_type_ != kTransforms && v.track_type_ != kScalarsOnly) return Status::UnsupportedVersion;
  if (v.block_frames_ == 0) return Status::Corrupt;
  v.block_count_ = uint32_t((uint64_t(v.frame_count_) + v.block_frames_ - 1) / v.block_frames_);
  if (Status s = check_header(v, v.block_count_); s != Status::Ok) return s;
  if (v.metadata_size_ < kHeaderSize || v.file_size_ < v.metadata_size_) return Status::Corrupt;
  if (size < v.metadata_size_) return Status::Truncated;
  if (metadata_checksum(p, v.metadata_size_) != load<uint32_t>(p + kMetadataChecksumOffset))
    return Status::ChecksumMismatch;

  // Metadata records: known ones once each and of their size, unknown ones skipped unless required.
  uint64_t at = kHeaderSize;
  uint32_t seen = 0, name_prefix = 0;
  for (;;) {
    if (at >= v.metadata_size_) return Status::Corrupt;
    const uint8_t tag = load<uint8_t>(p + at++);
    if (tag == kEnd) break;
    uint32_t len = 0;
    if (!read_varint(p, at, v.metadata_size_, len) || len > v.metadata_size_ - at) return Status::Corrupt;
    const uint32_t body = uint32_t(at);
    at += len;
    if (tag < 32) {
      if (seen & (1u << tag)) return Status::Corrupt;
      seen |= 1u << tag;
    }
    switch (tag) {
      case kClipName: v.name_offset_ = body, v.name_size_ = len; break;
      case kSourceName: v.source_offset_ = body, v.source_size_ = len; break;
      case kStartTime:
        if (len != 8) return Status::Corrupt;
        v.start_time_ = load<double>(p + body);
        if (!std::isfinite(v.start_time_)) return Status::Corrupt;
        break;
      case kSkeletonHash:
        if (len != 8) return Status::Corrupt;
        v.skeleton_hash_ = load<uint64_t>(p + body);
        break;
      case kNamePrefix: {
        uint64_t from = body;
        if (!read_varint(p, from, body + len, name_prefix) || from != body + len) return Status::Corrupt;
        break;
      }
      case kScalarTracks: v.scalar_offset_ = body, v.scalar_size_ = len; break;  // ScalarTracks::init reads it
      default:
        if (tag & kTagRequired) return Status::UnsupportedVersion;
    }
  }
  // A clip name given as a prefix of the source name: never beside a clip name record, never past the source.
  if (seen & (1u << kNamePrefix)) {
    if ((seen & (1u << kClipName)) || !(seen & (1u << kSourceName)) || name_prefix > v.source_size_)
      return Status::Corrupt;
    v.name_offset_ = v.source_offset_, v.name_size_ = name_prefix;
  }
  v.records_end_ = uint32_t(at);
  if (v.track_type_ == kScalarsOnly && v.scalar_offset_ == 0) return Status::Corrupt;
  return v.open_sections(at, false, 0);
}

// Kinds, constant drops, constants, clip ranges, block index and skeleton from `at`. Version 1 pads kinds and
// drops to 4 bytes and names its skeleton's offset in the header (skeleton_offset); version 2 packs them.
Status ClipView::open_sections(uint64_t at, bool pad, uint32_t skeleton_offset) {
  const std::byte* p = bytes_;
  auto align = [pad](uint64_t x) -> uint64_t { return pad ? io::align4(x) : x; };
  // Kinds: 2 bits per sub-track.
  kinds_offset_ = uint32_t(at);
  const uint32_t sub_tracks = joint_count_ * 3;
  at = align(at + (uint64_t(sub_tracks) * 2 + 7) / 8);
  if (at > metadata_size_) return Status::Corrupt;
  uint32_t animated = 0, constant = 0, const_rot = 0, rotation_pairs = 0;
  uint64_t range_floats = 0;
  for (uint32_t s = 0; s < sub_tracks; ++s) {
    const uint32_t k = (uint32_t(load<uint8_t>(p + kinds_offset_ + s / 4)) >> ((s % 4) * 2)) & 3u;
    if (k == 3) return Status::Corrupt;
    if (k == kAnimated) {
      ++animated;
      // Version 2 keeps rotation ranges as u16 codes, before the float ones.
      if (!pad && s % 3 == kRotation) rotation_pairs += clip_range_components(flags_, kRotation);
      else range_floats += 2 * clip_range_components(flags_, s % 3);
    } else if (k == kConstant) {
      ++constant;
      if (s % 3 == kRotation) ++const_rot;
    }
  }
  animated_count_ = animated;
  constant_count_ = constant;
  const_rotation_count_ = const_rot;
  const_index_offset_ = uint32_t(at);
  at = align(at + (uint64_t(const_rot) * 2 + 7) / 8);
  constants_offset_ = uint32_t(at);
  at += uint64_t(constant) * 12;
  ranges_offset_ = uint32_t(at);
  rotation_pairs_ = rotation_pairs;
  at += uint64_t(rotation_pairs) * 4 + range_floats * 4;
  block_index_offset_ = uint32_t(at);
  if (pad) {  // version 1: every block's start and the end, then the checksums
    block_offsets_ = uint32_t(at + 4);
    at += uint64_t(block_count_) * 8 + 4;
  } else {
    block_offsets_ = uint32_t(at);
    at += uint64_t(block_count_) * 8 - 4;
  }
  block_checksums_ = uint32_t(at - uint64_t(block_count_) * 4);
  block_index_end_ = uint32_t(at);
  if (at > metadata_size_) return Status::Corrupt;

  for (uint32_t i = 0; i < constant * 3; ++i)
    if (!std::isfinite(load<float>(p + constants_offset_ + i * 4))) return Status::Corrupt;
  for (uint32_t i = 0; i < rotation_pairs; ++i)  // codes keep the range inside [-1, 1]
    if (uint32_t(load<uint16_t>(p + ranges_offset_ + i * 4)) + load<uint16_t>(p + ranges_offset_ + i * 4 + 2) > 65535)
      return Status::Corrupt;
  const uint64_t floats_at = ranges_offset_ + uint64_t(rotation_pairs) * 4;
  for (uint64_t i = 0; i < range_floats; ++i) {
    const float x = load<float>(p + floats_at + i * 4);
    if (!std::isfinite(x) || (i % 2 == 1 && x < 0.0f)) return Status::Corrupt;
  }
  // Rotations as only unit quaternions make them (the one rule every reader and tool applies): a constant's
  // kept components leave a dropped one to rebuild, and every component's clip range lies in [-1, 1].
  for (uint32_t s = 0, c = 0, r = 0; s < sub_tracks; ++s) {
    const uint32_t k = (uint32_t(load<uint8_t>(p + kinds_offset_ + s / 4)) >> ((s % 4) * 2)) & 3u;
    const bool rotation = s % 3 == kRotation;
    if (k == kConstant) {
      double kept = 0.0;
      for (uint32_t i = 0; i < 3; ++i) kept += square(load<float>(p + constants_offset_ + c * 12 + i * 4));
      if (rotation && !(kept <= 1.0 + kUnitTolerance)) return Status::Corrupt;
      ++c;
    } else if (k == kAnimated && pad) {  // version 1 (version 2's rotation codes are checked above)
      const uint32_t n = clip_range_components(flags_, s % 3);
      for (uint32_t i = 0; rotation && i < n; ++i) {
        const float min = load<float>(p + ranges_offset_ + (r + i) * 8);
        const float extent = load<float>(p + ranges_offset_ + (r + i) * 8 + 4);
        if (!(min >= -1.0f - kUnitTolerance && double(min) + extent <= 1.0 + kUnitTolerance)) return Status::Corrupt;
      }
      r += n;
    }
  }

  // Block starts increase from the end of the metadata to file_size.
  uint64_t prev = metadata_size_;
  for (uint32_t b = 1; b < block_count_; ++b) {
    const uint64_t off = load<uint32_t>(p + block_offsets_ + (b - 1) * 4);
    if (off < prev || off > file_size_) return Status::Corrupt;
    if ((flags_ & kFlagPageAligned) && off % kPageSize != 0) return Status::Corrupt;
    prev = off;
  }
  if ((flags_ & kFlagPageAligned) && metadata_size_ % kPageSize != 0) return Status::Corrupt;

  if (flags_ & kFlagSkeleton) {
    const uint64_t expected = align(at);
    if (pad && skeleton_offset != expected) return Status::Corrupt;  // version 1 names it in the header
    skeleton_offset = uint32_t(expected);
    uint64_t s = skeleton_offset + uint64_t(joint_count_) * (4 + 40);
    if (s > metadata_size_) return Status::Corrupt;
    for (uint32_t j = 0; j < joint_count_; ++j) {
      const int32_t parent = load<int32_t>(p + skeleton_offset + j * 4);
      if (parent < -1 || parent >= int32_t(j)) return Status::Corrupt;
    }
    for (uint32_t i = 0; i < joint_count_ * 10; ++i)
      if (!std::isfinite(load<float>(p + skeleton_offset + joint_count_ * 4 + i * 4))) return Status::Corrupt;
    for (uint32_t j = 0; j < joint_count_; ++j) {  // rest rotations are unit quaternions
      double norm = 0.0;
      for (uint32_t i = 0; i < 4; ++i)
        norm += square(load<float>(p + skeleton_offset + joint_count_ * 4 + j * 40 + i * 4));
      if (!(std::fabs(norm - 1.0) <= kUnitTolerance)) return Status::Corrupt;
    }
    names_offset_ = uint32_t(s);
    for (uint32_t j = 0; j < joint_count_; ++j) {
      if (s + 2 > metadata_size_) return Status::Corrupt;
      s += 2 + load<uint16_t>(p + s);
      if (s > metadata_size_) return Status::Corrupt;
    }
    skeleton_offset_ = skeleton_offset;
    skeleton_end_ = uint32_t(s);
  } else if (skeleton_offset != 0) {
    return Status::Corrupt;
  }
  // Version 2 packs its metadata: nothing after the last section but page padding.
  if (!pad) {
    uint64_t end = has_skeleton() ? skeleton_end_ : block_index_end_;
    if (flags_ & kFlagPageAligned) end = (end + kPageSize - 1) / kPageSize * kPageSize;
    if (end != metadata_size_) return Status::Corrupt;
  }
  return Status::Ok;
}

BlockRange ClipView::block_range(uint32_t b) const {
  if (b >= block_count_) return {};
  const uint32_t a = b == 0 ? metadata_size_ : load<uint32_t>(bytes_ + block_offsets_ + (b - 1) * 4);
  const uint32_t e = b + 1 == block_count_ ? uint32_t(file_size_) : load<uint32_t>(bytes_ + block_offsets_ + b * 4);
  return {a, e - a, load<uint32_t>(bytes_ + block_checksums_ + b * 4)};
}

std::span<const std::byte> ClipView::block_bytes(uint32_t b) const {
  const BlockRange r = block_range(b);
  if (r.offset + r.size > size_ || b >= block_count_) return {};
  return {bytes_ + r.offset, r.size};
}

TrackKind ClipView::kind(uint32_t joint, uint32_t sub_track) const {
  const uint32_t s = joint * 3 + sub_track;
  return TrackKind((uint32_t(load<uint8_t>(bytes_ + kinds_offset_ + s / 4)) >> ((s % 4) * 2)) & 3u);
}

Status ClipView::apply_constants(std::span<Transform> pose) const {
  if (pose.size() != joint_count_) return Status::BadArgument;
  uint32_t c = 0, r = 0;
  for (uint32_t j = 0; j < joint_count_; ++j)
    for (uint32_t s = 0; s < 3; ++s) {
      if (kind(j, s) != kConstant) continue;
      float v[3];
      std::memcpy(v, bytes_ + constants_offset_ + c * 12, 12);
      ++c;
      if (s == kRotation) {
        const uint32_t dropped = (uint32_t(load<uint8_t>(bytes_ + const_index_offset_ + r / 4)) >> ((r % 4) * 2)) & 3u;
        ++r;
        float q[4];
        detail::rebuild_rotation(v, dropped, q);
        pose[j].rotation = {q[0], q[1], q[2], q[3]};
      } else if (s == kTranslation) {
        pose[j].translation = {v[0], v[1], v[2]};
      } else {
        pose[j].scale = {v[0], v[1], v[2]};
      }
    }
  return Status::Ok;
}

int32_t ClipView::parent(uint32_t joint) const {
  return has_skeleton() && joint < joint_count_ ? load<int32_t>(bytes_ + skeleton_offset_ + joint * 4) : -1;
}

Transform ClipView::rest(uint32_t joint) const {
  Transform t;
  if (has_skeleton() && joint < joint_count_) {
    float v[10];
    std::memcpy(v, bytes_ + skeleton_offset_ + joint_count_ * 4 + joint * 40, 40);
    t = {{v[0], v[1], v[2], v[3]}, {v[4], v[5], v[6]}, {v[7], v[8], v[9]}};
  }
  return t;
}

std::string_view ClipView::joint_name(uint32_t joint) const {
  if (!has_skeleton() || joint >= joint_count_) return {};
  uint64_t s = names_offset_;
  for (uint32_t j = 0; j < joint; ++j) s += 2 + load<uint16_t>(bytes_ + s);
  return {reinterpret_cast<const char*>(bytes_ + s + 2), load<uint16_t>(bytes_ + s)};
}

uint64_t skeleton_hash(std::span<const std::string_view> names, std::span<const int32_t> parents,
                       std::span<const Transform> rest) {
  uint64_t h = 0xcbf29ce484222325ull;
  auto feed = [&h](const void* d, size_t n) {
    const auto* c = static_cast<const unsigned char*>(d);
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 0x100000001b3ull;
  };
  for (size_t j = 0; j < names.size(); ++j) {
    const uint32_t len = uint32_t(names[j].size());
    feed(&len, 4);
    feed(names[j].data(), names[j].size());
    if (j < parents.size()) feed(&parents[j], 4);
    if (j < rest.size()) feed(&rest[j], sizeof(Transform));
  }
  return h;
}

}  // namespace animz
