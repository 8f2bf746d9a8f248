// A fuzz input with its metadata checksum recomputed, so that mutations reach the checks behind it. Shared by
// the fuzz harnesses (fuzz_harness.h, fuzz_streaming_harness.h); knows where each format version keeps it.
#pragma once

#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_view.h>

#include <algorithm>
#include <cstring>
#include <span>
#include <vector>

namespace animz::fuzz {

// False (and out untouched) when the input has no header whose sizes make sense within it.
inline bool reseal(std::span<const std::byte> bytes, std::vector<std::byte>& out) {
  uint32_t metadata = 0;
  uint64_t file_size = 0;
  if (ClipView::peek_sizes(bytes.first(std::min<size_t>(bytes.size(), format::kPeekBytes)), metadata, file_size) !=
          Status::Ok ||
      metadata > bytes.size())
    return false;
  out.assign(bytes.begin(), bytes.end());
  const uint32_t sum = metadata_checksum(out.data(), metadata);
  const uint32_t at = bytes[4] == std::byte{1} ? uint32_t(format::v1::kMetadataChecksumOffset)
                                               : uint32_t(format::v2::kMetadataChecksumOffset);
  std::memcpy(out.data() + at, &sum, 4);
  return true;
}

}  // namespace animz::fuzz
