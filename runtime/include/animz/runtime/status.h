// animz runtime: how every runtime call reports failure. Nothing in the runtime throws.
#pragma once

#include <cstdint>

namespace animz {

enum class Status : uint8_t {
  Ok,
  Truncated,         // fewer bytes than the header or the block index says
  BadMagic,          // not an .animz file
  UnsupportedVersion,
  Corrupt,           // a count, offset, flag or value is impossible
  ChecksumMismatch,  // the metadata or a block does not match its checksum
  BadArgument,       // the caller passed an out-of-range block, frame, buffer or span
  NoRestPose,        // the clip drops rest-pose tracks, has no skeleton section and none was supplied
};
// One past the last value: animz::streaming::Status starts its own values here (streaming/status.h).
inline constexpr uint8_t kStatusCount = uint8_t(Status::NoRestPose) + 1;

// A short English description of a status, e.g. "checksum mismatch". Never null.
const char* describe(Status status);

}  // namespace animz
