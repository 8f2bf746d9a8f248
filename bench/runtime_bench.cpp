// animz_bench_runtime: decode and sampling speed on real clips, beside ACL 2.1's figures for the same motion.
//
// Every clip is compressed in-process (animz::offline::compress, default settings), then timed, warm cache:
//   decode_block   Decoder::decode_block over every block of the clip, for each instruction set the CPU runs;
//                  ns per block, and MB/s of compressed block bytes decoded.
//   forward        one pass sampling every frame time in order with ClipSampler::sample (playback), starting with
//                  empty block buffers so that every block decode is included (one-block clips too), divided by
//                  the number of poses. Also a pass at 60 Hz display times.
//   seek           ClipSampler::seek at random times (fixed seed): random access, ns per pose.
//   header         the block header parse a seek at those times pays (inspect::block_rates), ns per seek.
//   random sample  ClipSampler::sample at the same random times (whole-block decodes), for comparison.
//   joint          one joint per call: ClipSampler::sample_joint forward, ClipSampler::seek_joint at random times.
//   kept           forward and seek again with DecoderOptions::keep_headers (every block's header kept).
// Each figure is a median pass (--budget-ms of passes per figure): every pass is timed in pieces of tens of
// microseconds, and the figure sums each piece's median over the passes (bench_common.h, measure_passes), so a
// pass interrupted by the scheduler does not count its wait. The 10th percentile stands beside it: on a loaded
// machine, the passes that ran with warm caches. With --repeat N the whole set runs N times, clips interleaved,
// and the median of the N figures is reported. ACL's figures are from ../shared/reference/acl_ozz_reference*.csv.
// Nothing here asserts a time: it is not part of ctest. docs/performance.md has the results and how to read them.
//
// Usage: animz_bench_runtime [clip files...] [--filter TEXT] [--budget-ms N] [--repeat N] [--seeks N]
//                            [--only decode,forward,forward60,seek,header,random,joint,kept] [--gltf-rate HZ] [--shared DIR]
//                            [--write all|stored] [--looping clamp|wrap] [--frames N]

#include "bench_common.h"

#include <animz/compression/compress.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/inspect.h>

#include <cinttypes>
#include <cstring>

using namespace animz;
using namespace animz::offline;
using namespace animz::bench;

namespace {

volatile float g_sink = 0.0f;

[[noreturn]] void fail(const std::string& what, Status s) {
  std::fprintf(stderr, "error: %s: %s\n", what.c_str(), describe(s));
  std::exit(1);
}

void check(Status s, const std::string& what) {
  if (s != Status::Ok) fail(what, s);
}

// The same on the timed paths: the message is only built on failure (a string per call would be most of the
// time of a short clip's pose).
void check(Status s, const std::string& label, const char* what) {
  if (s != Status::Ok) fail(label + ": " + what, s);
}

// A fixed-seed generator (splitmix64), so every run and every platform seeks to the same times.
struct Rng {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double unit() { return double(next() >> 11) * 0x1.0p-53; }
};

// The timed figures, ns per operation.
enum Figure : int {
  kBlockScalar,   // per decode_block
  kBlockSse2,
  kBlockAvx2,
  kForward,       // per pose
  kForward60,     // per pose
  kSeek,          // per pose
  kRandomSample,  // per pose
  kJointForward,  // per joint
  kJointRandom,   // per joint
  kForwardKept,   // per pose, keep_headers
  kSeekKept,      // per pose, keep_headers
  kHeader,        // per block header parsed at the seek times (inspect::block_rates)
  kFigureCount
};

constexpr Isa kIsas[3] = {Isa::Scalar, Isa::Sse2, Isa::Avx2};

struct Prepared {
  const BenchClip* source = nullptr;
  std::vector<std::byte> file;
  ClipView view;
  uint64_t block_bytes = 0;
  size_t kept_bytes = 0;  // a keep_headers decoder's Decoder::bytes()
};

struct ClipResult {
  double ns[kFigureCount];   // medians
  double p10[kFigureCount];  // 10th percentiles
  // ClipSampler::sample / sample_joint calls that returned BadArgument and were retried, and all calls made.
  uint64_t retried = 0, calls = 0;
  ClipResult() {
    std::fill(std::begin(ns), std::end(ns), NAN);
    std::fill(std::begin(p10), std::end(p10), NAN);
  }
  void set(Figure f, const Timing& t) {
    ns[f] = t.median_ns;
    p10[f] = t.p10_ns;
  }
};

// Which figures to take (--only decode,forward,...): all by default; fewer for profiling under callgrind.
std::string g_only;
// --write stored: every ClipSampler writes only the sub-tracks the clip stores (PoseWrite::Stored), as ACL's
// writer skips the ones at the bind pose; the engine keeps its bind pose in the output.
PoseWrite g_write = PoseWrite::All;
// --looping wrap: every timed call with Looping::Wrap (a looping clip); the times stay within the clip.
Looping g_looping = Looping::Clamp;
bool want(const char* what) {
  return g_only.empty() || ("," + g_only + ",").find("," + std::string(what) + ",") != std::string::npos;
}

bool supported(Isa isa) {
  const Isa best = best_isa();
  if (isa == Isa::Scalar) return true;
  if (isa == Isa::Sse2) return best == Isa::Sse2 || best == Isa::Avx2;
  return best == Isa::Avx2;
}

std::string fmt(double v, int decimals = 1) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string ratio(double v) { return std::isfinite(v) ? fmt(v, 2) + "x" : "-"; }

// Operations per timed piece of a pass (measure_passes): tens of microseconds each.
constexpr uint32_t kBlocksPerPiece = 8, kPosesPerPiece = 64, kSeeksPerPiece = 32;

uint32_t pieces(uint32_t ops, uint32_t per_piece) { return (ops + per_piece - 1) / per_piece; }

ClipResult run_clip(const Prepared& pc, double budget_ns, uint32_t seek_count) {
  ClipResult r;
  const ClipView& view = pc.view;
  const std::string& label = pc.source->label;
  auto nothing = [] {};

  // decode_block, each instruction set, every block of the clip in order.
  for (int k = 0; k < 3 && view.animated_count() > 0 && want("decode"); ++k) {
    if (!supported(kIsas[k])) continue;
    DecoderOptions opt;
    opt.isa = kIsas[k];
    Decoder dec;
    check(dec.init(view, opt), label, "decoder init");
    BlockBuffer buf;
    buf.reserve(view);
    const uint32_t blocks = view.block_count();
    auto piece = [&](uint32_t c) {
      const uint32_t first = c * kBlocksPerPiece, end = std::min(blocks, first + kBlocksPerPiece);
      for (uint32_t b = first; b < end; ++b) check(dec.decode_block(b, buf), label, "decode_block");
      g_sink = g_sink + buf.floats()[0];
      return end - first;
    };
    r.set(Figure(kBlockScalar + k), measure_passes(piece, nothing, pieces(blocks, kBlocksPerPiece), budget_ns));
  }

  ClipSampler sampler;
  check(sampler.init(view, {}, {}, g_write), label, "sampler init");
  std::vector<Transform> pose(view.joint_count());
  // Before commit 1e16d55, ClipSampler::load could evict the block holding frame_a while loading frame_b's, and
  // sample() failed with BadArgument. Such a failure is retried (the retry succeeds) and counted, so a
  // regression shows in the report instead of stopping the run, and the timings include the wasted decode.
  auto sample_with = [&](ClipSampler& with, double t) {
    ++r.calls;
    Status s = with.sample(t, g_looping, Rounding::None, pose);
    if (s == Status::BadArgument) {
      ++r.retried;
      s = with.sample(t, g_looping, Rounding::None, pose);
    }
    check(s, label, "sample");
  };
  auto sample = [&](double t) { sample_with(sampler, t); };
  auto sample_joint = [&](double t, uint32_t joint, Transform& out) {
    ++r.calls;
    Status s = sampler.sample_joint(t, g_looping, joint, out);
    if (s == Status::BadArgument) {
      ++r.retried;
      s = sampler.sample_joint(t, g_looping, joint, out);
    }
    check(s, label, "sample_joint");
  };
  const double rate = view.sample_rate();
  const uint32_t frames = view.frame_count();

  // Playback passes (forward, forward60, kept: forward) start with empty block buffers and count every block
  // decode of the pass, whatever the clip's length, as the side-by-side harness behind
  // ../shared/reference/side_by_side_2026-12-17.csv did (it emptied animz's buffers before every timed pass):
  // a one-block 2-frame clip costs (block decode + 2 poses) / 2 per pose. A pass is timed in pieces of
  // kPosesPerPiece poses; a pass shorter than that is repeated within its piece until the piece holds
  // kPosesPerPiece poses (a piece of one or two poses would measure the clock), each repeat starting with
  // ClipSampler::evict_blocks. That eviction is then inside the timed piece where the harness's was not; it
  // is a few stores (about 1 ns) beside the block decode it forces (tens of ns), and keeps the method the same
  // for every clip. The first repeat's eviction, and a longer pass's, are untimed (between the passes).
  auto playback = [&](ClipSampler& with, uint32_t poses, double hz) {
    const uint32_t repeats = poses < kPosesPerPiece ? (kPosesPerPiece + poses - 1) / poses : 1;
    auto piece = [&](uint32_t c) {
      const uint32_t first = c * kPosesPerPiece, end = std::min(poses, first + kPosesPerPiece);
      for (uint32_t k = 0; k < repeats; ++k) {
        if (k > 0) with.evict_blocks();
        for (uint32_t i = first; i < end; ++i) sample_with(with, double(i) / hz);
      }
      g_sink = g_sink + pose[c % pose.size()].rotation.x;
      return (end - first) * repeats;
    };
    return measure_passes(piece, [&] { with.evict_blocks(); }, pieces(poses, kPosesPerPiece), budget_ns);
  };
  // With two blocks, both stay in the sampler's two buffers from one pass to the next; a seek across the
  // boundary (untimed) empties them, so that every sample_joint pass decodes every block as on a longer clip.
  auto evict_buffers = [&] {
    if (view.block_count() == 2)
      check(sampler.seek((view.block_frames() - 0.5) / rate, Looping::Clamp, Rounding::None, pose), "seek");
  };

  // Forward playback at every frame time, and at 60 Hz display times (interpolating between frames).
  if (want("forward")) r.set(kForward, playback(sampler, frames, rate));
  if (want("forward60")) r.set(kForward60, playback(sampler, uint32_t(std::floor(double(view.duration()) * 60.0)) + 1, 60.0));

  // Random times, fixed seed, uniform over the clip; a random joint for each.
  std::vector<double> times(seek_count);
  std::vector<uint32_t> joints(seek_count);
  Rng rng{0x616e696d7a2d3031ull};
  for (uint32_t i = 0; i < seek_count; ++i) {
    times[i] = rng.unit() * double(view.duration());
    joints[i] = uint32_t(rng.next() % view.joint_count());
  }
  const uint32_t seek_pieces = pieces(seek_count, kSeeksPerPiece);
  auto seek_range = [&](uint32_t c, uint32_t& first, uint32_t& end) {
    first = c * kSeeksPerPiece;
    end = std::min(seek_count, first + kSeeksPerPiece);
  };
  if (want("seek")) {
    auto piece = [&](uint32_t c) {
      uint32_t first, end;
      seek_range(c, first, end);
      for (uint32_t i = first; i < end; ++i)
        check(sampler.seek(times[i], g_looping, Rounding::None, pose), label, "seek");
      g_sink = g_sink + pose[0].translation.x;
      return end - first;
    };
    r.set(kSeek, measure_passes(piece, nothing, seek_pieces, budget_ns));
  }
  // What a seek spends on the block header: Decoder's parse of the block at each seek time (the rates copied out
  // after it are a few stores), with its cache of the last block parsed, as seek() has.
  if (want("header") && view.animated_count() > 0) {
    Decoder hdr;
    check(hdr.init(view), label, "decoder init (header)");
    std::vector<uint8_t> rates(view.animated_count());
    std::vector<uint32_t> blocks(seek_count);
    for (uint32_t i = 0; i < seek_count; ++i)
      blocks[i] = view.block_of(locate(frames, float(rate), times[i], Looping::Clamp).frame_a);
    auto piece = [&](uint32_t c) {
      uint32_t first, end;
      seek_range(c, first, end);
      for (uint32_t i = first; i < end; ++i)
        check(inspect::block_rates(hdr, blocks[i], view.block_bytes(blocks[i]), rates), label, "block_rates");
      g_sink = g_sink + rates[0];
      return end - first;
    };
    r.set(kHeader, measure_passes(piece, nothing, seek_pieces, budget_ns));
  }
  if (want("random")) {
    auto piece = [&](uint32_t c) {
      uint32_t first, end;
      seek_range(c, first, end);
      for (uint32_t i = first; i < end; ++i) sample(times[i]);
      g_sink = g_sink + pose[0].translation.y;
      return end - first;
    };
    r.set(kRandomSample, measure_passes(piece, nothing, seek_pieces, budget_ns));
  }
  // One joint per call: forward (every frame time, the joints in turn) and at the random times.
  if (want("joint")) {
    Transform out;
    const uint32_t n = view.joint_count();
    auto forward = [&](uint32_t c) {
      const uint32_t first = c * kPosesPerPiece, end = std::min(frames, first + kPosesPerPiece);
      for (uint32_t f = first; f < end; ++f) sample_joint(double(f) / rate, f % n, out);
      g_sink = g_sink + out.rotation.z;
      return end - first;
    };
    r.set(kJointForward, measure_passes(forward, evict_buffers, pieces(frames, kPosesPerPiece), budget_ns));
    auto random = [&](uint32_t c) {
      uint32_t first, end;
      seek_range(c, first, end);
      for (uint32_t i = first; i < end; ++i)
        check(sampler.seek_joint(times[i], g_looping, joints[i], out), label, "seek_joint");
      g_sink = g_sink + out.rotation.w;
      return end - first;
    };
    r.set(kJointRandom, measure_passes(random, nothing, seek_pieces, budget_ns));
  }
  // The same forward pass and seeks with every block's header kept.
  if (want("kept")) {
    ClipSampler kept;
    DecoderOptions keep;
    keep.keep_headers = true;
    check(kept.init(view, keep, {}, g_write), label, "sampler init (keep_headers)");
    r.set(kForwardKept, playback(kept, frames, rate));
    auto seeks = [&](uint32_t c) {
      uint32_t first, end;
      seek_range(c, first, end);
      for (uint32_t i = first; i < end; ++i) check(kept.seek(times[i], g_looping, Rounding::None, pose), label, "seek");
      g_sink = g_sink + pose[0].translation.z;
      return end - first;
    };
    r.set(kSeekKept, measure_passes(seeks, nothing, seek_pieces, budget_ns));
  }
  return r;
}

// The median of each figure over the repeats; the retry counts add up.
ClipResult combine(const std::vector<ClipResult>& runs) {
  ClipResult out;
  for (int f = 0; f < kFigureCount; ++f) {
    std::vector<double> v, q;
    for (const ClipResult& r : runs)
      if (std::isfinite(r.ns[f])) v.push_back(r.ns[f]), q.push_back(r.p10[f]);
    if (!v.empty()) out.ns[f] = median(v), out.p10[f] = median(q);
  }
  for (const ClipResult& r : runs) out.retried += r.retried, out.calls += r.calls;
  return out;
}

struct Acl {
  double forward_ns = NAN, random_ns = NAN, bytes = NAN;
};

Acl acl_of(const Prepared& pc) {
  Acl a;
  if (const Reference* ref = pc.source->ref) {
    a.forward_ns = ref->get("acl_decode_forward_us_per_pose") * 1000.0;
    a.random_ns = ref->get("acl_decode_random_us_per_pose") * 1000.0;
    a.bytes = ref->get("acl_bytes");
  }
  return a;
}

double mbps(const Prepared& pc, double block_ns) {
  return double(pc.block_bytes) / double(pc.view.block_count()) / block_ns * 1000.0;
}

void print_clip(const Prepared& pc, const ClipResult& r) {
  const ClipView& v = pc.view;
  const Acl acl = acl_of(pc);
  std::printf("\n### %s\n\n", pc.source->label.c_str());
  std::printf("%u joints, %u frames at %g Hz, %u blocks, %u animated sub-tracks; %zu bytes (%" PRIu64
              " in blocks), %.2f:1",
              v.joint_count(), v.frame_count(), double(v.sample_rate()), v.block_count(), v.animated_count(),
              pc.file.size(), pc.block_bytes, double(pc.source->clip.raw_bytes()) / double(pc.file.size()));
  if (pc.source->ref)
    std::printf("; ACL row `%s`: %.0f bytes (animz/ACL size %.3f)", pc.source->ref->clip.c_str(), acl.bytes,
                double(pc.file.size()) / acl.bytes);
  else
    std::printf("; no ACL figures for this clip");
  if (v.block_count() < 2 && v.animated_count() > 0) std::printf("; one block, decoded again in every playback pass");
  std::printf("\n\n| measure | animz median | animz p10 | ACL 2.1 | ACL / animz (median, p10) |\n"
              "|---|---:|---:|---:|---:|\n");
  const double frames_per_block = double(v.frame_count()) / double(v.block_count());
  for (int k = 0; k < 3; ++k) {
    const double ns = r.ns[kBlockScalar + k], q = r.p10[kBlockScalar + k];
    if (!std::isfinite(ns)) continue;
    std::printf("| decode_block %s: ns/block (ns/frame), MB/s | %s (%s), %s MB/s | %s (%s), %s MB/s | | |\n",
                isa_name(kIsas[k]), fmt(ns, 0).c_str(), fmt(ns / frames_per_block).c_str(),
                fmt(mbps(pc, ns), 0).c_str(), fmt(q, 0).c_str(), fmt(q / frames_per_block).c_str(),
                fmt(mbps(pc, q), 0).c_str());
  }
  auto row = [&](const char* what, Figure f, double acl_ns) {
    std::printf("| %s | %s | %s | %s | %s |\n", what, fmt(r.ns[f]).c_str(), fmt(r.p10[f]).c_str(),
                fmt(acl_ns, 0).c_str(),
                std::isfinite(acl_ns) ? (ratio(acl_ns / r.ns[f]) + ", " + ratio(acl_ns / r.p10[f])).c_str() : "");
  };
  row("forward sample(), every frame: ns/pose", kForward, acl.forward_ns);
  row("forward sample() at 60 Hz: ns/pose", kForward60, NAN);
  row("random seek(): ns/pose", kSeek, acl.random_ns);
  row("block header parse at the seek times: ns/seek", kHeader, NAN);
  row("random sample() (whole blocks): ns/pose", kRandomSample, NAN);
  row("sample_joint() forward: ns/joint", kJointForward, NAN);
  row("seek_joint() random: ns/joint", kJointRandom, NAN);
  row("keep_headers: forward sample(): ns/pose", kForwardKept, acl.forward_ns);
  row("keep_headers: random seek(): ns/pose", kSeekKept, acl.random_ns);
  std::printf("\nkeep_headers: the decoder holds %zu bytes (the file: %zu); seek / forward %s.\n", pc.kept_bytes,
              pc.file.size(), ratio(r.ns[kSeekKept] / r.ns[kForwardKept]).c_str());
  if (r.retried)
    std::printf("\nClipSampler returned BadArgument (retried) on %" PRIu64 " of %" PRIu64
                " sample/sample_joint calls: the block-buffer eviction bug is back (docs/performance.md).\n",
                r.retried, r.calls);
  // Targets on the medians; the p10 figures say what an unloaded machine would likely show.
  const double speedup = acl.forward_ns / r.ns[kForward], seek_ratio = r.ns[kSeek] / r.ns[kForward];
  if (std::isfinite(speedup) || std::isfinite(seek_ratio)) {
    const std::string fwd = !std::isfinite(speedup) ? "no ACL figure"
                            : speedup >= 3.0        ? "met (" + ratio(speedup) + ")"
                                                    : "MISSED (" + ratio(speedup) + ")";
    const std::string seek = !std::isfinite(seek_ratio) ? "-"
                             : seek_ratio <= 1.5        ? "met (" + ratio(seek_ratio) + ")"
                                                        : "MISSED (" + ratio(seek_ratio) + ")";
    std::printf("\nTargets: forward >= 3x faster than ACL: %s; random seek <= 1.5x forward (issue 11): %s.\n", fwd.c_str(),
                seek.c_str());
  }
  std::fflush(stdout);
}

void print_summary(const std::vector<Prepared>& clips, const std::vector<ClipResult>& results) {
  std::printf("\n### Summary\n\nMedians, ns per block, pose or joint (p10: 10th percentile); ACL columns from the "
              "reference CSV; x = ACL / animz.\n\n");
  std::printf("| clip | joints | frames | block scalar | block sse2 | block avx2 | MB/s (best isa) | forward | "
              "fwd p10 | ACL fwd | x | seek | seek p10 | ACL rnd | x | seek / fwd | fwd 60 Hz | joint fwd | joint rnd | "
              "kept: fwd | kept: seek | kept: seek / fwd | kept: bytes / file | header |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
              "---:|---:|---:|\n");
  for (size_t i = 0; i < clips.size(); ++i) {
    const Prepared& pc = clips[i];
    const ClipResult& r = results[i];
    const Acl acl = acl_of(pc);
    double best = NAN;
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(r.ns[kBlockScalar + k]) && !(r.ns[kBlockScalar + k] >= best)) best = r.ns[kBlockScalar + k];
    std::printf("| %s | %u | %u | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                pc.source->label.c_str(), pc.view.joint_count(), pc.view.frame_count(),
                fmt(r.ns[kBlockScalar], 0).c_str(), fmt(r.ns[kBlockSse2], 0).c_str(), fmt(r.ns[kBlockAvx2], 0).c_str(),
                fmt(mbps(pc, best), 0).c_str(), fmt(r.ns[kForward]).c_str(), fmt(r.p10[kForward]).c_str(),
                fmt(acl.forward_ns, 0).c_str(), ratio(acl.forward_ns / r.ns[kForward]).c_str(),
                fmt(r.ns[kSeek]).c_str(), fmt(r.p10[kSeek]).c_str(), fmt(acl.random_ns, 0).c_str(),
                ratio(acl.random_ns / r.ns[kSeek]).c_str(), ratio(r.ns[kSeek] / r.ns[kForward]).c_str(),
                fmt(r.ns[kForward60]).c_str(), fmt(r.ns[kJointForward]).c_str(), fmt(r.ns[kJointRandom]).c_str(),
                fmt(r.ns[kForwardKept]).c_str(), fmt(r.ns[kSeekKept]).c_str(),
                ratio(r.ns[kSeekKept] / r.ns[kForwardKept]).c_str(),
                fmt(double(pc.kept_bytes) / double(pc.file.size()), 2).c_str(), fmt(r.ns[kHeader]).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CommonArgs args;
  uint32_t seeks = 2048;
  int repeat = 1;
  animz::cli::Parser p("animz_bench_runtime", "[CLIP...] [options]",
                       "Measures decoding, playback, seeks and single-joint sampling of each clip.");
  args.add_to(p, true);
  p.number("--seeks", "N", "a whole number", "random times per pass (default 2048)", &seeks, animz::cli::Positive);
  p.number("--repeat", "N", "a whole number", "runs of every figure (default 1)", &repeat, animz::cli::Positive);
  p.text("--only", "LIST", "decode,forward,forward60,seek,header,random,joint,kept: only these figures", &g_only);
  std::string write = "all";
  p.text("--write", "all|stored", "which sub-tracks a pose writes (PoseWrite; default all)", &write);
  std::string looping = "clamp";
  p.text("--looping", "clamp|wrap", "the Looping of every timed call (default clamp)", &looping);
  uint32_t keep_frames = 0;
  p.number("--frames", "N", "a whole number", "keep only each clip's first N frames (1: nothing animated)",
           &keep_frames, animz::cli::Positive);
  if (auto code = p.parse(argc, argv)) return *code;
  if (write != "all" && write != "stored") {
    std::fprintf(stderr, "animz_bench_runtime: --write takes all or stored, not '%s'\n", write.c_str());
    return 2;
  }
  g_write = write == "stored" ? PoseWrite::Stored : PoseWrite::All;
  if (looping != "clamp" && looping != "wrap") {
    std::fprintf(stderr, "animz_bench_runtime: --looping takes clamp or wrap, not '%s'\n", looping.c_str());
    return 2;
  }
  g_looping = looping == "wrap" ? Looping::Wrap : Looping::Clamp;
  print_machine("animz_bench_runtime");
  std::printf("best isa: %s; %.0f ms per figure, %d repeat(s); %u random times per pass\n", isa_name(best_isa()),
              args.budget_ms, repeat, seeks);
  const auto refs = read_references(args.shared_dir + "/reference");
  const std::vector<std::string> paths = args.paths.empty() ? default_clip_paths(args.shared_dir) : args.paths;
  std::vector<BenchClip> sources = load_clips(paths, refs, args.filter, args.gltf_rate);
  if (keep_frames > 0)
    for (BenchClip& c : sources) {
      if (c.clip.frame_count <= keep_frames) continue;
      c.clip.frame_count = keep_frames;
      c.clip.samples.resize(size_t(keep_frames) * c.clip.joint_count());
      c.label += "@" + std::to_string(keep_frames) + "f";
      c.ref = nullptr;  // ACL's figures are for the whole clip
    }
  std::printf("poses write %s sub-tracks, Looping::%s%s\n", g_write == PoseWrite::Stored ? "only the stored" : "every",
              g_looping == Looping::Wrap ? "Wrap" : "Clamp",
              keep_frames ? (", clips cut to their first " + std::to_string(keep_frames) + " frames").c_str() : "");

  std::vector<Prepared> clips;
  clips.reserve(sources.size());
  for (const BenchClip& c : sources) {
    Prepared pc;
    pc.source = &c;
    try {
      pc.file = compress(c.clip);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "skipping %s: %s\n", c.label.c_str(), e.what());
      continue;
    }
    clips.push_back(std::move(pc));
    // The view points into the file's bytes, which moving the vector keeps in place.
    Prepared& p = clips.back();
    check(ClipView::open(p.file, p.view), c.label + ": open");
    for (uint32_t b = 0; b < p.view.block_count(); ++b) p.block_bytes += p.view.block_range(b).size;
    DecoderOptions keep;
    keep.keep_headers = true;
    Decoder kept;
    check(kept.init(p.view, keep), c.label + ": decoder init (keep_headers)");
    p.kept_bytes = kept.bytes();
  }
  if (clips.empty()) {
    std::fprintf(stderr, "no clips (looked in %s/data/acl and the Debian packages' folders)\n",
                 args.shared_dir.c_str());
    return 1;
  }

  std::vector<std::vector<ClipResult>> runs(clips.size());
  for (int rep = 0; rep < repeat; ++rep)
    for (size_t i = 0; i < clips.size(); ++i) {
      std::fprintf(stderr, "\r[%d/%d] %-40s", rep + 1, repeat, clips[i].source->label.c_str());
      runs[i].push_back(run_clip(clips[i], args.budget_ms * 1e6, seeks));
    }
  std::fprintf(stderr, "\r%-60s\r", "");
  std::vector<ClipResult> results;
  for (size_t i = 0; i < clips.size(); ++i) {
    results.push_back(combine(runs[i]));
    print_clip(clips[i], results.back());
  }
  print_summary(clips, results);

  // The checksum each block gets on its first decode (DecoderOptions::verify_checksums).
  std::vector<uint8_t> bytes(1 << 16, 0x5a);
  uint32_t h = 0;
  const Timing t = measure([&] { h ^= checksum(bytes.data(), bytes.size()); }, [] {}, double(bytes.size()),
                           args.budget_ms * 1e6);
  g_sink = g_sink + float(h & 1u);
  std::printf("\nchecksum (each block's first decode): %.3f ns/byte\n", t.median_ns);
  std::printf("load average at the end: %s\n", load_average().c_str());
  return 0;
}
