// animz runtime: the checksum guarding the metadata and every block.
#pragma once

#include <cstddef>
#include <cstdint>

namespace animz {

// A 32-bit hash of size bytes (8 bytes per step, multiply-xorshift mixing). Not cryptographic: it catches
// corruption and truncation, not tampering. Cost: O(size), a multiply per 8 bytes (docs/performance.md).
uint32_t checksum(const void* data, size_t size);

}  // namespace animz

namespace animz {

// The checksum stored in a clip's header: over the metadata (metadata_size bytes from the file's start),
// reading the checksum field itself as zero; the field's place follows the version in bytes 4-5 (version 1:
// bytes 60-63 of a 64-byte header; later versions: bytes 28-31 of a 32-byte one). 0 when metadata_size is
// smaller than that header. Cost: as checksum(), plus a copy of the header.
uint32_t metadata_checksum(const void* metadata, size_t metadata_size);

}  // namespace animz
