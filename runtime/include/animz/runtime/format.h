// animz runtime: the .animz clip file layout. docs/FORMAT.md describes every version byte by byte; this header
// is the one definition both the writer (compression/) and the readers (runtime/, streaming/) use.
// Everything is little-endian. The writer writes kVersion; the reader reads every version from
// kOldestVersion on (ClipView::open dispatches on the version field, in one place).
#pragma once

#include <cstdint>

namespace animz::format {

inline constexpr uint8_t kMagic[4] = {'A', 'N', 'M', 'Z'};
inline constexpr uint16_t kVersion = 2;        // written by compress()
inline constexpr uint16_t kOldestVersion = 1;  // the oldest the reader opens
// Frames per block the compressor writes; the last block may be shorter. A version-2 file names its own block
// length (ClipView::block_frames(), 1 to kMaxBlockFrames), so code that plays a clip asks the clip, never this.
inline constexpr uint32_t kBlockFrames = 16;
inline constexpr uint32_t kMaxBlockFrames = 32;  // a block's valid-frame mask is 32 bits
inline constexpr uint32_t kPageSize = 4096;      // block alignment when kFlagPageAligned is set
inline constexpr uint32_t kMaxJoints = 65535;
// How far a stored rotation's squared length may be from 1 (rest rotations; a constant's kept components and
// rotation clip ranges by as much past 1). The codec's validate(Clip) uses the same bound.
inline constexpr double kUnitTolerance = 2e-3;
// The sample rates a file may hold, in Hz (about one frame a day to 10 kHz): ClipView::open refuses others, so a
// clip's duration is always finite. The codec's importers and validate(Clip) use the same bounds; the stored f32
// is compared with the bound rounded to f32, so a clip made at exactly the bound opens.
inline constexpr double kMinSampleRate = 1e-5;
inline constexpr double kMaxSampleRate = 1e4;
// Enough leading bytes to hold the fixed header of every version (ClipView::peek_sizes reads the sizes there).
inline constexpr uint32_t kPeekBytes = 64;

// Header flags.
inline constexpr uint32_t kFlagDropLargest = 1u << 0;  // animated rotations drop their largest component, else W
inline constexpr uint32_t kFlagPageAligned = 1u << 1;  // every block starts on a kPageSize boundary
inline constexpr uint32_t kFlagSkeleton = 1u << 2;     // the skeleton section (names, parents, rest pose) is present
inline constexpr uint32_t kFlagAdditive = 1u << 3;     // version 2: an additive clip; default sub-tracks are identity

// What a version-2 clip's tracks are (header byte 8). Version 1 clips are all kTransforms.
enum TrackType : uint8_t {
  kTransforms = 0,  // per joint a rotation, a translation and a scale sub-track (and scalar tracks, if record 7)
  kScalarsOnly = 1, // no joints (joint count 0): only the scalar tracks of record 7 (docs/scalar_tracks.md)
};
inline constexpr uint32_t kMaxScalarComponents = 4;  // components of one scalar track
inline constexpr uint32_t kMaxScalarTracks = 65535;

// A joint has three sub-tracks, in this order; sub-track s of joint j has index j * 3 + s.
enum SubTrack : uint32_t { kRotation = 0, kTranslation = 1, kScale = 2 };

// How a sub-track is stored (2 bits each in the kinds section).
enum TrackKind : uint32_t {
  kDefault = 0,   // equal to the rest pose (identity in an additive clip) within the bound: nothing stored
  kConstant = 1,  // one float32 value for the whole clip
  kAnimated = 2,  // per block: a bit rate, a range and samples
};

// The bit rates a block can give an animated sub-track, by 4-bit index. Bits per component per frame.
// Index 0 stores one 16-bit value for the whole block (constant within the block); the last index stores
// raw float32 samples with no range reduction.
inline constexpr uint8_t kBitRates[16] = {0, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 32};
inline constexpr uint32_t kRateCount = 16;
inline constexpr uint32_t kRateConstant = 0;
inline constexpr uint32_t kRateFloat = 15;
inline constexpr uint32_t kRateBits = 4;      // bits per rate index in a block
inline constexpr uint32_t kRangeBits = 8;     // bits per block range min and extent
inline constexpr uint32_t kRangeRecordBytes = 6;  // 3 components x (u8 min, u8 extent), or 3 x u16 when constant

// Components stored for an animated rotation's clip range: all four with kFlagDropLargest (blocks choose
// which one to drop), else x, y, z.
inline constexpr uint32_t clip_range_components(uint32_t flags, uint32_t sub_track) {
  return sub_track == kRotation && (flags & kFlagDropLargest) ? 4u : 3u;
}

// The fixed headers' byte offsets and the metadata record tags of each version are in
// animz/runtime/detail/header_layout.h (the writer, the reader and tools need them; an engine does not).

}  // namespace animz::format
