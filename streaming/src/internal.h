// animz streaming internals shared by streamer.cpp and player.cpp: ring slots and their state machine, block
// requests, the lock-free submission queue and the streamer's state.
#pragma once

#include <animz/streaming/player.h>
#include <animz/streaming/streamer.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <thread>
#include <vector>

namespace animz::streaming::detail {

// A ring slot's state. The owner (the player's thread) may rewrite a slot only in Free, Ready or Failed, and may
// cancel it (back to Free) in Queued, Reading or Read; the streamer's threads move it along Queued -> Reading ->
// Read -> Loading -> Ready | Failed by compare-and-swap, so a cancelled or superseded request (its ticket no
// longer matches) is dropped wherever it is. Only Loading cannot be cancelled: a worker is writing the buffer.
enum SlotState : uint32_t {
  kFree = 0,
  kQueued,   // requested; the request waits in the I/O thread's queue (owner may cancel)
  kReading,  // the I/O thread is copying the block into a staging buffer (owner may cancel)
  kRead,     // bytes staged (or in place), waiting for a decode worker (owner may cancel)
  kLoading,  // a streamer thread writes the slot: a worker decoding into its buffer, or a failure message
  kReady,    // buffer holds the block
  kFailed,   // error holds why
};

inline constexpr uint64_t pack(uint32_t ticket, uint32_t state) { return (uint64_t(ticket) << 8) | state; }
inline constexpr uint32_t state_of(uint64_t word) { return uint32_t(word & 0xffu); }
inline constexpr uint32_t ticket_of(uint64_t word) { return uint32_t(word >> 8); }

// One cache line: what the owner's update touches every time sits together; the message is out of line.
struct alignas(64) Slot {
  std::atomic<uint64_t> word{pack(0, kFree)};
  // Owner-only fields.
  uint32_t block = BlockBuffer::kNoBlock;
  uint32_t retries = 0;
  bool reported = false;  // the failure in this slot has been reported
  BlockBuffer buffer;     // written by a worker in kLoading only, read by the owner in kReady only
  // The block's bytes too, for a clip with scalar tracks (ScalarTracks::sample reads them), under the same rule;
  // reserved to the clip's largest block when the player is created, so a worker's copy does not allocate.
  std::vector<std::byte> bytes;
  std::unique_ptr<StreamError> error = std::make_unique<StreamError>();  // written before kFailed is published
};

// A player's slots. Rings are pooled by the streamer and never freed before it stops, so a late request can
// always check its slot's ticket, even after the player is gone. Tickets only grow, across reuse too.
struct Ring {
  std::unique_ptr<Slot[]> slots;
  uint32_t capacity = 0;
  bool in_use = false;
};

struct Request {
  Slot* slot = nullptr;
  StreamClip* clip = nullptr;  // only touched after the slot's ticket is confirmed
  uint32_t block = 0;
  uint32_t ticket = 0;
  int64_t due = 0;             // deadline, steady-clock nanoseconds
  int64_t queued_at = 0;       // when the player sent it, for the latency counters
};

// Min-heap order on deadlines for std::push_heap / pop_heap (which build max-heaps).
struct LaterFirst {
  bool operator()(const Request& a, const Request& b) const { return a.due > b.due; }
};

inline int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Bounded multi-producer multi-consumer queue (sequence numbers per cell): push and pop are lock-free and never
// allocate. Players push from any thread; the I/O thread pops.
template <typename T>
class BoundedQueue {
 public:
  void init(uint32_t capacity) {
    uint32_t n = 2;
    while (n < capacity) n *= 2;
    cells_.reset(new Cell[n]);
    mask_ = n - 1;
    for (uint32_t i = 0; i < n; ++i) cells_[i].seq.store(i, std::memory_order_relaxed);
    head_.store(0);
    tail_.store(0);
  }
  uint32_t capacity() const { return mask_ + 1; }

  bool push(const T& v) {
    uint64_t pos = tail_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& c = cells_[pos & mask_];
      const uint64_t seq = c.seq.load(std::memory_order_acquire);
      const int64_t diff = int64_t(seq) - int64_t(pos);
      if (diff == 0) {
        if (tail_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          c.value = v;
          c.seq.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = tail_.load(std::memory_order_relaxed);
      }
    }
  }

  bool pop(T& out) {
    uint64_t pos = head_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& c = cells_[pos & mask_];
      const uint64_t seq = c.seq.load(std::memory_order_acquire);
      const int64_t diff = int64_t(seq) - int64_t(pos + 1);
      if (diff == 0) {
        if (head_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          out = c.value;
          c.seq.store(pos + mask_ + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // empty
      } else {
        pos = head_.load(std::memory_order_relaxed);
      }
    }
  }

 private:
  struct Cell {
    std::atomic<uint64_t> seq{0};
    T value{};
  };
  std::unique_ptr<Cell[]> cells_;
  uint64_t mask_ = 0;
  alignas(64) std::atomic<uint64_t> head_{0};
  alignas(64) std::atomic<uint64_t> tail_{0};
};

struct DecodeJob {
  Request request;
  int32_t staging = -1;              // staging buffer index, or -1 when bytes are in place
  std::span<const std::byte> bytes;  // the block's bytes
};

struct DecodeLaterFirst {
  bool operator()(const DecodeJob& a, const DecodeJob& b) const { return a.request.due > b.request.due; }
};

}  // namespace animz::streaming::detail

namespace animz::streaming {

struct Streamer::Impl {
  StreamerOptions options;
  std::atomic<bool> running{false};
  std::thread io_thread;
  std::vector<std::thread> workers;

  // Player -> I/O thread. io_signal is bumped (and notified) whenever the I/O thread has something new to do.
  detail::BoundedQueue<detail::Request> submissions;
  std::atomic<uint32_t> io_signal{0};
  std::vector<detail::Request> pending;  // I/O thread only: a deadline heap

  // Staging buffers for blocks between read and decode (StreamerOptions::staging_buffers of them).
  std::mutex staging_mutex;
  std::vector<std::vector<std::byte>> staging;
  std::vector<int32_t> free_staging;
  std::atomic<uint32_t> staging_needed{0};  // the largest block of any open clip
  std::atomic<bool> io_starved{false};      // the I/O thread waits for a staging buffer

  // I/O thread -> workers: a deadline heap under a mutex only streamer threads take.
  std::mutex decode_mutex;
  std::condition_variable decode_cv;
  std::vector<detail::DecodeJob> decode_jobs;

  // Setup state (open/close clip, create/destroy player).
  std::mutex setup_mutex;
  std::vector<std::unique_ptr<StreamClip>> clips;
  std::vector<std::unique_ptr<StreamClip>> retired;  // closed, freed by the I/O thread between requests
  std::atomic<uint32_t> retired_count{0};
  std::vector<std::unique_ptr<detail::Ring>> rings;
  // Changed under setup_mutex; atomics so that counters() never locks.
  std::atomic<uint64_t> ring_bytes{0};
  std::atomic<uint32_t> players{0}, clip_count{0};

  // Counters, relaxed atomics.
  std::atomic<uint64_t> blocks_read{0}, bytes_read{0}, blocks_decoded{0}, decode_ns{0}, misses{0}, failures{0},
      cancelled{0}, queue_full{0}, resident{0}, peak_resident{0}, latency_sum_ns{0}, latency_max_ns{0};

  void add_resident(int64_t delta) {
    const uint64_t now = resident.fetch_add(uint64_t(delta), std::memory_order_relaxed) + uint64_t(delta);
    uint64_t peak = peak_resident.load(std::memory_order_relaxed);
    while (now > peak && !peak_resident.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
  }

  void signal_io() {
    io_signal.fetch_add(1, std::memory_order_release);
    io_signal.notify_one();
  }

  // Lock-free: called by players from their own threads.
  bool submit(const detail::Request& r) {
    if (!submissions.push(r)) return false;
    signal_io();
    return true;
  }

  void io_main();
  void worker_main(uint32_t index);
  void fail(const detail::Request& r, const StreamError& error, uint32_t from_state);
  void release_staging(int32_t index, bool from_io = false);
  int32_t take_staging();
  void destroy_player(Player& player);
};

}  // namespace animz::streaming
