#include <animz/runtime/checksum.h>
#include <animz/streaming/streamer.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "internal.h"

namespace animz::streaming {

using namespace detail;

namespace {

StreamError& pick(StreamError* error, StreamError& local) { return error ? *error : local; }

}  // namespace

Streamer::Streamer() : impl_(std::make_unique<Impl>()) {}

Streamer::~Streamer() { stop(); }

bool Streamer::running() const { return impl_->running.load(std::memory_order_acquire); }

const StreamerOptions& Streamer::options() const { return impl_->options; }

Status Streamer::start(const StreamerOptions& options, StreamError* error) {
  StreamError local;
  StreamError& e = pick(error, local);
  Impl& m = *impl_;
  if (m.running.load()) return e.set(Status::BadArgument, "streamer: already started");
  if (options.decode_threads == 0 || options.max_reads_in_flight == 0 || options.queue_capacity == 0)
    return e.set(Status::BadArgument, "streamer: decode_threads, max_reads_in_flight and queue_capacity must be > 0");
  if (options.decode_threads > kMaxDecodeThreads || options.max_reads_in_flight > kMaxReadsInFlight ||
      options.staging_buffers > kMaxStagingBuffers || options.queue_capacity > kMaxQueueCapacity)
    return e.set(Status::BadArgument,
                 "streamer: at most %u decode_threads, %u max_reads_in_flight, %u staging_buffers and %u "
                 "queue_capacity (asked %u, %u, %u, %u)", kMaxDecodeThreads, kMaxReadsInFlight, kMaxStagingBuffers,
                 kMaxQueueCapacity, options.decode_threads, options.max_reads_in_flight, options.staging_buffers,
                 options.queue_capacity);
  if (options.staging_buffers < options.max_reads_in_flight)
    return e.set(Status::BadArgument, "streamer: staging_buffers (%u) must be at least max_reads_in_flight (%u)",
                 options.staging_buffers, options.max_reads_in_flight);
  m.options = options;
  m.submissions.init(options.queue_capacity);
  m.pending.clear();
  m.pending.reserve(m.submissions.capacity());
  m.decode_jobs.clear();
  m.decode_jobs.reserve(m.submissions.capacity());
  m.staging.assign(options.staging_buffers, {});
  m.free_staging.clear();
  for (uint32_t i = 0; i < options.staging_buffers; ++i) m.free_staging.push_back(int32_t(i));
  m.running.store(true, std::memory_order_release);
  m.io_thread = std::thread([&m] { m.io_main(); });
  for (uint32_t i = 0; i < options.decode_threads; ++i) m.workers.emplace_back([&m, i] { m.worker_main(i); });
  return Status::Ok;
}

void Streamer::stop() {
  Impl& m = *impl_;
  if (!m.running.exchange(false)) return;
  m.signal_io();
  {
    std::lock_guard lock(m.decode_mutex);
  }
  m.decode_cv.notify_all();
  m.io_thread.join();
  for (std::thread& t : m.workers) t.join();
  m.workers.clear();
  m.retired.clear();
  m.retired_count.store(0);
  m.pending.clear();
  m.decode_jobs.clear();
  Request r;
  while (m.submissions.pop(r)) {
  }
  uint64_t staged = 0;
  for (auto& s : m.staging) staged += s.capacity();
  m.add_resident(-int64_t(staged));
  m.staging.clear();
}

Status Streamer::open_clip(std::unique_ptr<Source> source, StreamClip*& out, StreamError* error) {
  StreamError local;
  StreamError& e = pick(error, local);
  Impl& m = *impl_;
  out = nullptr;
  if (!m.running.load()) return e.set(Status::BadArgument, "streamer: start() it before opening clips");
  if (!source) return e.set(Status::BadArgument, "streamer: no source");
  const char* name = source->name();
  uint64_t size = 0;
  if (Status s = source->size(size, e); s != Status::Ok) return s;
  // The first bytes hold the sizes, wherever the file's version keeps them.
  std::byte header[format::kPeekBytes];
  const size_t head = size_t(std::min<uint64_t>(size, sizeof header));
  if (Status s = source->read(0, std::span(header, head), e); s != Status::Ok) return s;
  uint32_t metadata_size = 0;
  uint64_t file_size = 0;
  if (Status s = from_runtime(ClipView::peek_sizes(std::span(header, head), metadata_size, file_size)); s != Status::Ok) {
    if (s == Status::Truncated)
      return e.set(s, "%s: %llu bytes, shorter than the header", name, (unsigned long long)size);
    return e.set(s, "%s: %s (in the header)", name, describe(s));
  }
  if (size > file_size)  // what the tools report too: bytes nobody wrote are not ignored silently
    return e.set(Status::Corrupt, "%s: %llu bytes after the end of the clip (the header says %llu bytes, the file has %llu)",
                 name, (unsigned long long)(size - file_size), (unsigned long long)file_size, (unsigned long long)size);
  if (metadata_size > size)
    return e.set(Status::Truncated, "%s: %llu bytes, but its metadata alone is %u bytes", name, (unsigned long long)size,
                 metadata_size);

  std::unique_ptr<StreamClip> clip(new StreamClip());
  source->advise(0, metadata_size, Access::Sequential);
  clip->metadata_.resize(metadata_size);
  if (Status s = source->read(0, clip->metadata_, e); s != Status::Ok) return s;
  if (Status s = from_runtime(ClipView::open(clip->metadata_, clip->view_)); s != Status::Ok)
    return e.set(s, "%s: %s (in the header, sections or block index)", name, describe(s));
  const ClipView& v = clip->view_;
  if (size < v.file_size()) {
    uint32_t first_missing = 0;
    while (first_missing < v.block_count() && v.block_range(first_missing).offset + v.block_range(first_missing).size <= size)
      ++first_missing;
    return e.set(Status::Truncated, "%s: %llu bytes, but its header says %llu: blocks %u to %u are cut off", name,
                 (unsigned long long)size, (unsigned long long)v.file_size(), first_missing, v.block_count() - 1);
  }
  for (uint32_t b = 0; b < v.block_count(); ++b) clip->max_block_size_ = std::max(clip->max_block_size_, v.block_range(b).size);

  DecoderOptions decoder_options;
  decoder_options.verify_checksums = false;  // the worker checks every read itself, not only the first
  decoder_options.isa = m.options.isa;
  clip->decoders_.resize(m.options.decode_threads);
  for (Decoder& d : clip->decoders_)
    if (Status s = from_runtime(d.init(clip->view_, decoder_options)); s != Status::Ok)
      return e.set(s, "%s: decoder: %s", name, describe(s));
  // Without a skeleton section this may fail (NoRestPose); players must then bring their own rest pose.
  (void)clip->sampler_.init(clip->view_);
  if (Status s = from_runtime(clip->scalars_.init(clip->view_)); s != Status::Ok)
    return e.set(s, "%s: scalar tracks: %s", name, describe(s));
  clip->source_ = std::move(source);
  // Metadata, the shared sampler (base pose, lane table), and each worker's decoder state.
  clip->resident_bytes_ = metadata_size + clip->sampler_.bytes();
  for (const Decoder& d : clip->decoders_) clip->resident_bytes_ += d.bytes();

  std::lock_guard lock(m.setup_mutex);
  m.add_resident(int64_t(clip->resident_bytes_));
  // Staging buffers grow to the largest block of any clip (the I/O thread resizes them when it takes one).
  uint32_t need = m.staging_needed.load();
  while (clip->max_block_size_ > need && !m.staging_needed.compare_exchange_weak(need, clip->max_block_size_)) {
  }
  out = clip.get();
  m.clips.push_back(std::move(clip));
  m.clip_count.store(uint32_t(m.clips.size()), std::memory_order_relaxed);
  return Status::Ok;
}

Status Streamer::close_clip(StreamClip* clip, StreamError* error) {
  StreamError local;
  StreamError& e = pick(error, local);
  Impl& m = *impl_;
  std::lock_guard lock(m.setup_mutex);
  auto it = std::find_if(m.clips.begin(), m.clips.end(), [&](const auto& c) { return c.get() == clip; });
  if (it == m.clips.end()) return e.set(Status::BadArgument, "streamer: close_clip: not a clip of this streamer");
  if (clip->players_ > 0)
    return e.set(Status::BadArgument, "%s: close_clip: %u players still use it", clip->source_->name(), clip->players_);
  m.add_resident(-int64_t(clip->resident_bytes_));
  // The I/O thread may hold a superseded request naming this clip; it frees retired clips between requests.
  if (m.running.load()) {
    m.retired.push_back(std::move(*it));
    m.retired_count.fetch_add(1, std::memory_order_release);
  }
  m.clips.erase(it);
  m.clip_count.store(uint32_t(m.clips.size()), std::memory_order_relaxed);
  if (m.running.load()) m.signal_io();
  return Status::Ok;
}

uint64_t Streamer::player_bytes(const StreamClip& clip, uint32_t ring_blocks) {
  const ClipView& v = clip.view();
  const ScalarTracks& scalars = clip.scalar_tracks();
  const uint64_t scalar_bytes = scalars.track_count() == 0 ? 0
                                : uint64_t(ring_blocks) * clip.max_block_size() + uint64_t(scalars.value_count()) * 4u;
  return uint64_t(ring_blocks) * BlockBuffer::bytes_for(v) + uint64_t(v.joint_count()) * sizeof(Transform) +
         scalar_bytes;
}

Status Streamer::create_player(StreamClip& clip, const PlayerOptions& options, std::unique_ptr<Player>& out,
                               StreamError* error) {
  StreamError local;
  StreamError& e = pick(error, local);
  Impl& m = *impl_;
  out.reset();
  const ClipView& v = clip.view();
  if (!m.running.load()) return e.set(Status::BadArgument, "streamer: not started");
  if (options.ring_blocks < 2 || options.ring_blocks > kMaxRingBlocks)
    return e.set(Status::BadArgument, "player: ring_blocks must be 2..%u, got %u", kMaxRingBlocks, options.ring_blocks);
  if (!options.rest_pose.empty() && options.rest_pose.size() != v.joint_count())
    return e.set(Status::BadArgument, "player: rest pose has %zu joints, the clip %u", options.rest_pose.size(),
                 v.joint_count());
  if (!std::isfinite(options.start_time) || !std::isfinite(options.speed))
    return e.set(Status::BadArgument, "player: start_time and speed must be finite");

  std::unique_ptr<Player> p(new Player());
  if (!options.rest_pose.empty()) {
    p->own_sampler_ = std::make_unique<Sampler>();
    if (Status s = from_runtime(p->own_sampler_->init(v, options.rest_pose)); s != Status::Ok)
      return e.set(s, "%s: player: %s", clip.source_->name(), describe(s));
    p->sampler_ = p->own_sampler_.get();
  } else {
    if (clip.sampler_.base_pose().size() != v.joint_count())
      return e.set(Status::NoRestPose, "%s: %s", clip.source_->name(), describe(Status::NoRestPose));
    p->sampler_ = &clip.sampler_;
  }
  const uint64_t bytes = player_bytes(clip, options.ring_blocks);
  {
    std::lock_guard lock(m.setup_mutex);
    if (m.ring_bytes.load() + bytes > m.options.memory_budget)
      return e.set(Status::OverBudget,
                   "streamer: a player of %s with a ring of %u blocks needs %llu bytes; the budget is %llu bytes and "
                   "%u players already use %llu",
                   clip.source_->name(), options.ring_blocks, (unsigned long long)bytes,
                   (unsigned long long)m.options.memory_budget, m.players.load(),
                   (unsigned long long)m.ring_bytes.load());
    Ring* ring = nullptr;
    for (auto& r : m.rings)
      if (!r->in_use && r->capacity >= options.ring_blocks) {
        ring = r.get();
        break;
      }
    if (!ring) {
      m.rings.push_back(std::make_unique<Ring>());
      ring = m.rings.back().get();
      ring->slots.reset(new Slot[options.ring_blocks]);
      ring->capacity = options.ring_blocks;
    }
    ring->in_use = true;
    m.ring_bytes += bytes;
    ++m.players;
    ++clip.players_;
    m.add_resident(int64_t(bytes));
    p->ring_ = ring;
  }
  for (uint32_t i = 0; i < options.ring_blocks; ++i) {
    Slot& s = p->ring_->slots[i];
    s.buffer.reserve(v);
    s.bytes.clear();
    if (clip.scalars_.track_count() > 0) s.bytes.reserve(clip.max_block_size());
    s.block = BlockBuffer::kNoBlock;
    s.retries = 0;
    s.reported = false;
    s.error->clear();
  }
  p->streamer_ = &m;
  p->clip_ = &clip;
  p->ring_count_ = options.ring_blocks;
  p->held_.assign(p->sampler_->base_pose().begin(), p->sampler_->base_pose().end());
  p->held_scalars_.assign(clip.scalars_.value_count(), 0.0f);
  p->looping_ = options.looping;
  p->rounding_ = options.rounding;
  p->speed_ = options.speed;
  p->max_retries_ = options.max_retries;
  p->dt_estimate_ = options.update_interval > 0.0 ? options.update_interval : 1.0 / 60.0;
  p->dt_mean_ = p->dt_estimate_;
  // Clamp keeps time in [0, end]; end is nudged up until locate() puts it exactly on the last frame, so a clamped
  // time gives the same pose as any time past the end.
  const float rate = v.sample_rate();
  double end = double(v.frame_count() - 1) / double(rate);
  while (end * double(rate) < double(v.frame_count() - 1)) end = std::nextafter(end, 1e300);
  p->end_time_ = end;
  p->time_ = options.start_time;
  if (p->looping_ == Looping::Clamp) p->time_ = std::clamp(p->time_, 0.0, p->end_time_);
  p->refresh(true);
  out = std::move(p);
  return Status::Ok;
}

void Streamer::Impl::destroy_player(Player& p) {
  for (uint32_t i = 0; i < p.ring_count_; ++i) {
    Slot& s = p.ring_->slots[i];
    for (;;) {
      uint64_t w = s.word.load(std::memory_order_acquire);
      const uint32_t st = state_of(w);
      if (st == kQueued || st == kReading || st == kRead) {
        if (s.word.compare_exchange_strong(w, pack(ticket_of(w), kFree), std::memory_order_acq_rel)) {
          cancelled.fetch_add(1, std::memory_order_relaxed);
          break;
        }
        continue;
      }
      if (st == kLoading) {  // a worker is decoding into the slot's buffer: one block, microseconds
        std::this_thread::yield();
        continue;
      }
      s.word.store(pack(ticket_of(w), kFree), std::memory_order_release);
      break;
    }
    s.buffer = BlockBuffer();
    s.bytes = {};
    s.block = BlockBuffer::kNoBlock;
  }
  const uint64_t bytes = Streamer::player_bytes(*p.clip_, p.ring_count_);
  std::lock_guard lock(setup_mutex);
  p.ring_->in_use = false;
  ring_bytes -= bytes;
  --players;
  --p.clip_->players_;
  add_resident(-int64_t(bytes));
}

StreamerCounters Streamer::counters() const {
  const Impl& m = *impl_;
  StreamerCounters c;
  c.blocks_read = m.blocks_read.load(std::memory_order_relaxed);
  c.bytes_read = m.bytes_read.load(std::memory_order_relaxed);
  c.blocks_decoded = m.blocks_decoded.load(std::memory_order_relaxed);
  c.decode_ns = m.decode_ns.load(std::memory_order_relaxed);
  c.misses = m.misses.load(std::memory_order_relaxed);
  c.failures = m.failures.load(std::memory_order_relaxed);
  c.cancelled = m.cancelled.load(std::memory_order_relaxed);
  c.queue_full = m.queue_full.load(std::memory_order_relaxed);
  c.latency_sum_ns = m.latency_sum_ns.load(std::memory_order_relaxed);
  c.latency_max_ns = m.latency_max_ns.load(std::memory_order_relaxed);
  c.resident_bytes = m.resident.load(std::memory_order_relaxed);
  c.peak_resident_bytes = m.peak_resident.load(std::memory_order_relaxed);
  c.budget_bytes = m.options.memory_budget;
  c.ring_bytes = m.ring_bytes.load(std::memory_order_relaxed);
  c.players = m.players.load(std::memory_order_relaxed);
  c.clips = m.clip_count.load(std::memory_order_relaxed);
  return c;
}

void Streamer::Impl::fail(const Request& r, const StreamError& error, uint32_t from_state) {
  // The message may only be written while no one else can touch the slot: take it to kLoading first (from
  // kReading the owner could cancel it meanwhile and reuse the slot), write, then publish kFailed.
  if (from_state != kLoading) {
    uint64_t expect = pack(r.ticket, from_state);
    if (!r.slot->word.compare_exchange_strong(expect, pack(r.ticket, kLoading), std::memory_order_acq_rel)) {
      cancelled.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  *r.slot->error = error;
  failures.fetch_add(1, std::memory_order_relaxed);
  r.slot->word.store(pack(r.ticket, kFailed), std::memory_order_release);
}

void Streamer::Impl::release_staging(int32_t index, bool from_io) {
  if (index < 0) return;
  {
    std::lock_guard lock(staging_mutex);
    free_staging.push_back(index);
  }
  // Wake the I/O thread only if it is waiting for a staging buffer (it sets io_starved before it checks).
  if (!from_io && io_starved.exchange(false)) signal_io();
}

int32_t Streamer::Impl::take_staging() {
  std::lock_guard lock(staging_mutex);
  if (free_staging.empty()) return -1;
  const int32_t i = free_staging.back();
  free_staging.pop_back();
  return i;
}

// The I/O thread: takes requests soonest deadline first, advises the OS of up to K reads, then reads them in
// order into staging buffers and hands them to the decode workers.
void Streamer::Impl::io_main() {
  const uint32_t k = options.max_reads_in_flight;
  std::vector<Request> batch;
  std::vector<int32_t> batch_staging;
  std::vector<uint8_t> batch_done;  // read already, by a Source::read_many of its source's blocks
  std::vector<ReadRange> ranges;
  std::vector<size_t> range_index;
  batch.reserve(k);
  batch_staging.reserve(k);
  batch_done.reserve(k);
  ranges.reserve(k);
  range_index.reserve(k);
  StreamError error;
  auto to_decoder = [this](const Request& r, int32_t staging_index, std::span<const std::byte> bytes) {
    {
      std::lock_guard lock(decode_mutex);
      decode_jobs.push_back(DecodeJob{r, staging_index, bytes});
      std::push_heap(decode_jobs.begin(), decode_jobs.end(), DecodeLaterFirst{});
    }
    decode_cv.notify_one();
  };
  while (true) {
    const uint32_t seen = io_signal.load(std::memory_order_acquire);
    if (!running.load(std::memory_order_acquire)) break;
    if (retired_count.load(std::memory_order_acquire) > 0) {
      std::vector<std::unique_ptr<StreamClip>> dead;
      {
        std::lock_guard lock(setup_mutex);
        dead.swap(retired);
        retired_count.store(0, std::memory_order_relaxed);
      }
    }
    Request r;
    while (submissions.pop(r)) {
      pending.push_back(r);
      std::push_heap(pending.begin(), pending.end(), LaterFirst{});
    }
    // Requests superseded in their slot stay in the heap until popped; drop them in bulk if they pile up.
    if (pending.size() > 2 * size_t(submissions.capacity())) {
      std::erase_if(pending, [](const Request& q) {
        return q.slot->word.load(std::memory_order_acquire) != pack(q.ticket, kQueued);
      });
      std::make_heap(pending.begin(), pending.end(), LaterFirst{});
    }
    bool progressed = false;
    batch.clear();
    batch_staging.clear();
    while (!pending.empty() && batch.size() < k) {
      const Request top = pending.front();
      uint64_t expect = pack(top.ticket, kQueued);
      if (!top.slot->word.compare_exchange_strong(expect, pack(top.ticket, kReading), std::memory_order_acq_rel)) {
        std::pop_heap(pending.begin(), pending.end(), LaterFirst{});  // cancelled or superseded
        pending.pop_back();
        cancelled.fetch_add(1, std::memory_order_relaxed);
        progressed = true;
        continue;
      }
      // The slot is ours now. Its player may still cancel it (and go away), but the clip stays: closed clips
      // are freed only by this thread, between requests.
      const BlockRange range = top.clip->view().block_range(top.block);
      const std::span<const std::byte> in_place = top.clip->source().direct(range.offset, range.size);
      int32_t staging_index = -1;
      if (in_place.empty()) {
        staging_index = take_staging();
        if (staging_index < 0) {
          io_starved.store(true);
          staging_index = take_staging();  // a worker may have freed one before it saw the flag
        }
        if (staging_index < 0) {
          // Every staging buffer waits for a decode: hand the slot back and wait for a worker.
          expect = pack(top.ticket, kReading);
          if (!top.slot->word.compare_exchange_strong(expect, pack(top.ticket, kQueued), std::memory_order_acq_rel)) {
            std::pop_heap(pending.begin(), pending.end(), LaterFirst{});
            pending.pop_back();
            cancelled.fetch_add(1, std::memory_order_relaxed);
            progressed = true;
            continue;
          }
          break;
        }
        io_starved.store(false);
      }
      std::pop_heap(pending.begin(), pending.end(), LaterFirst{});
      pending.pop_back();
      progressed = true;
      if (!in_place.empty()) {
        blocks_read.fetch_add(1, std::memory_order_relaxed);
        bytes_read.fetch_add(range.size, std::memory_order_relaxed);
        expect = pack(top.ticket, kReading);
        if (top.slot->word.compare_exchange_strong(expect, pack(top.ticket, kRead), std::memory_order_acq_rel))
          to_decoder(top, -1, in_place);
        continue;
      }
      std::vector<std::byte>& buffer = staging[size_t(staging_index)];
      if (buffer.size() < range.size) {
        const size_t before = buffer.capacity();
        buffer.resize(std::max<size_t>(range.size, staging_needed.load(std::memory_order_relaxed)));
        add_resident(int64_t(buffer.capacity()) - int64_t(before));
      }
      batch.push_back(top);
      batch_staging.push_back(staging_index);
    }
    // Advise every read of the batch first, so the kernel works on all of them while we wait on the first.
    if (batch.size() > 1)
      for (const Request& q : batch) {
        const BlockRange range = q.clip->view().block_range(q.block);
        q.clip->source().advise(range.offset, range.size, Access::Soon);
      }
    auto destination = [&](size_t i) {
      const uint32_t size = batch[i].clip->view().block_range(batch[i].block).size;
      return std::span<std::byte>(staging[size_t(batch_staging[i])].data(), size);
    };
    batch_done.assign(batch.size(), 0);
    for (size_t i = 0; i < batch.size(); ++i) {
      const Request& q = batch[i];
      const BlockRange range = q.clip->view().block_range(q.block);
      const std::span<std::byte> dst = destination(i);
      Source& source = q.clip->source();
      if (!batch_done[i] && i + 1 < batch.size()) {
        // This block and the batch's later ones from the same source, in one call where the source can.
        ranges.clear();
        range_index.clear();
        for (size_t j = i; j < batch.size(); ++j)
          if (!batch_done[j] && &batch[j].clip->source() == &source) {
            ranges.push_back({batch[j].clip->view().block_range(batch[j].block).offset, destination(j)});
            range_index.push_back(j);
          }
        const size_t copied = ranges.size() > 1 ? std::min(source.read_many(ranges), ranges.size()) : 0;
        for (size_t c = 0; c < copied; ++c) batch_done[range_index[c]] = 1;
      }
      error.clear();
      if (Status s = batch_done[i] ? Status::Ok : source.read(range.offset, dst, error); s != Status::Ok) {
        fail(q, error, kReading);
        release_staging(batch_staging[i], true);
        continue;
      }
      blocks_read.fetch_add(1, std::memory_order_relaxed);
      bytes_read.fetch_add(range.size, std::memory_order_relaxed);
      uint64_t expect = pack(q.ticket, kReading);
      if (!q.slot->word.compare_exchange_strong(expect, pack(q.ticket, kRead), std::memory_order_acq_rel)) {
        release_staging(batch_staging[i], true);  // cancelled by its player during the read
        cancelled.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      to_decoder(q, batch_staging[i], dst);
    }
    if (!progressed) io_signal.wait(seen, std::memory_order_acquire);
  }
}

// A decode worker: takes staged blocks soonest deadline first, checks the checksum and decodes into the slot.
void Streamer::Impl::worker_main(uint32_t index) {
  StreamError error;
  for (;;) {
    DecodeJob job;
    {
      std::unique_lock lock(decode_mutex);
      decode_cv.wait(lock, [this] { return !running.load(std::memory_order_acquire) || !decode_jobs.empty(); });
      if (!running.load(std::memory_order_acquire)) return;
      std::pop_heap(decode_jobs.begin(), decode_jobs.end(), DecodeLaterFirst{});
      job = decode_jobs.back();
      decode_jobs.pop_back();
    }
    const Request& r = job.request;
    Slot& slot = *r.slot;
    uint64_t expect = pack(r.ticket, kRead);
    if (!slot.word.compare_exchange_strong(expect, pack(r.ticket, kLoading), std::memory_order_acq_rel)) {
      release_staging(job.staging);  // cancelled by its player while staged
      cancelled.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    const int64_t t0 = now_ns();
    StreamClip& clip = *r.clip;
    const BlockRange range = clip.view().block_range(r.block);
    Status s = Status::Ok;
    error.clear();
    const uint32_t sum = options.verify_checksums ? checksum(job.bytes.data(), job.bytes.size()) : range.checksum;
    if (sum != range.checksum) {
      s = error.set(Status::ChecksumMismatch,
                    "%s: block %u (bytes [%llu, %llu)) fails its checksum: stored %08x, computed %08x",
                    clip.source().name(), r.block, (unsigned long long)range.offset,
                    (unsigned long long)(range.offset + range.size), range.checksum, sum);
    } else if ((s = from_runtime(clip.decoders_[index].decode_block(r.block, job.bytes, slot.buffer))) !=
               Status::Ok) {
      error.set(s, "%s: block %u (bytes [%llu, %llu)): %s", clip.source().name(), r.block,
                (unsigned long long)range.offset, (unsigned long long)(range.offset + range.size), describe(s));
    } else if (clip.scalars_.track_count() > 0) {
      slot.bytes.assign(job.bytes.begin(), job.bytes.end());  // within the capacity reserved for the clip
    }
    decode_ns.fetch_add(uint64_t(now_ns() - t0), std::memory_order_relaxed);
    blocks_decoded.fetch_add(1, std::memory_order_relaxed);
    release_staging(job.staging);
    // Request-to-ready latency, for the counters.
    const uint64_t latency = uint64_t(std::max<int64_t>(0, now_ns() - r.queued_at));
    latency_sum_ns.fetch_add(latency, std::memory_order_relaxed);
    uint64_t seen_max = latency_max_ns.load(std::memory_order_relaxed);
    while (latency > seen_max && !latency_max_ns.compare_exchange_weak(seen_max, latency, std::memory_order_relaxed)) {
    }
    if (s == Status::Ok)
      slot.word.store(pack(r.ticket, kReady), std::memory_order_release);
    else
      fail(r, error, kLoading);
  }
}

}  // namespace animz::streaming
