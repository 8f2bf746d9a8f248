// animz streaming: how streaming calls report failure. Every runtime Status (same names and values, so a
// runtime failure passes through unchanged, from_runtime()) plus the failures only streaming has: a block not
// resident yet, a failed read, a full memory budget.
#pragma once

#include <animz/runtime/status.h>

#include <cstdint>

namespace animz::streaming {

enum class Status : uint8_t {
  Ok,
  Truncated,
  BadMagic,
  UnsupportedVersion,
  Corrupt,
  ChecksumMismatch,
  BadArgument,
  NoRestPose,  // as animz::Status (runtime/status.h) up to here
  NotReady = kStatusCount,  // the block is not resident yet
  IoError,                  // a read failed
  OverBudget,               // the memory budget cannot hold another ring
};
static_assert(uint8_t(Status::NoRestPose) == uint8_t(animz::Status::NoRestPose) && kStatusCount == 8,
              "streaming::Status repeats every runtime Status with its value; add a new one to both");

// The same failure as a streaming status. Cost: none.
constexpr Status from_runtime(animz::Status s) { return Status(uint8_t(s)); }

// A short English description, e.g. "block not resident yet"; for runtime values, animz::describe's. Never null.
const char* describe(Status status);

}  // namespace animz::streaming
