// animz offline side: reading and writing whole files the way every tool does, safe for hostile inputs and
// careful with the user's files (docs/files.md). All of it throws animz::offline::Error with one line "path: problem".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace animz::offline {

// Largest file read_file reads by default: 4 GiB, the most an .animz file can hold (u32 block offsets).
inline constexpr uint64_t kMaxReadBytes = uint64_t(1) << 32;

// Reads a whole regular file of at most max_bytes. Refuses a folder, a FIFO, a device or a socket at once
// (opened non-blocking, so a FIFO never hangs), and a file over max_bytes before allocating anything; reads
// exactly the size fstat reports. Throws Error naming the path. Safe for untrusted paths; cost: one read.
std::vector<std::byte> read_file(const std::string& path, uint64_t max_bytes = kMaxReadBytes);

// Reads an .animz file header first: its first 64 bytes are checked (ClipView::peek_sizes) before anything
// else is read, then exactly the file size the header gives. A file shorter than that is "truncated (N of M
// bytes)", one longer has "K bytes after the end of the clip", one that is not an .animz file is refused
// after 64 bytes: never more is read or allocated than the header claims and the file holds. The bytes are
// not validated beyond the header: ClipView::open does that. Throws Error naming the path.
std::vector<std::byte> read_animz_file(const std::string& path);

// Writes bytes to path so that a crash or a failed write never leaves a half-written file and never destroys
// an existing one, and so that what path is keeps being what it was:
// - a regular file (or a new name): written to a temporary file in the same folder, fsynced, renamed over it.
//   The new file keeps the old one's permission bits (and owner, where allowed), else gets 0666 & ~umask.
// - a symlink: its final target is written that way, in the target's folder; the link stays a link.
// - a file with several hard links: written in place (space reserved first with posix_fallocate, so a full
//   disk or a size limit fails before a byte changes), so every name sees the new bytes. Only a crash during
//   that write can leave it partial.
// - a FIFO, a character device or "-" (standard output): written directly, never renamed over.
// Temporary files are named ".NAME.animz-tmp.XXXXXX" and held under flock while written; a later write to the
// same path removes ones left by a killed run (unlocked, owned by this user, unchanged for 10 s).
// Throws Error naming the path.
void write_file_atomic(const std::string& path, const std::vector<std::byte>& bytes);

// The temporary-file prefix write_file_atomic uses for path's file name NAME: ".NAME.animz-tmp.".
std::string temp_file_prefix(const std::string& name);

}  // namespace animz::offline
