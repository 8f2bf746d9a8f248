// animz streaming: the shared streamer. One Streamer serves every playing clip: one I/O thread reads blocks from
// their sources in deadline order (the block needed soonest first), decode worker threads turn them into
// BlockBuffers in the players' rings, and one memory budget caps all rings together.
//
//   Streamer streamer;
//   streamer.start({.decode_threads = 1, .memory_budget = 64 << 20});
//   std::unique_ptr<Source> source;
//   open_streamed_file("cinematic.animz", source);
//   StreamClip* clip = nullptr;
//   streamer.open_clip(std::move(source), clip);
//   std::unique_ptr<Player> player;
//   streamer.create_player(*clip, {}, player);
//   // game loop: player->update(dt); player->sample(pose);
//
// Threads: Streamer's own functions (start, open_clip, create_player, ...) are setup calls; they may lock and
// allocate, and may be called from any thread. Player::update and Player::sample never lock or allocate.
#pragma once

#include <animz/runtime/block_decoder.h>
#include <animz/runtime/sampler.h>
#include <animz/runtime/scalar_tracks.h>
#include <animz/streaming/source.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace animz::streaming {

class Player;
struct PlayerOptions;
class StreamClip;

enum class EventKind : uint8_t {
  Miss,         // sample() needed a block that was not resident: the player held its last good pose
  Recovered,    // the first fresh pose after a miss
  BlockFailed,  // a block could not be read or decoded; status and message say why (the player may retry it)
};

// What happened, to whom, and where. message is valid only during the callback.
struct Event {
  EventKind kind = EventKind::Miss;
  Status status = Status::Ok;        // NotReady for a miss, the failure for BlockFailed
  const Player* player = nullptr;
  const StreamClip* clip = nullptr;
  uint32_t block = 0;
  double time = 0.0;                 // the player's time in seconds when it happened
  const char* message = "";
};

// Called on the thread that calls Player::update or Player::sample (never on a streamer thread), so it may touch
// the game's own state without locks. It must not call into, or destroy, the player it is told about.
using EventCallback = void (*)(const Event& event, void* user);

// Upper bounds on StreamerOptions (start() refuses more with BadArgument): far past what helps on any machine,
// low enough that a typo cannot create a million threads or allocate gigabytes of queue.
inline constexpr uint32_t kMaxDecodeThreads = 256;
inline constexpr uint32_t kMaxReadsInFlight = 1024;
inline constexpr uint32_t kMaxStagingBuffers = 65536;
inline constexpr uint32_t kMaxQueueCapacity = uint32_t(1) << 24;

struct StreamerOptions {
  uint32_t decode_threads = 1;       // decode worker threads (1 to kMaxDecodeThreads)
  uint32_t max_reads_in_flight = 4;  // K: reads the I/O thread has in flight (advised to the OS, then read; a
                                     // mapped file copies them in one system call); 1 to kMaxReadsInFlight
  uint32_t staging_buffers = 32;     // the bounded queue between the I/O thread and the decode workers: blocks
                                     // read and waiting for a decode, at most (>= max_reads_in_flight); each
                                     // holds one compressed block; at most kMaxStagingBuffers
  uint32_t queue_capacity = 16384;   // bounded submission queue (rounded up to a power of two, at most
                                     // kMaxQueueCapacity); when it is full
                                     // a player's request is refused and retried on its next update
  uint64_t memory_budget = uint64_t(64) << 20;  // bytes for all players' rings and poses together
  bool verify_checksums = true;      // check every block's checksum every time it is read
  Isa isa = Isa::Auto;               // decoder instruction set
  EventCallback on_event = nullptr;  // misses, recoveries and failures of every player
  void* event_user = nullptr;
};

// A snapshot of the streamer's counters (each read atomically, not all at one instant).
struct StreamerCounters {
  uint64_t blocks_read = 0;          // blocks taken from sources (a memory source's in-place blocks count too)
  uint64_t bytes_read = 0;
  uint64_t blocks_decoded = 0;
  uint64_t decode_ns = 0;            // nanoseconds decode workers spent checksumming and decoding, summed
  uint64_t latency_sum_ns = 0;       // request-to-decoded time summed over blocks_decoded (mean = sum / decoded)
  uint64_t latency_max_ns = 0;       // the longest request-to-decoded time
  uint64_t misses = 0;               // poses held because their block was not resident, over all players
  uint64_t failures = 0;             // block reads or decodes that failed (IoError, Truncated, ChecksumMismatch)
  uint64_t cancelled = 0;            // requests dropped because the player no longer needed the block
  uint64_t queue_full = 0;           // requests refused by the full submission queue
  uint64_t resident_bytes = 0;       // heap held now: clips' metadata, rings, poses, staging buffers
  uint64_t peak_resident_bytes = 0;  // the most resident_bytes has been
  uint64_t ring_bytes = 0;           // the part of resident_bytes charged to the budget (rings and poses)
  uint64_t budget_bytes = 0;
  uint32_t players = 0;
  uint32_t clips = 0;
};

class Streamer {
 public:
  struct Impl;

  Streamer();
  // Stops the threads (stop()). Every player must have been destroyed first.
  ~Streamer();
  Streamer(const Streamer&) = delete;
  Streamer& operator=(const Streamer&) = delete;

  // Starts the I/O thread and options.decode_threads workers and allocates the submission queue and the staging
  // buffers. BadArgument if already started or an option is 0 or past its kMax bound. Cost: thread creation,
  // O(queue_capacity).
  Status start(const StreamerOptions& options = {}, StreamError* error = nullptr);
  // Stops and joins the threads; requests still queued are dropped. Every player must have been destroyed.
  void stop();
  bool running() const;

  // Reads and validates the clip's header and metadata from the source (Truncated, BadMagic, Corrupt,
  // ChecksumMismatch, IoError; error says which) and checks the source holds the whole file (Truncated names
  // both sizes). The streamer owns the clip until close_clip. Cost: one read of the metadata, O(joints +
  // blocks), allocates the metadata copy and one Decoder per worker.
  Status open_clip(std::unique_ptr<Source> source, StreamClip*& out, StreamError* error = nullptr);
  // Closes a clip: its source and metadata are freed by the I/O thread between two requests (at once when the
  // streamer is stopped). BadArgument while players use it. Cost: O(clips).
  Status close_clip(StreamClip* clip, StreamError* error = nullptr);

  // A player over clip with a ring of options.ring_blocks decoded blocks. Fails with OverBudget when the rings
  // of all players would exceed StreamerOptions::memory_budget (error says how much is used and needed),
  // BadArgument for a bad option, NoRestPose as Sampler::init. The player must be destroyed before the streamer.
  // Cost: allocates the ring (player_bytes()), O(joints) more with a custom rest pose; then issues the first
  // block requests.
  Status create_player(StreamClip& clip, const PlayerOptions& options, std::unique_ptr<Player>& out,
                       StreamError* error = nullptr);

  // What a player with a ring of ring_blocks blocks over this clip costs in the budget: the ring's block buffers
  // (BlockBuffer::bytes_for: 2,048 bytes per group of 8 animated sub-tracks each) and its held pose (40 bytes per
  // joint); for a clip with scalar tracks also a copy of each ring block's bytes (max_block_size) and the held
  // scalar values (4 bytes each). Cost: O(1).
  static uint64_t player_bytes(const StreamClip& clip, uint32_t ring_blocks);

  StreamerCounters counters() const;
  const StreamerOptions& options() const;

 private:
  friend class Player;
  std::unique_ptr<Impl> impl_;
};

// A clip opened for streaming: its validated metadata (a copy, so only header, sections and block index stay
// resident), its source, and one decoder per worker. Owned by the streamer; see Streamer::open_clip.
class StreamClip {
 public:
  // The view over the metadata (it does not hold the blocks: ClipView::block_bytes is empty).
  const ClipView& view() const { return view_; }
  Source& source() const { return *source_; }
  // The largest block in bytes, the size of the staging buffers this clip needs.
  uint32_t max_block_size() const { return max_block_size_; }
  // Bytes this clip keeps resident: the metadata copy (header, sections, block index), the shared sampler
  // (Sampler::bytes), and per decode worker the decoder's state (Decoder::bytes).
  uint64_t resident_bytes() const { return resident_bytes_; }
  // The clip's scalar tracks (none for most clips), read from the metadata; Player::sample decodes them.
  const ScalarTracks& scalar_tracks() const { return scalars_; }

 private:
  friend class Streamer;
  friend struct Streamer::Impl;
  friend class Player;
  StreamClip() = default;

  std::vector<std::byte> metadata_;
  ClipView view_;
  std::unique_ptr<Source> source_;
  std::vector<Decoder> decoders_;  // one per decode worker
  Sampler sampler_;                // shared by players that use the clip's own rest pose
  ScalarTracks scalars_;           // over view_ (no block bytes: players give theirs)
  uint32_t max_block_size_ = 0;
  uint64_t resident_bytes_ = 0;
  uint32_t players_ = 0;           // guarded by the streamer's setup mutex
};

}  // namespace animz::streaming
