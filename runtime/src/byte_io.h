// Little-endian reads from validated byte ranges (internal to the runtime).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

static_assert(std::endian::native == std::endian::little, "animz reads its little-endian format with memcpy");

namespace animz::io {

template <typename T>
inline T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

inline uint32_t align4(uint64_t x) { return uint32_t((x + 3u) & ~uint64_t(3)); }

}  // namespace animz::io
