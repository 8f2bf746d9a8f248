// animz streaming: where a streamed clip's compressed bytes come from. A Source copies byte ranges of one .animz
// file on request; the Streamer (streamer.h) decides when and in which order. Four kinds: memory, a
// memory-mapped file, a file read with pread, and a wrapper that injects faults for tests.
#pragma once

#include <animz/runtime/clip_view.h>
#include <animz/streaming/status.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace animz::streaming {

// A status and what went wrong, in a fixed buffer so that failures found on the streamer's threads are
// reported without allocating. Messages name the file, the byte range and the cause.
struct StreamError {
  Status status = Status::Ok;
  char message[256] = {};

  explicit operator bool() const { return status != Status::Ok; }
  // Sets status and a printf-style message (truncated to fit); returns status. Cost: one vsnprintf.
  Status set(Status s, const char* format, ...) __attribute__((format(printf, 3, 4)));
  // Resets to Ok with an empty message.
  void clear() {
    status = Status::Ok;
    message[0] = '\0';
  }
};

// How a range is about to be used, so the source can advise the OS.
enum class Access : uint8_t {
  Sequential,  // read once from start to end soon (the metadata at open)
  Soon,        // a block a player will need shortly: start reading it now, asynchronously
};

// One range of a batched read (Source::read_many): bytes [offset, offset + out.size()) into out.
struct ReadRange {
  uint64_t offset = 0;
  std::span<std::byte> out;
};

// One .animz file's bytes. The streamer calls a source from one thread at a time (its I/O thread, and the
// thread calling Streamer::open_clip before that); implementations need no locking of their own.
class Source {
 public:
  virtual ~Source() = default;

  // The source's current size in bytes. For files this is fstat() now, so a file that shrank is seen at once.
  // Cost: one system call for files, none for memory.
  virtual Status size(uint64_t& out, StreamError& error) = 0;

  // Copies bytes [offset, offset + out.size()) into out. Blocks until done. Fails with Truncated when the
  // range ends past the source's current end, IoError when the OS refuses; error says which file, which range
  // and why. Never raises a signal, whatever happens to the file meanwhile. Cost: a memcpy (memory) or one
  // pread (files) per call.
  virtual Status read(uint64_t offset, std::span<std::byte> out, StreamError& error) = 0;

  // Copies as many of the ranges, in order, as it can at once, and returns how many leading ranges were copied
  // whole (the next one may be partly written). The caller reads the first range not done with read(), which
  // says why it failed, or succeeds if the failure was transient. The streamer's I/O thread calls it with each
  // batch of up to max_reads_in_flight blocks of one source. The default copies none (every range goes
  // through read()); the mmap source copies 2 or more ranges, up to 64 per process_vm_readv. Cost: one system
  // call per 64 ranges, plus the copy.
  virtual size_t read_many(std::span<const ReadRange> /*ranges*/) { return 0; }

  // Bytes that can be decoded in place with no copy, because they stay valid and unchanged until the source is
  // destroyed (memory sources only); an empty span otherwise. Cost: O(1).
  virtual std::span<const std::byte> direct(uint64_t /*offset*/, uint64_t /*size*/) const { return {}; }

  // Advises the OS that [offset, offset + size) will be read soon (madvise / posix_fadvise), so that several
  // reads can be in flight while the I/O thread waits on one. Never fails; may do nothing. Cost: one system call.
  virtual void advise(uint64_t /*offset*/, uint64_t /*size*/, Access /*access*/) {}

  // A short name for messages and `animz play`: "memory", "mmap", "file", "faulty".
  virtual const char* kind() const = 0;
  // The path, or "<memory>".
  virtual const char* name() const = 0;
};

// A source over bytes the caller owns and keeps alive and unchanged while the streamer runs. Blocks decode in
// place (Source::direct). Cost: O(1), no copy.
std::unique_ptr<Source> memory_source(std::span<const std::byte> bytes);
// The same, owning the bytes.
std::unique_ptr<Source> memory_source(std::vector<std::byte> bytes);

// Maps the file read-only. The whole mapping is advised MADV_RANDOM (no kernel read-ahead past what a player
// asks for); the metadata gets MADV_SEQUENTIAL + MADV_WILLNEED and each upcoming block MADV_WILLNEED when the
// streamer queues it. The CPU never touches the mapping: the kernel copies out of it, one block with pread,
// a batch (read_many) with one process_vm_readv on this process, and both fail where a page is no longer
// backed by the file, so a file cut or rewritten while mapped (at any moment, even during the copy) gives
// Truncated or, for changed bytes, the block's ChecksumMismatch; never SIGBUS, and no signal handler is
// installed. Where process_vm_readv is refused (seccomp, a kernel without it) batches are read one by one.
// Use it from the process that opened it (not a fork()ed child). Fails with IoError (error names the path and
// errno). Cost: open + fstat + mmap + one probing process_vm_readv.
Status open_mapped_file(const std::string& path, std::unique_ptr<Source>& out, StreamError* error = nullptr);

// Reads the file with pread on the streamer's I/O thread; posix_fadvise(WILLNEED) on queued blocks lets the
// kernel have up to StreamerOptions::max_reads_in_flight reads in flight. Nothing of the file stays in the
// process beyond the blocks being read. Fails with IoError. Cost: open + fstat.
Status open_streamed_file(const std::string& path, std::unique_ptr<Source>& out, StreamError* error = nullptr);

// What a FaultySource does to reads. A read is one Source::read call (one block, or the header and metadata at
// open). Fields combine: a read fails if any failing rule matches.
struct FaultPlan {
  uint32_t fail_every = 0;     // every n-th read fails with IoError (0: never)
  uint32_t fail_next = 0;      // the next n reads fail with IoError
  uint64_t fail_begin = 0;     // reads overlapping [fail_begin, fail_end) fail with IoError
  uint64_t fail_end = 0;
  uint32_t corrupt_every = 0;  // every n-th read succeeds but has one bit flipped (a checksum test)
  uint32_t delay_us = 0;       // every read first sleeps this long (a slow disk; the I/O thread waits)
  uint64_t shrink_to = ~uint64_t(0);  // size() reports at most this and reads past it fail with Truncated
};

// Wraps another source and injects read errors, corruption, delays and shrinking. The plan can be changed while
// the streamer runs (a short internal lock, taken by the I/O thread and the test thread only).
class FaultySource final : public Source {
 public:
  explicit FaultySource(std::unique_ptr<Source> inner, const FaultPlan& plan = {});
  // Replaces the plan; counts restart from the next read. Cost: O(1).
  void set_plan(const FaultPlan& plan);
  // Reads attempted, failures injected, corruptions injected so far.
  uint64_t reads() const;
  uint64_t injected_failures() const;
  uint64_t injected_corruptions() const;

  Status size(uint64_t& out, StreamError& error) override;
  Status read(uint64_t offset, std::span<std::byte> out, StreamError& error) override;
  void advise(uint64_t offset, uint64_t size, Access access) override { inner_->advise(offset, size, access); }
  const char* kind() const override { return "faulty"; }
  const char* name() const override { return inner_->name(); }

 private:
  std::unique_ptr<Source> inner_;
  mutable std::mutex mutex_;
  FaultPlan plan_;
  uint64_t count_ = 0, reads_ = 0, failures_ = 0, corruptions_ = 0;
};

}  // namespace animz::streaming
