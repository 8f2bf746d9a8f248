// animz runtime internals shared with the compressor and tools: where each field of a version's fixed header is,
// and the version-2 metadata record tags. docs/FORMAT.md describes every byte. An engine playing clips never
// needs these: ClipView reads them.
#pragma once

#include <animz/runtime/format.h>

#include <cstdint>

namespace animz::format {

// Version 2's fixed header (32 bytes), then its metadata records. Byte offsets:
namespace v2 {
inline constexpr uint32_t kHeaderSize = 32;
inline constexpr uint32_t kKnownFlags = kFlagDropLargest | kFlagPageAligned | kFlagSkeleton | kFlagAdditive;
enum HeaderField : uint32_t {
  kMagicOffset = 0,             // 4 bytes "ANMZ"
  kVersionOffset = 4,           // u16, 2
  kFlagsOffset = 6,             // u16
  kTrackTypeOffset = 8,         // u8, TrackType
  kBlockFramesOffset = 9,       // u8, 1..kMaxBlockFrames
  kJointCountOffset = 10,       // u16, >= 1
  kFrameCountOffset = 12,       // u32, >= 1
  kSampleRateOffset = 16,       // f32, finite, > 0
  kMetadataSizeOffset = 20,     // u32, bytes before the first block
  kFileSizeOffset = 24,         // u32
  kMetadataChecksumOffset = 28  // u32, metadata_checksum() with this field read as 0
};
// Metadata records follow the header: u8 tag, LEB128 length, that many bytes; tag kEnd (no length) ends the
// list. A reader skips a record whose tag it does not know unless the tag has kTagRequired set, in which case
// it cannot play the clip correctly and reports UnsupportedVersion. A tag appears at most once.
enum RecordTag : uint8_t {
  kEnd = 0,
  kClipName = 1,      // UTF-8, no terminator
  kSourceName = 2,    // UTF-8 file name the clip was made from, no terminator
  kStartTime = 3,     // f64: seconds, the clip's first frame on the source's timeline
  kSkeletonHash = 4,  // u64: skeleton_hash() of the skeleton the clip was made for
  kMetric = 5,        // the error metric the writer held the bound on, and its figures (offline; FORMAT.md)
  kNamePrefix = 6,    // LEB128 n: the clip name is the source name's first n bytes (instead of kClipName)
  kScalarTracks = 7,  // scalar tracks: their metadata and each block's scalar part offset (docs/FORMAT.md)
};
inline constexpr uint8_t kTagRequired = 0x80;
}  // namespace v2

// Version 1's header (64 bytes), read only.
namespace v1 {
inline constexpr uint32_t kHeaderSize = 64;
inline constexpr uint32_t kKnownFlags = kFlagDropLargest | kFlagPageAligned | kFlagSkeleton;
enum HeaderField : uint32_t {
  kMagicOffset = 0,            // 4 bytes "ANMZ"
  kVersionOffset = 4,          // u16
  kHeaderSizeOffset = 6,       // u16, 64
  kFlagsOffset = 8,            // u32
  kJointCountOffset = 12,      // u32, 1..65535
  kFrameCountOffset = 16,      // u32, >= 1
  kSampleRateOffset = 20,      // f32, finite, > 0
  kBlockCountOffset = 24,      // u32, ceil(frames / 16)
  kAnimatedCountOffset = 28,   // u32, animated sub-tracks
  kConstantCountOffset = 32,   // u32, constant sub-tracks
  kMetadataSizeOffset = 36,    // u32, bytes before the first block: header, sections, block index, skeleton
  kFileSizeOffset = 40,        // u64
  kSkeletonHashOffset = 48,    // u64, skeleton_hash() of the skeleton the clip was made for
  kSkeletonOffset = 56,        // u32, offset of the skeleton section, 0 when absent
  kMetadataChecksumOffset = 60 // u32, checksum() of the metadata with this field read as 0
};
inline constexpr uint32_t kBlockFrames = 16;
}  // namespace v1

}  // namespace animz::format
