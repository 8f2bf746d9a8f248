// The compressor (compress.h) through the public API: the error bound on real clips measured independently of
// CompressStats, extreme thresholds, determinism across thread counts, rejection of damaged files, edge-case
// clip shapes, a 500-joint skeleton, both rotation formats and page-aligned output.
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include "codec_test_util.h"

using namespace animz;
using namespace animz::offline;
using namespace animz::test;

namespace {

struct Result {
  size_t bytes = 0;
  CompressStats stats;
  ErrorReport report;
};

// Compresses the clip, decodes it with ClipSampler (from the embedded skeleton) and measures every frame and
// midpoint with measure_error. Checks the bound, the view's shape and that CompressStats agrees.
Result round_trip(const Clip& clip, const CompressSettings& settings = {}) {
  CAPTURE(clip.name);
  Result r;
  Decoded d;
  d.bytes = compress(clip, settings, &r.stats);
  r.bytes = d.bytes.size();
  open_decoded(d);
  CHECK(d.view.joint_count() == clip.joint_count());
  CHECK(d.view.frame_count() == clip.frame_count);
  CHECK(d.view.sample_rate() == clip.sample_rate);
  const uint32_t length = d.view.block_frames();
  CHECK(d.view.block_count() == (clip.frame_count + length - 1) / length);
  if (settings.block_frames != 0) CHECK(length == settings.block_frames);
  else if (clip.frame_count > 64) CHECK(length == 16);
  CHECK(d.view.file_size() == d.bytes.size());
  r.report = measure(clip, d);
  INFO("worst joint " << r.report.worst_joint << " ('" << clip.skeleton.names[r.report.worst_joint] << "') at "
                      << r.report.worst_time << " s" << (r.report.worst_at_midpoint ? " (midpoint)" : "") << ": "
                      << mm(r.report.max) << ", threshold " << mm(clip.joint_error[r.report.worst_joint].threshold));
  CHECK(r.report.bound_held);
  CHECK(r.report.pct_within == 100.0);
  CHECK(r.report.joint_samples == uint64_t(clip.frame_count > 1 ? 2 * clip.frame_count - 1 : 1) * clip.joint_count());
  // CompressStats reports the same maximum the runtime's decode gives (the compressor verifies with it).
  CHECK(r.stats.max_error == doctest::Approx(r.report.max).epsilon(1e-9).scale(1e-12));
  CHECK(r.stats.default_tracks + r.stats.constant_tracks + r.stats.animated_tracks == clip.joint_count() * 3);
  CHECK(r.stats.animated_tracks == d.view.animated_count());
  CHECK(r.stats.constant_tracks == d.view.constant_count());
  return r;
}

std::string summary(const Clip& clip, const Result& r) {
  std::ostringstream s;
  s << clip.name << ": " << clip.joint_count() << " joints, " << clip.frame_count << " frames at " << clip.sample_rate
    << " Hz, " << clip.raw_bytes() << " -> " << r.bytes << " bytes (" << double(clip.raw_bytes()) / double(r.bytes)
    << ":1), max error " << mm(r.report.max) << ", " << r.stats.repair_rounds << " repair rounds";
  return s.str();
}

// Big clips are cut in sanitizer builds (several times slower) so the suite stays quick on 2 cores.
constexpr uint32_t kSanitizedFrames = 200;

void round_trip_file(const std::string& path, size_t expected_clips = 0) {
  const std::vector<Clip>& clips = clips_of(path);
  REQUIRE(!clips.empty());
  if (expected_clips) CHECK(clips.size() == expected_clips);
  for (const Clip& full : clips) {
    const Clip clip = cut_when_sanitized(full, kSanitizedFrames);
    const Result r = round_trip(clip);
    MESSAGE(summary(clip, r));
  }
}

Clip small_real_clip() { return frames(clip_of(kBvh0101), 200, 40); }  // 3 blocks: 16 + 16 + 8 frames

Clip with_threshold(Clip c, float threshold) {
  for (JointError& e : c.joint_error) e.threshold = threshold;
  return c;
}

std::vector<std::byte> flipped(std::vector<std::byte> bytes, size_t at, uint8_t mask) {
  bytes[at] ^= std::byte{mask};
  return bytes;
}

}  // namespace

TEST_CASE("round trip within the bound: 01_01.bvh") { round_trip_file(kBvh0101, 1); }
TEST_CASE("round trip within the bound: 01_03.bvh") { round_trip_file(kBvh0103, 1); }
TEST_CASE("round trip within the bound: Boxing_Toes.bvh") { round_trip_file(kBoxing, 1); }
TEST_CASE("round trip within the bound: knight.gltf, all 5 clips") { round_trip_file(kKnight, 5); }

TEST_CASE("round trip within the bound: ../shared ACL clips (acl/)") {
  ANIMZ_REQUIRE_SHARED();
  size_t n = 0;
  for (const std::string& path : shared_acl_files())
    if (path.find("/acl-cge/") == std::string::npos) {
      CAPTURE(path);
      round_trip_file(path, 1);
      ++n;
    }
  CHECK(n > 0);
}

TEST_CASE("round trip within the bound: ../shared ACL clips (acl-cge/)") {
  ANIMZ_REQUIRE_SHARED();
  size_t n = 0;
  for (const std::string& path : shared_acl_files())
    if (path.find("/acl-cge/") != std::string::npos) {
      CAPTURE(path);
      round_trip_file(path, 1);
      ++n;
    }
  CHECK(n > 0);
}

TEST_CASE("the bound holds at extreme thresholds (1 cm and 0.001 mm on every joint)") {
  const std::vector<Clip> sources = {frames(clip_of(kBvh0101), 0, kSanitized ? 120 : 600),
                                     cut_when_sanitized(clip_of(kKnight, 0), 120),
                                     cut_when_sanitized(clip_of(kBoxing), 120)};
  for (const Clip& source : sources) {
    const Result coarse = round_trip(with_threshold(source, 0.01f));
    const Result fine = round_trip(with_threshold(source, 1e-6f));
    MESSAGE(source.name << " at 1 cm: " << summary(with_threshold(source, 0.01f), coarse));
    MESSAGE(source.name << " at 0.001 mm: " << summary(with_threshold(source, 1e-6f), fine));
    CHECK(coarse.report.max <= 0.01);
    CHECK(fine.report.max <= 1e-6);
    CHECK(coarse.bytes < fine.bytes);
  }
}

TEST_CASE("a high-accuracy joint (1 m shell) holds its bound") {
  Clip c = cut_when_sanitized(clip_of(kBoxing), 300);
  const int32_t hand = c.skeleton.find(c.skeleton.names.back());
  REQUIRE(hand >= 0);
  c.joint_error[size_t(hand)].shell_distance = kHighAccuracyShellDistance;
  const Result r = round_trip(c);
  MESSAGE(summary(c, r));
}

TEST_CASE("the output is byte-identical with 1, 2 and 8 threads") {
  struct Case {
    Clip clip;
    CompressSettings settings;
  };
  std::vector<Case> cases;
  cases.push_back({cut_when_sanitized(clip_of(kBoxing), 160), {}});
  cases.push_back({cut_when_sanitized(clip_of(kKnight, 1), 160), {}});
  CompressSettings other;
  other.rotation_format = RotationFormat::DropW;
  other.page_aligned = true;
  other.order = SearchOrder::LeafToRoot;
  other.embed_skeleton = false;
  cases.push_back({frames(clip_of(kBvh0103), 0, kSanitized ? 160 : 800), other});
  for (Case& c : cases) {
    CAPTURE(c.clip.name);
    std::vector<std::vector<std::byte>> out;
    for (uint32_t threads : {1u, 2u, 8u}) {
      c.settings.threads = threads;
      out.push_back(compress(c.clip, c.settings));
    }
    CHECK(out[0].size() == out[1].size());
    CHECK(out[0] == out[1]);
    CHECK(out[0] == out[2]);
    // And the same again: no state leaks between runs.
    c.settings.threads = 2;
    CHECK(compress(c.clip, c.settings) == out[0]);
  }
}

TEST_CASE("every truncation of a small real clip is rejected or, past the metadata, refuses to decode") {
  const Clip clip = small_real_clip();
  const std::vector<std::byte> file = compress(clip);
  ClipView full;
  REQUIRE(ClipView::open(file, full) == Status::Ok);
  REQUIRE(full.block_count() == 3);
  const uint32_t metadata = full.metadata_size();
  REQUIRE(metadata < file.size());
  std::vector<size_t> bad;
  for (size_t len = 0; len < file.size(); ++len) {
    const std::span<const std::byte> cut(file.data(), len);
    ClipView view;
    const Status s = ClipView::open(cut, view);
    if (len < metadata) {
      // Less than the metadata: open fails.
      if (s != Status::Truncated) bad.push_back(len);
      continue;
    }
    // The view may be opened over the metadata alone (for streaming), but a sampler refuses it and every
    // block that is not wholly inside decodes to BadArgument.
    if (s != Status::Ok || view.file_size() != file.size()) {
      bad.push_back(len);
      continue;
    }
    ClipSampler sampler;
    if (sampler.init(view) != Status::BadArgument) bad.push_back(len);
    Decoder decoder;
    if (decoder.init(view) != Status::Ok) bad.push_back(len);
    BlockBuffer buffer;
    buffer.reserve(view);
    for (uint32_t b = 0; b < view.block_count(); ++b) {
      const BlockRange r = view.block_range(b);
      const bool inside = r.offset + r.size <= len;
      if (view.block_bytes(b).empty() == inside && r.size > 0) bad.push_back(len);
      const Status ds = decoder.decode_block(b, buffer);
      if (ds != (inside ? Status::Ok : Status::BadArgument)) bad.push_back(len);
      // A block's own bytes, cut short, are refused too.
      if (r.size > 0 && decoder.decode_block(b, full.block_bytes(b).first(r.size - 1), buffer) != Status::BadArgument)
        bad.push_back(len);
    }
  }
  INFO("file " << file.size() << " bytes, metadata " << metadata << "; first bad length "
               << (bad.empty() ? 0 : bad.front()));
  CHECK(bad.empty());
}

TEST_CASE("a flipped byte anywhere in the header or metadata is rejected") {
  const std::vector<std::byte> file = compress(small_real_clip());
  ClipView view;
  REQUIRE(ClipView::open(file, view) == Status::Ok);
  const uint32_t metadata = view.metadata_size();
  std::vector<std::string> bad;
  for (size_t at = 0; at < metadata; ++at)
    for (uint8_t mask : {uint8_t(0x01), uint8_t(0x10), uint8_t(0x80), uint8_t(0xff)}) {
      const std::vector<std::byte> damaged = flipped(file, at, mask);
      ClipView v;
      const Status s = ClipView::open(damaged, v);
      bool ok;
      if (at < 4) ok = s == Status::BadMagic;
      else if (at < 6) ok = s == Status::UnsupportedVersion;
      // Another track type: from the future, or scalar tracks only (1), which a clip with joints cannot be.
      else if (at == format::v2::kTrackTypeOffset) ok = s == Status::UnsupportedVersion || (mask == 1 && s == Status::Corrupt);
      else ok = s == Status::ChecksumMismatch || s == Status::Corrupt || s == Status::Truncated;
      if (!ok) bad.push_back("byte " + std::to_string(at) + " ^ " + std::to_string(mask) + ": " + describe(s));
    }
  INFO("metadata " << metadata << " bytes; " << bad.size() << " flips not rejected, first: "
                   << (bad.empty() ? "" : bad.front()));
  CHECK(bad.empty());
}

TEST_CASE("a corrupted block byte fails the block's checksum") {
  const std::vector<std::byte> file = compress(small_real_clip());
  ClipView view;
  REQUIRE(ClipView::open(file, view) == Status::Ok);
  std::vector<std::string> bad;
  for (uint32_t b = 0; b < view.block_count(); ++b) {
    const BlockRange r = view.block_range(b);
    CHECK(checksum(file.data() + r.offset, r.size) == r.checksum);
    for (uint64_t at = r.offset; at < r.offset + r.size; ++at) {
      const std::vector<std::byte> damaged = flipped(file, size_t(at), 0x04);
      ClipView v;
      REQUIRE(ClipView::open(damaged, v) == Status::Ok);  // the metadata does not cover the blocks
      Decoder checked;
      REQUIRE(checked.init(v) == Status::Ok);
      BlockBuffer buffer;
      buffer.reserve(v);
      const Status s = checked.decode_block(b, buffer);
      if (s != Status::ChecksumMismatch) bad.push_back("block " + std::to_string(b) + " byte " + std::to_string(at));
      // The other blocks are untouched.
      for (uint32_t o = 0; o < v.block_count(); ++o)
        if (o != b && checked.decode_block(o, buffer) != Status::Ok) bad.push_back("block " + std::to_string(o));
      // Unchecked, the damage is not noticed (or found impossible); never a crash.
      Decoder unchecked;
      REQUIRE(unchecked.init(v, {false, Isa::Auto}) == Status::Ok);
      const Status u = unchecked.decode_block(b, buffer);
      if (u != Status::Ok && u != Status::Corrupt) bad.push_back("unchecked: " + std::string(describe(u)));
    }
  }
  INFO(bad.size() << " problems, first: " << (bad.empty() ? "" : bad.front()));
  CHECK(bad.empty());
}

TEST_CASE("a joint's stored rotation makes up for its parent's decoded error") {
  // The search quantises a rotation against its parent as decoded (docs/codec.md, section 5): an animated
  // joint's decoded local rotation then follows conj(decoded parent) * raw parent * raw local, the rotation that
  // puts the joint where the clip has it (its object-space error is then its own), more closely than the raw
  // local rotation (whose rounding would add the parent's error to the joint's).
  struct Q {
    double x, y, z, w;
  };
  auto widen = [](const Quat& q) { return Q{q.x, q.y, q.z, q.w}; };
  auto mul = [](const Q& a, const Q& b) {
    return Q{a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
             a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
  };
  auto conj = [](const Q& q) { return Q{-q.x, -q.y, -q.z, q.w}; };
  auto angle = [](const Q& a, const Q& b) {  // of unit quaternions: float32 inputs are off by ~1e-7 in norm
    const double na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z + a.w * a.w);
    const double nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z + b.w * b.w);
    const double dot = std::fabs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w) / (na * nb);
    return 2.0 * std::acos(std::min(1.0, dot));
  };
  const Clip clip = small_real_clip();
  Decoded d;
  d.bytes = compress(clip, {});
  open_decoded(d);
  const uint32_t n = clip.joint_count();
  const auto& parents = clip.skeleton.parents;
  std::vector<std::vector<Q>> decoded(clip.frame_count, std::vector<Q>(n));
  std::vector<Transform> pose(n);
  for (uint32_t f = 0; f < clip.frame_count; ++f) {
    REQUIRE(d.sampler.sample(f / clip.sample_rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
    for (uint32_t k = 0; k < n; ++k) decoded[f][k] = widen(pose[k].rotation);
  }
  double to_raw = 0.0, to_compensating = 0.0;
  uint32_t joints = 0;
  for (uint32_t k = 0; k < n; ++k) {
    if (parents[k] < 0) continue;
    double moves = 0.0;  // animated in the file: its decoded rotation changes
    for (uint32_t f = 1; f < clip.frame_count; ++f) moves = std::max(moves, angle(decoded[f][k], decoded[0][k]));
    if (moves < 1e-4) continue;
    ++joints;
    for (uint32_t f = 0; f < clip.frame_count; ++f) {
      Q raw_parent{0, 0, 0, 1}, decoded_parent{0, 0, 0, 1};  // object rotations of k's parent
      for (int32_t a = parents[k]; a >= 0; a = parents[size_t(a)]) {
        raw_parent = mul(widen(clip.at(f, uint32_t(a)).rotation), raw_parent);
        decoded_parent = mul(decoded[f][size_t(a)], decoded_parent);
      }
      const Q raw_local = widen(clip.at(f, k).rotation);
      to_raw += angle(decoded[f][k], raw_local);
      to_compensating += angle(decoded[f][k], mul(conj(decoded_parent), mul(raw_parent, raw_local)));
    }
  }
  MESSAGE(joints << " animated joints under a parent: summed angle to the raw local rotation " << to_raw
                 << " rad, to the compensating one " << to_compensating << " rad");
  REQUIRE(joints >= 10);
  // Measured: 0.34 rad against 0.39; quantising the raw local rotations instead gives 0.33 against 0.29.
  CHECK(to_compensating < to_raw);
}

TEST_CASE("block lengths: explicit ones hold the bound; the automatic one never loses to 16 on a short clip") {
  const Clip& cmu = clip_of(kBvh0101);
  const Clip c = frames(cmu, 300, 40);
  for (uint32_t length : {1u, 8u, 16u, 24u, 32u}) {
    CAPTURE(length);
    CompressSettings s;
    s.block_frames = length;
    round_trip(c, s);
  }
  // 26 frames: 16 + 10 or one block of 26, whichever is smaller; 100 frames always 16.
  for (uint32_t count : {20u, 26u, 40u, 100u}) {
    CAPTURE(count);
    const Clip shorter = frames(cmu, 300, count);
    CompressSettings sixteen;
    sixteen.block_frames = 16;
    const Result a = round_trip(shorter), b = round_trip(shorter, sixteen);
    CHECK(a.bytes <= b.bytes);
    if (count == 100) CHECK(a.bytes == b.bytes);
  }
  CompressSettings bad;
  bad.block_frames = 33;
  CHECK_THROWS_AS(compress(c, bad), Error);
}

TEST_CASE("clips of 1, 2, 15, 16, 17, 31, 32 and 33 frames, and of 1 joint") {
  const Clip& cmu = clip_of(kBvh0101);
  for (uint32_t count : {1u, 2u, 15u, 16u, 17u, 31u, 32u, 33u}) {
    CAPTURE(count);
    const Clip c = frames(cmu, 300, count);
    const Result r = round_trip(c);
    if (count == 1) CHECK(r.report.joint_samples == c.joint_count());
  }
  // One joint: the CMU root (moving and turning), and a knight joint; with 1 and 17 frames.
  for (uint32_t count : {1u, 17u, 100u}) {
    CAPTURE(count);
    round_trip(first_joints(frames(cmu, 0, count), 1));
    round_trip(first_joints(frames(clip_of(kKnight, 2), 0, std::min(count, clip_of(kKnight, 2).frame_count)), 1));
  }
  // A clip that does not move at all: everything constant or rest pose.
  Clip still = frames(cmu, 500, 40);
  for (uint32_t f = 1; f < still.frame_count; ++f)
    for (uint32_t j = 0; j < still.joint_count(); ++j) still.at(f, j) = still.at(0, j);
  const Result r = round_trip(still);
  CHECK(r.stats.animated_tracks == 0);
  // Rest pose equal to the first frame: every track of the still clip is dropped.
  Clip rest = still;
  for (uint32_t j = 0; j < rest.joint_count(); ++j) rest.skeleton.rest[j] = rest.at(0, j);
  const Result rr = round_trip(rest);
  CHECK(rr.stats.default_tracks == rest.joint_count() * 3);
}

TEST_CASE("a 500-joint clip built from the CMU skeleton and motion") {
  const Clip& cmu = clip_of(kBvh0101);
  const uint32_t n = cmu.joint_count();
  REQUIRE(n > 10);
  const uint32_t copies = 499 / n, extra = 499 % n;
  const Clip big = replicate(cmu, copies, extra, kSanitized ? 48 : 240);
  REQUIRE(big.joint_count() == 500);
  CHECK_NOTHROW(validate(big, "big"));
  const Result r = round_trip(big);
  MESSAGE(summary(big, r));
}

TEST_CASE("DropW and DropLargest on Boxing_Toes") {
  const Clip clip = cut_when_sanitized(clip_of(kBoxing), kSanitizedFrames);
  CompressSettings largest, w;
  largest.rotation_format = RotationFormat::DropLargest;
  w.rotation_format = RotationFormat::DropW;
  const Result a = round_trip(clip, largest);
  // DropW must run and decode; the bound is checked in round_trip too, reported here either way.
  Decoded d;
  CompressStats ws;
  d.bytes = compress(clip, w, &ws);
  open_decoded(d);
  CHECK((d.view.flags() & format::kFlagDropLargest) == 0);
  const ErrorReport wr = measure(clip, d);
  MESSAGE("Boxing_Toes (" << clip.frame_count << " frames): DropLargest " << a.bytes << " bytes, max "
                          << mm(a.report.max) << "; DropW " << d.bytes.size() << " bytes, max " << mm(wr.max)
                          << " (CompressStats " << mm(ws.max_error) << ", " << ws.repair_rounds << " repair rounds, "
                          << wr.pct_within << "% of joint-samples within, worst joint '"
                          << clip.skeleton.names[wr.worst_joint] << "' at " << wr.worst_time << " s)"
                          << std::string(wr.bound_held ? "" : ": bound NOT held"));
  WARN(wr.bound_held);
  CHECK(a.report.bound_held);
}

TEST_CASE("page-aligned output: every block on a 4 KiB page, decoding identically") {
  const Clip clip = frames(clip_of(kKnight, 0), 0, std::min(50u, clip_of(kKnight, 0).frame_count));
  CompressSettings packed_settings, aligned_settings;
  aligned_settings.page_aligned = true;
  // The same block length for both (automatic lengths compare file sizes, which page padding changes).
  packed_settings.block_frames = aligned_settings.block_frames = 16;
  const std::vector<std::byte> packed = compress(clip, packed_settings);
  const std::vector<std::byte> aligned = compress(clip, aligned_settings);
  ClipView pv, av;
  REQUIRE(ClipView::open(packed, pv) == Status::Ok);
  REQUIRE(ClipView::open(aligned, av) == Status::Ok);
  CHECK((av.flags() & format::kFlagPageAligned) != 0);
  CHECK((pv.flags() & format::kFlagPageAligned) == 0);
  REQUIRE(av.block_count() == pv.block_count());
  REQUIRE(av.block_count() > 1);
  REQUIRE(av.animated_count() > 0);
  Decoder pd, ad;
  REQUIRE(pd.init(pv) == Status::Ok);
  REQUIRE(ad.init(av) == Status::Ok);
  BlockBuffer pb, ab;
  pb.reserve(pv);
  ab.reserve(av);
  for (uint32_t b = 0; b < av.block_count(); ++b) {
    CAPTURE(b);
    CHECK(av.block_range(b).offset % format::kPageSize == 0);
    REQUIRE(pd.decode_block(b, pb) == Status::Ok);
    REQUIRE(ad.decode_block(b, ab) == Status::Ok);
    CHECK(std::memcmp(pb.floats().data(), ab.floats().data(), pb.floats().size_bytes()) == 0);
  }
  Decoded d;
  d.bytes = aligned;
  open_decoded(d);
  const ErrorReport r = measure(clip, d);
  CHECK(r.bound_held);
}

TEST_CASE("without an embedded skeleton the clip needs the rest pose and then plays within the bound") {
  const Clip clip = frames(clip_of(kBvh0101), 0, 64);
  CompressSettings settings;
  settings.embed_skeleton = false;
  CompressStats stats;
  Decoded d;
  d.bytes = compress(clip, settings, &stats);
  REQUIRE(ClipView::open(d.bytes, d.view) == Status::Ok);
  CHECK_FALSE(d.view.has_skeleton());
  CHECK((d.view.flags() & format::kFlagSkeleton) == 0);
  CHECK(d.view.joint_name(0).empty());
  ClipSampler bare;
  REQUIRE(stats.default_tracks > 0);  // BVH offsets are the rest pose
  CHECK(bare.init(d.view) == Status::NoRestPose);
  REQUIRE(d.sampler.init(d.view, {}, clip.skeleton.rest) == Status::Ok);
  CHECK(measure(clip, d).bound_held);
  // The skeleton hash identifies the skeleton either way.
  std::vector<std::string_view> names(clip.skeleton.names.begin(), clip.skeleton.names.end());
  CHECK(d.view.skeleton_hash() == skeleton_hash(names, clip.skeleton.parents, clip.skeleton.rest));
}

TEST_CASE("the embedded skeleton is the clip's") {
  const Clip clip = frames(clip_of(kKnight, 0), 0, 20);
  const std::vector<std::byte> file = compress(clip);
  ClipView v;
  REQUIRE(ClipView::open(file, v) == Status::Ok);
  REQUIRE(v.has_skeleton());
  CHECK((v.flags() & format::kFlagSkeleton) != 0);
  for (uint32_t j = 0; j < clip.joint_count(); ++j) {
    CAPTURE(j);
    CHECK(v.joint_name(j) == clip.skeleton.names[j]);
    CHECK(v.parent(j) == clip.skeleton.parents[j]);
    const Transform r = v.rest(j);
    CHECK(std::memcmp(&r, &clip.skeleton.rest[j], sizeof(Transform)) == 0);
  }
  std::vector<std::string_view> names(clip.skeleton.names.begin(), clip.skeleton.names.end());
  CHECK(v.skeleton_hash() == skeleton_hash(names, clip.skeleton.parents, clip.skeleton.rest));
}

TEST_CASE("compress rejects invalid clips") {
  Clip c = frames(clip_of(kBvh0101), 0, 4);
  c.at(2, 3).rotation.x = std::nanf("");
  CHECK_THROWS_AS(compress(c), Error);
  Clip empty = frames(clip_of(kBvh0101), 0, 4);
  empty.frame_count = 0;
  empty.samples.clear();
  CHECK_THROWS_AS(compress(empty), Error);
  // More joints than the format holds.
  Clip huge;
  huge.name = "huge";
  huge.frame_count = 1;
  const uint32_t n = format::kMaxJoints + 1;
  for (uint32_t j = 0; j < n; ++j) {
    huge.skeleton.names.push_back("j" + std::to_string(j));
    huge.skeleton.parents.push_back(-1);
  }
  huge.skeleton.rest.assign(n, Transform{});
  huge.samples.assign(n, Transform{});
  huge.joint_error.assign(n, JointError{});
  CHECK_THROWS_AS(compress(huge), Error);
}

TEST_CASE("write_file_atomic and read_file") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "animz_compression_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "clip.animz").string();
  const std::vector<std::byte> a = compress(frames(clip_of(kBvh0101), 0, 20));
  write_file_atomic(path, a);
  CHECK(read_file(path) == a);
  // Overwriting replaces the file and leaves no temporary behind.
  const std::vector<std::byte> b = compress(frames(clip_of(kBvh0101), 20, 30));
  write_file_atomic(path, b);
  CHECK(read_file(path) == b);
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  CHECK(files == 1);
  try {
    read_file((dir / "missing.animz").string());
    FAIL("read_file of a missing file must throw");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("missing.animz") != std::string::npos);
  }
  CHECK_THROWS_AS(write_file_atomic((dir / "no_such_dir" / "x.animz").string(), a), Error);
  std::filesystem::remove_all(dir);
}
