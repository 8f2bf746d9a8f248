#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>

#include <animz/runtime/format.h>

#include <cstring>

namespace animz {

namespace {
inline uint64_t mix(uint64_t h) {
  h ^= h >> 29;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 32;
  return h;
}
}  // namespace

uint32_t checksum(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  uint64_t h = 0x6a09e667f3bcc909ull ^ (uint64_t(size) * 0x9e3779b97f4a7c15ull);
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = mix(h ^ w) + 0x9e3779b97f4a7c15ull;
  }
  uint64_t tail = 0;
  for (size_t k = 0; i + k < size; ++k) tail |= uint64_t(p[i + k]) << (8 * k);
  h = mix(h ^ tail ^ 0xff51afd7ed558ccdull);
  return uint32_t(h ^ (h >> 32));
}

uint32_t metadata_checksum(const void* metadata, size_t metadata_size) {
  // The header (its size and the checksum's place depend on the version) with the checksum read as zero.
  const auto* m = static_cast<const unsigned char*>(metadata);
  const bool v1 = metadata_size >= format::v1::kHeaderSize && m[4] == 1 && m[5] == 0;
  const size_t header = v1 ? format::v1::kHeaderSize : format::v2::kHeaderSize;
  const size_t field = v1 ? size_t(format::v1::kMetadataChecksumOffset) : size_t(format::v2::kMetadataChecksumOffset);
  if (metadata_size < header) return 0;
  unsigned char head[format::v1::kHeaderSize];
  std::memcpy(head, m, header);
  std::memset(head + field, 0, 4);
  const uint32_t a = checksum(head, header);
  const uint32_t b = checksum(m + header, metadata_size - header);
  return a ^ (b * 0x9e3779b1u);
}

}  // namespace animz
