// The runtime (clip_view.h, block_decoder.h, sampler.h, clip_sampler.h) through the public API: bit-exact
// decoding on every instruction set and on the random-access path, interpolation and looping edge cases,
// checksums, bad input, and no allocation after init (this executable replaces the global operator new).
#include <animz/compression/file_io.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/glm.h>
#include <animz/runtime/inspect.h>
#include <animz/runtime/matrix.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <memory>
#include <cstring>
#include <limits>
#include <new>
#include <set>

#include "codec_test_util.h"
#include "fuzz/reseal.h"

#include "counting_allocator.h"
using animz::test::g_allocations;

using namespace animz;
using namespace animz::offline;
using namespace animz::test;

namespace {

// The instruction sets this CPU runs, scalar first.
std::vector<Isa> supported_isas() {
  std::vector<Isa> out{Isa::Scalar};
  const Isa best = best_isa();
  if (best == Isa::Sse2 || best == Isa::Avx2) out.push_back(Isa::Sse2);
  if (best == Isa::Avx2) out.push_back(Isa::Avx2);
  return out;
}

bool same_bits(const Transform& a, const Transform& b) { return std::memcmp(&a, &b, sizeof(Transform)) == 0; }
bool same_bits(std::span<const Transform> a, std::span<const Transform> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size_bytes()) == 0;
}

// Components of an animated sub-track that hold values (translation and scale leave w unused).
uint32_t components(const inspect::AnimatedTrack& t) { return t.sub_track == format::kRotation ? 4u : 3u; }

// Whether frames [first, end) of every track of two buffers hold the same bits. Reports the first difference.
bool same_frames(std::span<const inspect::AnimatedTrack> tracks, const BlockBuffer& a, const BlockBuffer& b, uint32_t first,
                 uint32_t end, std::string* where = nullptr) {
  for (uint32_t i = 0; i < tracks.size(); ++i)
    for (uint32_t c = 0; c < components(tracks[i]); ++c)
      for (uint32_t f = first; f < end; ++f) {
        const float x = inspect::value(a, i, c, f), y = inspect::value(b, i, c, f);
        if (std::memcmp(&x, &y, 4) != 0) {
          if (where)
            *where = "track " + std::to_string(i) + " (joint " + std::to_string(tracks[i].joint) + ", sub-track " +
                     std::to_string(tracks[i].sub_track) + ") component " + std::to_string(c) + " frame " +
                     std::to_string(f) + ": " + std::to_string(x) + " vs " + std::to_string(y);
          return false;
        }
      }
  return true;
}

// Every block of a clip decoded once with the scalar decoder, and poses built from them with a Sampler: the
// reference the other paths must match bit for bit.
struct Reference {
  std::vector<BlockBuffer> blocks;
  Sampler sampler;
  std::vector<inspect::AnimatedTrack> tracks;
  uint32_t block_frames = 0;

  explicit Reference(const ClipView& view, std::span<const Transform> rest = {}) : block_frames(view.block_frames()) {
    Decoder d;
    REQUIRE(d.init(view, {true, Isa::Scalar}) == Status::Ok);
    tracks.resize(view.animated_count());
    REQUIRE(inspect::animated_tracks(view, tracks) == Status::Ok);
    blocks.resize(view.block_count());
    for (uint32_t b = 0; b < view.block_count(); ++b) {
      blocks[b].reserve(view);
      REQUIRE(d.decode_block(b, blocks[b]) == Status::Ok);
    }
    REQUIRE(sampler.init(view, rest) == Status::Ok);
  }

  std::vector<Transform> pose(const SamplePoint& p) const {
    std::vector<Transform> out(sampler.base_pose().size());
    REQUIRE(sampler.sample(p, blocks[p.frame_a / block_frames], blocks[p.frame_b / block_frames], out) == Status::Ok);
    return out;
  }
  std::vector<Transform> frame(uint32_t f) const { return pose({f, f, 0.0f}); }
};

// 16-frame blocks whatever the clip's length: the tests below lay out blocks by hand.
CompressSettings sixteen() {
  CompressSettings s;
  s.block_frames = 16;
  return s;
}

// Compresses a clip into d and opens it (with the clip's rest pose when the file leaves out the skeleton).
void compress_into(Decoded& d, const Clip& clip, const CompressSettings& settings = sixteen(),
                   CompressStats* stats = nullptr) {
  d.bytes = compress(clip, settings, stats);
  open_decoded(d, {}, settings.embed_skeleton ? std::span<const Transform>{} : std::span<const Transform>(clip.skeleton.rest));
}

// The checks of "decoded poses match bit for bit" on one clip: every ISA against the scalar decoder, every
// decode_frames window against decode_block, ClipSampler playback against the reference, and the compressor's
// own measurement against ours.
void check_bit_exact(const Clip& clip, const CompressSettings& settings = {}) {
  CAPTURE(clip.name);
  Decoded d;
  CompressStats stats;
  compress_into(d, clip, settings, &stats);
  const ClipView& view = d.view;
  const std::span<const Transform> rest =
      settings.embed_skeleton ? std::span<const Transform>{} : std::span<const Transform>(clip.skeleton.rest);
  const Reference ref(view, rest);
  std::vector<std::string> bad;
  std::string where;

  for (Isa isa : supported_isas()) {
    CAPTURE(isa_name(isa));
    Decoder dec;
    REQUIRE(dec.init(view, {true, isa}) == Status::Ok);
    CHECK(dec.isa() == isa);
    BlockBuffer buf;
    buf.reserve(view);
    for (uint32_t b = 0; b < view.block_count(); ++b) {
      REQUIRE(dec.decode_block(b, buf) == Status::Ok);
      CHECK(buf.block() == b);
      CHECK(buf.valid_frames() == (1u << view.block_frames(b)) - 1u);
      if (!same_frames(ref.tracks, ref.blocks[b], buf, 0, view.block_frames(b), &where))
        bad.push_back(std::string(isa_name(isa)) + " block " + std::to_string(b) + ": " + where);
    }
  }

  // decode_frames: every single frame and every pair of neighbouring frames, into a buffer holding another block.
  Decoder dec;
  REQUIRE(dec.init(view) == Status::Ok);
  BlockBuffer buf;
  buf.reserve(view);
  for (uint32_t b = 0; b < view.block_count(); ++b) {
    const uint32_t n = view.block_frames(b);
    for (uint32_t count : {1u, 2u})
      for (uint32_t f = 0; f + count <= n; ++f) {
        buf.clear();
        if (view.block_count() > 1) REQUIRE(dec.decode_block(b == 0 ? 1 : 0, buf) == Status::Ok);
        REQUIRE(dec.decode_frames(b, view.block_bytes(b), f, count, buf) == Status::Ok);
        const uint32_t mask = ((1u << count) - 1u) << f;
        if (buf.block() != b || buf.valid_frames() != mask)
          bad.push_back("decode_frames marks the wrong frames valid, block " + std::to_string(b));
        if (!same_frames(ref.tracks, ref.blocks[b], buf, f, f + count, &where))
          bad.push_back("decode_frames block " + std::to_string(b) + " frame " + std::to_string(f) + ": " + where);
      }
  }

  // The sampler's blend on every ISA equals the reference's (the default ISA) at every frame and midpoint.
  for (Isa isa : supported_isas()) {
    Sampler sampler;
    REQUIRE(sampler.init(view, rest, isa) == Status::Ok);
    std::vector<Transform> out(view.joint_count());
    for (uint32_t step = 0; step < 2 * view.frame_count(); ++step) {
      const SamplePoint p = locate(view.frame_count(), view.sample_rate(), step * 0.5 / view.sample_rate(), Looping::Wrap);
      REQUIRE(sampler.sample(p, ref.blocks[p.frame_a / ref.block_frames], ref.blocks[p.frame_b / ref.block_frames], out) == Status::Ok);
      if (!same_bits(out, ref.pose(p))) {
        bad.push_back(std::string("Sampler on ") + isa_name(isa) + " at step " + std::to_string(step));
        break;
      }
    }
  }

  // With every block's header kept, seeks (twice, from the kept header the second time) equal the reference.
  {
    ClipSampler kept;
    DecoderOptions keep;
    keep.keep_headers = true;
    REQUIRE(kept.init(view, keep, rest) == Status::Ok);
    CHECK(kept.decoder().bytes() > d.sampler.decoder().bytes());
    std::vector<Transform> out(view.joint_count());
    for (int pass = 0; pass < 2; ++pass)
      for (uint32_t step = 0; step < 2 * view.frame_count(); ++step) {
        const double t = step * 0.5 / view.sample_rate();
        REQUIRE(kept.seek(t, Looping::Wrap, Rounding::None, out) == Status::Ok);
        if (!same_bits(out, ref.pose(locate(view.frame_count(), view.sample_rate(), t, Looping::Wrap)))) {
          bad.push_back("seek with kept headers, pass " + std::to_string(pass) + " at " + std::to_string(t));
          break;
        }
      }
  }

  // ClipSampler playback (and seek) equals the reference at every frame and midpoint.
  std::vector<Transform> pose(view.joint_count()), sought(view.joint_count());
  for (uint32_t step = 0; step < 2 * view.frame_count(); ++step) {
    const double t = step * 0.5 / view.sample_rate();
    for (Looping looping : {Looping::Clamp, Looping::Wrap}) {
      const SamplePoint p = locate(view.frame_count(), view.sample_rate(), t, looping);
      REQUIRE(d.sampler.sample(t, looping, Rounding::None, pose) == Status::Ok);
      REQUIRE(d.sampler.seek(t, looping, Rounding::None, sought) == Status::Ok);
      const std::vector<Transform> expect = ref.pose(p);
      if (!same_bits(pose, expect)) bad.push_back("sample at " + std::to_string(t));
      if (!same_bits(sought, expect)) bad.push_back("seek at " + std::to_string(t));
    }
  }
  INFO(bad.size() << " differences, first: " << (bad.empty() ? "" : bad.front()));
  CHECK(bad.empty());

  // The compressor measured the same decode (it verifies through ClipSampler): its maximum is ours.
  const ErrorReport r = measure(clip, d);
  CHECK(r.bound_held);
  CHECK(stats.max_error == doctest::Approx(r.max).epsilon(1e-12).scale(1e-15));
}

void check_bit_exact_file(const std::string& path) {
  for (const Clip& clip : clips_of(path)) check_bit_exact(cut_when_sanitized(clip, 200));
}

// A small real clip whose last block is short: 40 frames (16 + 16 + 8) by default.
Clip short_clip(uint32_t count = 40) { return frames(clip_of(kBvh0101), 600, count); }

}  // namespace

TEST_CASE("the counting allocator counts") {
  const uint64_t before = g_allocations.load();
  void* p = ::operator new(24);
  ::operator delete(p);
  std::vector<int> v(100);
  CHECK(g_allocations.load() >= before + 2);
  CHECK(v.size() == 100);
}

TEST_CASE("bit-exact decoding on every ISA and path: 01_01.bvh") { check_bit_exact_file(kBvh0101); }
TEST_CASE("bit-exact decoding on every ISA and path: 01_03.bvh") { check_bit_exact_file(kBvh0103); }
TEST_CASE("bit-exact decoding on every ISA and path: Boxing_Toes.bvh") { check_bit_exact_file(kBoxing); }
TEST_CASE("bit-exact decoding on every ISA and path: knight.gltf") {
  CHECK(clips_of(kKnight).size() == 5);
  check_bit_exact_file(kKnight);
}
TEST_CASE("bit-exact decoding on every ISA and path: ../shared ACL clips") {
  ANIMZ_REQUIRE_SHARED();
  const std::vector<std::string> files = shared_acl_files();
  CHECK(!files.empty());
  for (const std::string& f : files) check_bit_exact_file(f);
}

TEST_CASE("bit-exact decoding: DropW, page-aligned and extreme-threshold files") {
  const Clip base = frames(clip_of(kBoxing), 1000, kSanitized ? 64 : 300);
  CompressSettings w;
  w.rotation_format = RotationFormat::DropW;
  CompressSettings aligned;
  aligned.page_aligned = true;
  for (const CompressSettings& s : {w, aligned}) {
    Decoded d;
    compress_into(d, base, s);
    const Reference ref(d.view);
    for (Isa isa : supported_isas()) {
      Decoder dec;
      REQUIRE(dec.init(d.view, {true, isa}) == Status::Ok);
      BlockBuffer buf;
      buf.reserve(d.view);
      for (uint32_t b = 0; b < d.view.block_count(); ++b) {
        REQUIRE(dec.decode_block(b, buf) == Status::Ok);
        std::string where;
        CHECK_MESSAGE(same_frames(ref.tracks, ref.blocks[b], buf, 0, d.view.block_frames(b), &where), where);
      }
    }
  }
  // At 0.001 mm most tracks need the widest rates, up to raw float32, which the decoders read on their own path.
  Clip fine = base;
  for (JointError& e : fine.joint_error) e.threshold = 1e-6f;
  check_bit_exact(fine);
  {
    Decoded d;
    compress_into(d, fine);
    Decoder dec;
    REQUIRE(dec.init(d.view) == Status::Ok);
    std::vector<uint8_t> rates(d.view.animated_count());
    uint32_t raw = 0;
    for (uint32_t b = 0; b < d.view.block_count(); ++b) {
      REQUIRE(inspect::block_rates(dec, b, d.view.block_bytes(b), rates) == Status::Ok);
      raw += uint32_t(std::count(rates.begin(), rates.end(), uint8_t(format::kRateFloat)));
    }
    CHECK(raw > 0);
  }
  Clip coarse = base;
  for (JointError& e : coarse.joint_error) e.threshold = 0.01f;
  check_bit_exact(coarse);
}

TEST_CASE("bit-exact decoding: a 7-byte block, blocks of records only, a lane group of one track, and groups of mixed kinds") {
  // One joint turning once per block and holding still within it: every block is its 1-byte header and one
  // 6-byte range record, padded to 8 bytes.
  const Clip cmu = frames(clip_of(kBvh0101), 0, 48);
  Clip steps = first_joints(cmu, 1);
  for (uint32_t f = 0; f < steps.frame_count; ++f) {
    steps.at(f, 0) = cmu.at(f / 16 * 16, 0);
    steps.at(f, 0).translation = cmu.at(0, 0).translation;
  }
  // Without the skeleton section the last block ends the file unpadded: 7 bytes, too small for the 8-byte
  // loads of the fast paths, which must not read past it.
  CompressSettings bare = sixteen();
  bare.embed_skeleton = false;
  {
    Decoded d;
    compress_into(d, steps, bare);
    REQUIRE(d.view.animated_count() == 1);
    CHECK(d.view.block_range(d.view.block_count() - 1).size == 7);
  }
  check_bit_exact(steps, bare);
  check_bit_exact(steps);

  // Six joints held still within each block: the blocks are their header and records, under the 48 bytes from
  // which the AVX2 parse reads a lane vector's 8 records, so the last one ending the file takes the bounded
  // 8-byte loads instead (AddressSanitizer sees a read past it).
  Clip held = first_joints(cmu, 6);
  for (uint32_t f = 0; f < held.frame_count; ++f)
    for (uint32_t j = 0; j < 6; ++j) held.at(f, j) = cmu.at(f / 16 * 16, j);
  {
    Decoded d;
    compress_into(d, held, bare);
    const uint32_t last = d.view.block_count() - 1;
    CHECK(d.view.block_range(last).size >= 8);
    CHECK(d.view.block_range(last).size < 48);
  }
  check_bit_exact(held, bare);

  // The CMU root moves and turns: its rotation and translation share a lane group.
  check_bit_exact(first_joints(cmu, 1));
  // 17 joints: rotations past the first group, and the root translation after them in the third.
  check_bit_exact(first_joints(cmu, 17));
}

TEST_CASE("to_matrix and multiply: hand-computed transforms") {
  // 90 degrees about z, then scale (2, 3, 4), then a translation: x goes to 2y, y to -3x, z to 4z.
  const float h = std::sqrt(0.5f);
  const Transform t{{0.0f, 0.0f, h, h}, {1.0f, 2.0f, 3.0f}, {2.0f, 3.0f, 4.0f}};
  const Mat4 m = to_matrix(t);
  auto apply = [](const Mat4& a, float x, float y, float z) {
    return std::array<float, 3>{a.m[0] * x + a.m[4] * y + a.m[8] * z + a.m[12], a.m[1] * x + a.m[5] * y + a.m[9] * z + a.m[13],
                                a.m[2] * x + a.m[6] * y + a.m[10] * z + a.m[14]};
  };
  auto near = [](const std::array<float, 3>& p, float x, float y, float z) {
    return std::abs(p[0] - x) < 1e-6f && std::abs(p[1] - y) < 1e-6f && std::abs(p[2] - z) < 1e-6f;
  };
  CHECK(near(apply(m, 1, 0, 0), 1.0f, 4.0f, 3.0f));
  CHECK(near(apply(m, 0, 1, 0), -2.0f, 2.0f, 3.0f));
  CHECK(near(apply(m, 0, 0, 1), 1.0f, 2.0f, 7.0f));
  CHECK(m.m[3] == 0.0f);
  CHECK(m.m[7] == 0.0f);
  CHECK(m.m[11] == 0.0f);
  CHECK(m.m[15] == 1.0f);
  // multiply applies its right operand first: a translation by (1, 0, 0) after m.
  const Mat4 shift = to_matrix({{}, {1.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}});
  CHECK(near(apply(multiply(shift, m), 1, 0, 0), 2.0f, 4.0f, 3.0f));
  CHECK(near(apply(multiply(m, shift), 0, 0, 0), 1.0f, 4.0f, 3.0f));
  // The identity transform.
  const Mat4 id = to_matrix(Transform{});
  for (int i = 0; i < 16; ++i) CHECK(id.m[i] == (i % 5 == 0 ? 1.0f : 0.0f));
}

TEST_CASE("local_to_object: object-space matrices of a real pose, and bad arguments") {
  const Clip& cmu = clip_of(kBvh0101);
  const uint32_t n = cmu.joint_count();
  const std::span<const Transform> local(&cmu.at(700, 0), n);
  std::vector<Mat4> object(n);
  REQUIRE(local_to_object(local, cmu.skeleton.parents, object) == Status::Ok);
  // The compressor's double-precision qvv composition puts every joint at the same place (no scale here).
  std::vector<Transform> qvv(n);
  animz::offline::local_to_object(cmu.skeleton, local.data(), qvv.data());
  double worst = 0.0;
  for (uint32_t j = 0; j < n; ++j)
    for (int c = 0; c < 3; ++c) {
      const float expect = c == 0 ? qvv[j].translation.x : c == 1 ? qvv[j].translation.y : qvv[j].translation.z;
      worst = std::max(worst, double(std::abs(object[j].m[12 + c] - expect)));
    }
  CHECK(worst < 1e-5);  // metres
  // The root's matrix is its own transform's.
  const Mat4 root = to_matrix(local[0]);
  CHECK(std::memcmp(&object[0], &root, sizeof(Mat4)) == 0);

  std::vector<int32_t> parents = cmu.skeleton.parents;
  std::vector<Mat4> untouched(n, to_matrix(Transform{}));
  parents[3] = 3;
  CHECK(local_to_object(local, parents, untouched) == Status::BadArgument);
  parents[3] = 7;
  CHECK(local_to_object(local, parents, untouched) == Status::BadArgument);
  CHECK(std::memcmp(&untouched[5], &untouched[0], sizeof(Mat4)) == 0);
  CHECK(local_to_object(local, std::span(cmu.skeleton.parents).first(n - 1), object) == Status::BadArgument);
  CHECK(local_to_object(local, cmu.skeleton.parents, std::span(object).first(n - 1)) == Status::BadArgument);
}

TEST_CASE("glm.h: conversions agree with glm's own rotation and matrix types") {
  const Clip& cmu = clip_of(kBvh0101);
  for (uint32_t j = 0; j < cmu.joint_count(); ++j) {
    const Transform& t = cmu.at(300, j);
    const glm::quat q = to_glm(t.rotation);
    CHECK(q.w == t.rotation.w);
    CHECK(q.x == t.rotation.x);
    const glm::vec3 v(0.3f, -1.2f, 2.0f);
    const glm::vec3 by_glm = glm::mat3_cast(q) * (v * to_glm(t.scale)) + to_glm(t.translation);
    const glm::vec4 by_matrix = to_glm_matrix(t) * glm::vec4(v, 1.0f);
    CHECK(glm::length(by_glm - glm::vec3(by_matrix)) < 1e-5f);
    const Quat back = from_glm(q);
    CHECK(std::memcmp(&back, &t.rotation, sizeof(Quat)) == 0);
    const Vec3 tv = from_glm(to_glm(t.translation));
    CHECK(std::memcmp(&tv, &t.translation, sizeof(Vec3)) == 0);
  }
}

TEST_CASE("locate: clamping, NaN and infinities") {
  // 10 frames at 8 Hz: frame times are exact binary fractions; duration 9/8 s.
  auto at = [](double t, Looping l = Looping::Clamp, Rounding r = Rounding::None) { return locate(10, 8.0f, t, l, r); };
  auto is = [](const SamplePoint& p, uint32_t a, uint32_t b, float alpha) {
    return p.frame_a == a && p.frame_b == b && p.alpha == alpha;
  };
  CHECK(is(at(0.0), 0, 0, 0.0f));
  CHECK(is(at(-1.0), 0, 0, 0.0f));
  CHECK(is(at(2.5 / 8), 2, 3, 0.5f));
  CHECK(is(at(2.25 / 8), 2, 3, 0.25f));
  CHECK(is(at(9.0 / 8), 9, 9, 0.0f));  // exactly the duration: the last frame
  CHECK(is(at(8.75 / 8), 8, 9, 0.75f));
  CHECK(is(at(100.0), 9, 9, 0.0f));
  CHECK(is(at(std::numeric_limits<double>::quiet_NaN()), 0, 0, 0.0f));
  CHECK(is(at(std::numeric_limits<double>::infinity()), 9, 9, 0.0f));
  CHECK(is(at(-std::numeric_limits<double>::infinity()), 0, 0, 0.0f));
  CHECK(is(at(std::numeric_limits<double>::max()), 9, 9, 0.0f));
  // Degenerate clips.
  CHECK(is(locate(1, 30.0f, 5.0, Looping::Clamp), 0, 0, 0.0f));
  CHECK(is(locate(1, 30.0f, -5.0, Looping::Clamp), 0, 0, 0.0f));
  CHECK(locate(1, 30.0f, 0.51 / 30, Looping::Wrap).frame_a == 0);
  CHECK(locate(1, 30.0f, 0.51 / 30, Looping::Wrap).frame_b == 0);
  CHECK(is(locate(0, 30.0f, 1.0, Looping::Clamp), 0, 0, 0.0f));
  CHECK(is(locate(10, 0.0f, 1.0, Looping::Clamp), 0, 0, 0.0f));
  CHECK(is(locate(10, std::numeric_limits<float>::quiet_NaN(), 1.0, Looping::Wrap), 0, 0, 0.0f));
}

TEST_CASE("locate: Wrap repeats with period frame_count / sample_rate and blends the last frame into the first") {
  auto at = [](double t, Rounding r = Rounding::None) { return locate(10, 8.0f, t, Looping::Wrap, r); };
  auto is = [](const SamplePoint& p, uint32_t a, uint32_t b, float alpha) {
    return p.frame_a == a && p.frame_b == b && p.alpha == alpha;
  };
  CHECK(is(at(9.5 / 8), 9, 0, 0.5f));       // between the last frame and the first
  CHECK(is(at(9.0 / 8), 9, 9, 0.0f));
  CHECK(is(at(10.0 / 8), 0, 0, 0.0f));      // one period
  CHECK(is(at(12.25 / 8), 2, 3, 0.25f));    // a period and 2.25 frames
  CHECK(is(at(-0.5 / 8), 9, 0, 0.5f));      // before the start: from the end
  CHECK(is(at(-10.0 / 8), 0, 0, 0.0f));
  CHECK(is(at(-1e-300), 0, 0, 0.0f));       // fmod rounding up to the period wraps to 0
  CHECK(is(at(1000.0 * 10 / 8 + 3.5 / 8), 3, 4, 0.5f));
  CHECK(is(at(std::numeric_limits<double>::quiet_NaN()), 0, 0, 0.0f));
  CHECK(is(at(std::numeric_limits<double>::infinity()), 0, 0, 0.0f));
  // Rounding near the end picks the wrapped frame.
  CHECK(is(at(9.75 / 8, Rounding::Ceil), 0, 0, 0.0f));
  CHECK(is(at(9.75 / 8, Rounding::Nearest), 0, 0, 0.0f));
  CHECK(is(at(9.25 / 8, Rounding::Nearest), 9, 9, 0.0f));
  CHECK(is(at(9.75 / 8, Rounding::Floor), 9, 9, 0.0f));
}

namespace {

// locate() as it was written before it was rearranged for speed (2026-12-22): the new one must give the same
// frame_a, frame_b and alpha bits for every input.
SamplePoint locate_before(uint32_t frame_count, float sample_rate, double t, Looping looping, Rounding rounding) {
  SamplePoint p;
  if (frame_count == 0 || !(sample_rate > 0.0f)) return p;
  double frame = std::isnan(t) ? 0.0 : t * double(sample_rate);
  if (looping == Looping::Wrap) {
    const double period = double(frame_count);
    if (!std::isfinite(frame)) frame = 0.0;
    frame = std::fmod(frame, period);
    if (frame < 0.0) frame += period;
    if (frame >= period) frame = 0.0;
    p.frame_a = std::min(uint32_t(frame), frame_count - 1);
    p.frame_b = p.frame_a + 1 == frame_count ? 0 : p.frame_a + 1;
  } else {
    frame = std::clamp(frame, 0.0, double(frame_count - 1));
    p.frame_a = std::min(uint32_t(frame), frame_count - 1);
    p.frame_b = std::min(p.frame_a + 1, frame_count - 1);
  }
  p.alpha = float(frame - double(p.frame_a));
  switch (rounding) {
    case Rounding::None: break;
    case Rounding::Floor: p.alpha = 0.0f; break;
    case Rounding::Ceil: p.alpha = p.alpha > 0.0f ? 1.0f : 0.0f; break;
    case Rounding::Nearest: p.alpha = p.alpha >= 0.5f ? 1.0f : 0.0f; break;
  }
  if (p.alpha == 1.0f) p = {p.frame_b, p.frame_b, 0.0f};
  if (p.alpha == 0.0f) p.frame_b = p.frame_a;
  return p;
}

}  // namespace

TEST_CASE("locate: the same bits as the formula it replaced, for every kind of time") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const double dmax = std::numeric_limits<double>::max(), dmin = std::numeric_limits<double>::denorm_min();
  const std::vector<uint32_t> counts = {0, 1, 2, 3, 10, 16, 17, 33, 1000, 4000000000u};
  const std::vector<float> rates = {30.0f, 8.0f, 24.0f, 29.97f, 120.0f, 1e-3f, 7e6f, 0.0f, -30.0f,
                                    std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
  std::vector<double> times = {0.0, -0.0, nan, -nan, inf, -inf, dmax, -dmax, dmin, -dmin, 1e-300, -1e-300,
                               1e300, -1e300, 4294967296.0, 1e10, -1e10};
  uint64_t state = 0x6c6f63617465ull;  // splitmix64: random times at every scale, both signs
  auto next = [&] {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  for (int i = 0; i < 3000; ++i) {
    const double u = double(next() >> 11) * 0x1.0p-53;
    const int scale = int(next() % 40) - 20;
    times.push_back((next() & 1 ? -1.0 : 1.0) * std::ldexp(u, scale));
  }
  uint64_t compared = 0, differ = 0;
  for (uint32_t count : counts)
    for (float rate : rates) {
      std::vector<double> ts = times;
      // Exact frame times, the doubles either side of them, midpoints, and the ends of one or two periods.
      for (uint32_t f = 0; f <= std::min(count, 40u) + 1 && rate > 0.0f; ++f)
        for (double t : {double(f) / double(rate), (f + 0.5) / double(rate), (f + 0.25) / rate,
                         (double(count) + f) / double(rate), -double(f) / double(rate)}) {
          ts.push_back(t);
          ts.push_back(std::nextafter(t, inf));
          ts.push_back(std::nextafter(t, -inf));
        }
      for (double t : ts)
        for (Looping l : {Looping::Clamp, Looping::Wrap})
          for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
            const SamplePoint a = locate(count, rate, t, l, r), b = locate_before(count, rate, t, l, r);
            ++compared;
            if (a.frame_a != b.frame_a || a.frame_b != b.frame_b || std::memcmp(&a.alpha, &b.alpha, 4) != 0) {
              if (++differ <= 5)
                FAIL_CHECK("count " << count << " rate " << rate << " t " << t << " looping " << int(l)
                                    << " rounding " << int(r) << ": " << a.frame_a << "," << a.frame_b << ","
                                    << a.alpha << " against " << b.frame_a << "," << b.frame_b << "," << b.alpha);
            }
          }
    }
  CHECK(differ == 0);
  CHECK(compared > 500000);
}

TEST_CASE("locate: rounding modes") {
  auto at = [](double frame, Rounding r) { return locate(10, 8.0f, frame / 8, Looping::Clamp, r); };
  auto is = [](const SamplePoint& p, uint32_t a, uint32_t b, float alpha) {
    return p.frame_a == a && p.frame_b == b && p.alpha == alpha;
  };
  CHECK(is(at(2.25, Rounding::Floor), 2, 2, 0.0f));
  CHECK(is(at(2.25, Rounding::Ceil), 3, 3, 0.0f));
  CHECK(is(at(2.25, Rounding::Nearest), 2, 2, 0.0f));
  CHECK(is(at(2.75, Rounding::Nearest), 3, 3, 0.0f));
  CHECK(is(at(2.5, Rounding::Nearest), 3, 3, 0.0f));  // halfway rounds up
  CHECK(is(at(2.75, Rounding::Floor), 2, 2, 0.0f));
  // Exactly on a frame every mode gives that frame.
  for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
    CHECK(is(at(4.0, r), 4, 4, 0.0f));
    CHECK(is(at(9.0, r), 9, 9, 0.0f));
    CHECK(is(at(0.0, r), 0, 0, 0.0f));
  }
  CHECK(is(at(8.5, Rounding::Ceil), 9, 9, 0.0f));
}

TEST_CASE("ClipSampler: times before, at and beyond the clip, NaN, and a short last block") {
  for (uint32_t count : {17u, 40u}) {
    CAPTURE(count);
    Decoded d;
    compress_into(d, short_clip(count));
    const Reference ref(d.view);
    const ClipView& v = d.view;
    const uint32_t last = v.frame_count() - 1;
    REQUIRE(v.block_frames(v.block_count() - 1) == (count == 17 ? 1u : 8u));
    std::vector<Transform> pose(v.joint_count());
    auto sample = [&](double t, Looping l, Rounding r = Rounding::None) {
      REQUIRE(d.sampler.sample(t, l, r, pose) == Status::Ok);
      return pose;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN(), rate = v.sample_rate();
    CHECK(same_bits(sample(-1.0, Looping::Clamp), ref.frame(0)));
    CHECK(same_bits(sample(0.0, Looping::Clamp), ref.frame(0)));
    CHECK(same_bits(sample(last / rate, Looping::Clamp), ref.frame(last)));  // the duration, in double
    {
      // ClipView::duration() is a float: (frame_count - 1) / rate rounded, so t * rate may land a hair before
      // the last frame. The pose is then the last frame's to within float rounding.
      const SamplePoint p = locate(v.frame_count(), v.sample_rate(), double(v.duration()), Looping::Clamp);
      CHECK(p.frame_b == last);
      CHECK((p.frame_a == last || p.alpha > 0.9999f));
      const std::vector<Transform> at_end = sample(double(v.duration()), Looping::Clamp), expect = ref.frame(last);
      for (uint32_t j = 0; j < v.joint_count(); ++j) {
        CHECK(at_end[j].translation.x == doctest::Approx(expect[j].translation.x).epsilon(1e-5).scale(1.0));
        CHECK(at_end[j].rotation.w == doctest::Approx(expect[j].rotation.w).epsilon(1e-5).scale(1.0));
      }
    }
    CHECK(same_bits(sample(v.duration() + 10.0, Looping::Clamp), ref.frame(last)));
    CHECK(same_bits(sample(1e30, Looping::Clamp), ref.frame(last)));
    CHECK(same_bits(sample(nan, Looping::Clamp), ref.frame(0)));
    CHECK(same_bits(sample(nan, Looping::Wrap), ref.frame(0)));
    // Across the short last block's boundary, into the last frame, and (Wrap) from the last frame to frame 0.
    CHECK(same_bits(sample((last - 0.5) / rate, Looping::Clamp), ref.pose({last - 1, last, 0.5f})));
    CHECK(same_bits(sample((last + 0.5) / rate, Looping::Wrap), ref.pose({last, 0, 0.5f})));
    CHECK(same_bits(sample((last + 0.5) / rate, Looping::Clamp), ref.frame(last)));
    CHECK(same_bits(sample(v.frame_count() / rate, Looping::Wrap), ref.frame(0)));
    CHECK(same_bits(sample(-0.5 / rate, Looping::Wrap), ref.pose({last, 0, 0.5f})));
    // The wrapped blend really differs from both ends (the clip moves).
    CHECK_FALSE(same_bits(sample((last + 0.5) / rate, Looping::Wrap), ref.frame(last)));
    // Rounding modes through the sampler.
    CHECK(same_bits(sample(5.25 / rate, Looping::Clamp, Rounding::Floor), ref.frame(5)));
    CHECK(same_bits(sample(5.25 / rate, Looping::Clamp, Rounding::Ceil), ref.frame(6)));
    CHECK(same_bits(sample(5.25 / rate, Looping::Clamp, Rounding::Nearest), ref.frame(5)));
    CHECK(same_bits(sample(5.75 / rate, Looping::Clamp, Rounding::Nearest), ref.frame(6)));
    CHECK(same_bits(sample((last + 0.75) / rate, Looping::Wrap, Rounding::Ceil), ref.frame(0)));
    CHECK(same_bits(sample(15.5 / rate, Looping::Clamp, Rounding::Ceil), ref.frame(16)));
    // Playing backward over block boundaries gives the same poses as forward.
    for (int step = int(2 * last); step >= 0; --step) {
      const double t = step * 0.5 / rate;
      const SamplePoint p = locate(v.frame_count(), v.sample_rate(), t, Looping::Clamp);
      CHECK(same_bits(sample(t, Looping::Clamp), ref.pose(p)));
    }
  }
}

TEST_CASE("ClipSampler: a jump, then a time between two blocks, keeps frame_a's block while loading frame_b's") {
  // The sampler keeps two decoded blocks. Here block 0 and block 2 are held when a time between frame 15
  // (block 0) and frame 16 (block 1) is asked for: loading block 1 must not evict block 0.
  Decoded d;
  compress_into(d, short_clip(40));
  const Reference ref(d.view);
  const double rate = d.view.sample_rate();
  std::vector<Transform> pose(d.view.joint_count());
  REQUIRE(d.sampler.sample(0.0, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  REQUIRE(d.sampler.sample(39.5 / rate, Looping::Wrap, Rounding::None, pose) == Status::Ok);
  CHECK(same_bits(pose, ref.pose({39, 0, 0.5f})));
  REQUIRE(d.sampler.sample(15.5 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  CHECK(same_bits(pose, ref.pose({15, 16, 0.5f})));
  // The same with sample_joint.
  Transform one;
  REQUIRE(d.sampler.sample(39.5 / rate, Looping::Wrap, Rounding::None, pose) == Status::Ok);
  REQUIRE(d.sampler.sample(2.0 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  REQUIRE(d.sampler.sample_joint(31.5 / rate, Looping::Clamp, 0, one) == Status::Ok);
  CHECK(same_bits(one, ref.pose({31, 32, 0.5f})[0]));
}

TEST_CASE("ClipSampler::evict_blocks: the next sample decodes its block again, and the pose is the same") {
  Decoded d;
  compress_into(d, short_clip(40));
  const Reference ref(d.view);
  const ClipView& v = d.view;
  const double rate = v.sample_rate();
  std::vector<Transform> pose(v.joint_count());
  // Every frame time and midpoint, evicting before each: the same bits as the reference.
  for (uint32_t i = 0; i + 1 < 2 * v.frame_count(); ++i) {
    d.sampler.evict_blocks();
    REQUIRE(d.sampler.sample(i * 0.5 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
    CHECK(same_bits(pose, ref.pose(locate(v.frame_count(), v.sample_rate(), i * 0.5 / rate, Looping::Clamp))));
  }
  // Proof of the decode: block 1's bytes changed under a sampler that holds it (checksums off, as they are only
  // checked on a block's first decode anyway). Without eviction the held block plays on; after it, the block
  // is decoded from the changed bytes, which fails or gives another pose.
  std::vector<std::byte> live = d.bytes;
  ClipView lv;
  REQUIRE(ClipView::open(live, lv) == Status::Ok);
  ClipSampler s;
  REQUIRE(s.init(lv, {false, Isa::Auto}) == Status::Ok);
  const double t = 20.25 / rate;
  REQUIRE(s.sample(t, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  const std::vector<Transform> before = pose;
  const BlockRange r = lv.block_range(1);
  for (uint32_t i = r.size / 2; i < r.size; ++i) live[r.offset + i] ^= std::byte{0x5a};
  REQUIRE(s.sample(t, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  CHECK(same_bits(pose, before));
  s.evict_blocks();
  const Status again = s.sample(t, Looping::Clamp, Rounding::None, pose);
  CHECK((again != Status::Ok || !same_bits(pose, before)));
}

TEST_CASE("a moved ClipSampler or Decoder keeps playing: each holds its ClipView by value") {
  // An engine keeps the view and the sampler side by side (docs/runtime.md) and moves them around; a decoder
  // that pointed at the view it was given would then read the old object's memory.
  auto first = std::make_unique<Decoded>();
  compress_into(*first, short_clip(40));
  const Reference ref(first->view);
  const double rate = first->view.sample_rate();
  std::vector<Transform> pose(first->view.joint_count());
  REQUIRE(first->sampler.sample(3.5 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  Decoded moved = std::move(*first);  // the bytes' heap buffer moves along; the old view stays behind
  first->view = ClipView{};           // what a pointer to the old view would read: an empty view,
  first.reset();                      // then freed memory (the ASan build reports any read of it)
  CHECK(moved.sampler.clip().block_count() == moved.view.block_count());
  for (double f : {3.5, 15.5, 20.0, 39.0}) {
    CAPTURE(f);
    const SamplePoint p = locate(moved.view.frame_count(), moved.view.sample_rate(), f / rate, Looping::Clamp);
    REQUIRE(moved.sampler.sample(f / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
    CHECK(same_bits(pose, ref.pose(p)));
    REQUIRE(moved.sampler.seek(f / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
    CHECK(same_bits(pose, ref.pose(p)));
  }
  // A Decoder bound to a view that went away, then moved out of a vector that is emptied.
  std::vector<Decoder> decoders(1);
  {
    ClipView temporary;
    REQUIRE(ClipView::open(moved.bytes, temporary) == Status::Ok);
    REQUIRE(decoders[0].init(temporary, {true, Isa::Scalar}) == Status::Ok);
    temporary = ClipView{};
  }
  Decoder decoder = std::move(decoders[0]);
  decoders.clear();
  BlockBuffer buffer;
  buffer.reserve(moved.view);
  for (uint32_t b = 0; b < moved.view.block_count(); ++b) {
    REQUIRE(decoder.decode_block(b, buffer) == Status::Ok);
    CHECK(same_frames(ref.tracks, buffer, ref.blocks[b], 0, moved.view.block_frames(b)));
  }
}

TEST_CASE("a clip with no animated sub-track decodes and plays its constant pose") {
  // A still clip: every sub-track constant or at the rest pose, so blocks hold no samples.
  Clip still = short_clip(20);
  for (uint32_t f = 1; f < still.frame_count; ++f)
    for (uint32_t j = 0; j < still.joint_count(); ++j) still.at(f, j) = still.at(0, j);
  Decoded d;
  compress_into(d, still);
  REQUIRE(d.view.animated_count() == 0);
  Decoder dec;
  REQUIRE(dec.init(d.view) == Status::Ok);
  BlockBuffer buf;
  buf.reserve(d.view);
  CHECK(buf.tracks() == 0);
  std::vector<uint8_t> none;
  for (uint32_t b = 0; b < d.view.block_count(); ++b) {
    CHECK(dec.decode_block(b, buf) == Status::Ok);
    CHECK(dec.decode_frames(b, d.view.block_bytes(b), 0, 2, buf) == Status::Ok);
    CHECK(inspect::block_rates(dec, b, d.view.block_bytes(b), none) == Status::Ok);  // (once passed memcpy a null pointer)
  }
  std::vector<Transform> pose(d.view.joint_count()), first(d.view.joint_count());
  REQUIRE(d.sampler.sample(0.0, Looping::Clamp, Rounding::None, first) == Status::Ok);
  for (double t : {0.01, 0.1, 1.0, -1.0})
    for (Looping l : {Looping::Clamp, Looping::Wrap}) {
      REQUIRE(d.sampler.sample(t, l, Rounding::None, pose) == Status::Ok);
      CHECK(same_bits(pose, first));
      REQUIRE(d.sampler.seek(t, l, Rounding::None, pose) == Status::Ok);
      CHECK(same_bits(pose, first));
    }
  CHECK(measure(still, d).bound_held);
}

namespace {

// A pose whose every float is a value no sampler writes: what PoseWrite::Stored must leave alone.
constexpr float kUntouched = -12345.5f;
std::vector<Transform> untouched_pose(uint32_t joints) {
  Transform t;
  t.rotation = {kUntouched, kUntouched, kUntouched, kUntouched};
  t.translation = t.scale = {kUntouched, kUntouched, kUntouched};
  return std::vector<Transform>(joints, t);
}

// The bytes of sub-track s of a transform.
std::span<const std::byte> sub_track_bytes(const Transform& t, uint32_t s) {
  if (s == format::kRotation) return std::as_bytes(std::span(&t.rotation.x, 4));
  return std::as_bytes(std::span(s == format::kTranslation ? &t.translation.x : &t.scale.x, 3));
}

// Whether `stored` (PoseWrite::Stored over an untouched pose) holds exactly `all`'s stored sub-tracks and leaves
// the default ones untouched.
bool stored_matches(const ClipView& v, std::span<const Transform> all, std::span<const Transform> stored,
                    uint32_t first_joint = 0, uint32_t joints = ~0u) {
  const Transform u = untouched_pose(1)[0];
  for (uint32_t j = first_joint; j < v.joint_count() && j - first_joint < joints; ++j)
    for (uint32_t s = 0; s < 3; ++s) {
      const auto got = sub_track_bytes(stored[j - first_joint], s);
      const auto want = v.kind(j, s) == format::kDefault ? sub_track_bytes(u, s) : sub_track_bytes(all[j - first_joint], s);
      if (std::memcmp(got.data(), want.data(), got.size()) != 0) return false;
    }
  return true;
}

// A copy of a still clip's file whose block index gives block b a wrong checksum, the metadata checksum resealed.
// A still clip's blocks are empty, so their checksums are equal and stored side by side in the index: found as
// block_count() equal words. False when they are not found.
bool corrupt_block_checksum(std::span<const std::byte> bytes, const ClipView& v, uint32_t b,
                            std::vector<std::byte>& out) {
  const uint32_t c = v.block_range(0).checksum, count = v.block_count();
  std::vector<uint32_t> run(count, c);
  for (size_t at = 0; at + 4 * count <= v.metadata_size(); ++at)
    if (std::memcmp(bytes.data() + at, run.data(), 4 * count) == 0) {
      std::vector<std::byte> damaged(bytes.begin(), bytes.end());
      damaged[at + 4 * b] ^= std::byte{0x10};
      return fuzz::reseal(damaged, out);
    }
  return false;
}

}  // namespace

TEST_CASE("PoseWrite::Stored writes exactly the sub-tracks the clip stores, bit for bit as PoseWrite::All") {
  Clip clip = short_clip(40);
  // Joint 1's rotation held at its first frame, so the clip has constant sub-tracks besides animated and default.
  for (uint32_t f = 1; f < clip.frame_count; ++f) clip.at(f, 1).rotation = clip.at(0, 1).rotation;
  Decoded d;
  compress_into(d, clip);
  const ClipView& v = d.view;
  uint32_t kinds[3] = {};
  for (uint32_t j = 0; j < v.joint_count(); ++j)
    for (uint32_t s = 0; s < 3; ++s) ++kinds[v.kind(j, s)];
  REQUIRE(kinds[format::kDefault] > 0);
  REQUIRE(kinds[format::kConstant] > 0);
  REQUIRE(kinds[format::kAnimated] > 0);
  ClipSampler stored;
  REQUIRE(stored.init(v, {}, {}, PoseWrite::Stored) == Status::Ok);
  CHECK(stored.sampler().pose_write() == PoseWrite::Stored);
  const uint32_t n = v.joint_count();
  std::vector<Transform> all(n), pose = untouched_pose(n);
  const double rate = v.sample_rate();
  for (double f : {0.0, 3.5, 15.5, 16.0, 31.25, 39.0, 45.0})
    for (Looping l : {Looping::Clamp, Looping::Wrap}) {
      CAPTURE(f);
      REQUIRE(d.sampler.sample(f / rate, l, Rounding::None, all) == Status::Ok);
      pose = untouched_pose(n);
      REQUIRE(stored.sample(f / rate, l, Rounding::None, pose) == Status::Ok);
      CHECK(stored_matches(v, all, pose));
      pose = untouched_pose(n);
      REQUIRE(stored.seek(f / rate, l, Rounding::None, pose) == Status::Ok);
      CHECK(stored_matches(v, all, pose));
      for (uint32_t j : {0u, 1u, n - 1}) {
        Transform one = untouched_pose(1)[0];
        REQUIRE(stored.sample_joint(f / rate, l, j, one) == Status::Ok);
        CHECK(stored_matches(v, std::span(&all[j], 1), std::span(&one, 1), j, 1));
        one = untouched_pose(1)[0];
        REQUIRE(stored.seek_joint(f / rate, l, j, one) == Status::Ok);
        CHECK(stored_matches(v, std::span(&all[j], 1), std::span(&one, 1), j, 1));
      }
    }
  // Without a skeleton section and with no rest pose given, PoseWrite::All cannot build the default sub-tracks;
  // Stored does not need them. (The block length of compress_into's, so that both files hold the same blocks.)
  CompressSettings bare = sixteen();
  bare.embed_skeleton = false;
  std::vector<std::byte> bytes = compress(clip, bare);
  ClipView nv;
  REQUIRE(ClipView::open(bytes, nv) == Status::Ok);
  ClipSampler needs_rest, engine_keeps_it;
  CHECK(needs_rest.init(nv) == Status::NoRestPose);
  REQUIRE(engine_keeps_it.init(nv, {}, {}, PoseWrite::Stored) == Status::Ok);
  pose = untouched_pose(n);
  REQUIRE(engine_keeps_it.sample(3.5 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  REQUIRE(d.sampler.sample(3.5 / rate, Looping::Clamp, Rounding::None, all) == Status::Ok);
  CHECK(stored_matches(nv, all, pose));
}

TEST_CASE("a clip with nothing animated: every call writes its still pose without touching a block") {
  Clip still = short_clip(40);  // 3 blocks
  for (uint32_t f = 1; f < still.frame_count; ++f)
    for (uint32_t j = 0; j < still.joint_count(); ++j) still.at(f, j) = still.at(0, j);
  for (uint32_t j = 0; j < still.joint_count(); ++j) still.at(0, j).scale = still.skeleton.rest[j].scale;
  Decoded d;
  compress_into(d, still);
  const ClipView& v = d.view;
  REQUIRE(v.animated_count() == 0);
  REQUIRE(v.block_count() == 3);
  const uint32_t n = v.joint_count();
  const std::span<const Transform> base = d.sampler.sampler().base_pose();
  std::vector<Transform> pose(n);
  CHECK(d.sampler.sampler().sample_still(pose) == Status::Ok);
  CHECK(same_bits(pose, base));
  CHECK(d.sampler.sampler().sample_still(std::span(pose).first(n - 1)) == Status::BadArgument);
  Transform one;
  CHECK(d.sampler.sampler().sample_still_joint(n, one) == Status::BadArgument);
  ClipSampler stored;
  REQUIRE(stored.init(v, {}, {}, PoseWrite::Stored) == Status::Ok);
  for (double t : {0.0, 0.4, 1.0, -3.0, 1e9})
    for (Looping l : {Looping::Clamp, Looping::Wrap}) {
      REQUIRE(d.sampler.sample(t, l, Rounding::None, pose) == Status::Ok);
      CHECK(same_bits(pose, base));
      REQUIRE(d.sampler.seek(t, l, Rounding::None, pose) == Status::Ok);
      CHECK(same_bits(pose, base));
      REQUIRE(d.sampler.sample_joint(t, l, n - 1, one) == Status::Ok);
      CHECK(same_bits(one, base[n - 1]));
      std::vector<Transform> s = untouched_pose(n);
      REQUIRE(stored.sample(t, l, Rounding::None, s) == Status::Ok);
      CHECK(stored_matches(v, base, s));
      s = untouched_pose(n);
      REQUIRE(stored.seek(t, l, Rounding::None, s) == Status::Ok);
      CHECK(stored_matches(v, base, s));
    }
  // A still clip's block whose checksum fails (the index says otherwise, metadata resealed) takes the usual path:
  // the times in that block report the mismatch, the others play, as on any clip.
  std::vector<std::byte> sealed;
  REQUIRE(corrupt_block_checksum(d.bytes, v, 1, sealed));
  ClipView damaged;
  REQUIRE(ClipView::open(sealed, damaged) == Status::Ok);
  ClipSampler checked, unchecked;
  REQUIRE(checked.init(damaged) == Status::Ok);
  REQUIRE(unchecked.init(damaged, {false, Isa::Auto}) == Status::Ok);
  const double rate = v.sample_rate();
  CHECK(checked.sample(20.0 / rate, Looping::Clamp, Rounding::None, pose) == Status::ChecksumMismatch);
  CHECK(checked.seek(20.0 / rate, Looping::Clamp, Rounding::None, pose) == Status::ChecksumMismatch);
  CHECK(checked.sample(2.0 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  CHECK(same_bits(pose, base));
  CHECK(unchecked.sample(20.0 / rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  CHECK(same_bits(pose, base));
}

TEST_CASE("ClipSampler: a 1-frame clip holds its one pose at any time") {
  Decoded d;
  compress_into(d, short_clip(1));
  REQUIRE(d.view.frame_count() == 1);
  CHECK(d.view.duration() == 0.0f);
  const Reference ref(d.view);
  std::vector<Transform> pose(d.view.joint_count());
  for (double t : {-1.0, 0.0, 0.01, 1.0, 1e9, std::numeric_limits<double>::quiet_NaN()})
    for (Looping l : {Looping::Clamp, Looping::Wrap})
      for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
        CAPTURE(t);
        REQUIRE(d.sampler.sample(t, l, r, pose) == Status::Ok);
        CHECK(same_bits(pose, ref.frame(0)));
        REQUIRE(d.sampler.seek(t, l, r, pose) == Status::Ok);
        CHECK(same_bits(pose, ref.frame(0)));
      }
}

TEST_CASE("ClipSampler: sample_joint and seek_joint equal that joint of sample, and seek equals sample") {
  Decoded d;
  compress_into(d, short_clip(40));
  const ClipView& v = d.view;
  std::vector<Transform> pose(v.joint_count()), sought(v.joint_count());
  std::vector<std::string> bad;
  for (int i = -8; i < int(4 * v.frame_count()) + 8; ++i) {
    const double t = i * 0.3 / v.sample_rate();  // frames, thirds and wrapped times
    for (Looping l : {Looping::Clamp, Looping::Wrap}) {
      REQUIRE(d.sampler.sample(t, l, Rounding::None, pose) == Status::Ok);
      for (uint32_t j = 0; j < v.joint_count(); ++j) {
        Transform one, sought_one;
        REQUIRE(d.sampler.sample_joint(t, l, j, one) == Status::Ok);
        REQUIRE(d.sampler.seek_joint(t, l, j, sought_one) == Status::Ok);
        if (!same_bits(one, pose[j])) bad.push_back("sample_joint " + std::to_string(j) + " at " + std::to_string(t));
        if (!same_bits(sought_one, pose[j])) bad.push_back("seek_joint " + std::to_string(j) + " at " + std::to_string(t));
      }
      for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
        REQUIRE(d.sampler.sample(t, l, r, pose) == Status::Ok);
        REQUIRE(d.sampler.seek(t, l, r, sought) == Status::Ok);
        if (!same_bits(pose, sought)) bad.push_back("seek at " + std::to_string(t));
      }
    }
  }
  INFO(bad.size() << " differences, first: " << (bad.empty() ? "" : bad.front()));
  CHECK(bad.empty());
}

TEST_CASE("a corrupted block is detected with checksums on and decodes without error when off") {
  Decoded d;
  compress_into(d, short_clip(40));
  const ClipView& v = d.view;
  const uint32_t b = 1;
  const BlockRange r = v.block_range(b);
  // The block's last byte holds samples (or padding): changing it keeps every size valid.
  std::vector<std::byte> bytes = d.bytes;
  bytes[r.offset + r.size - 1] ^= std::byte{0x5a};
  ClipView damaged;
  REQUIRE(ClipView::open(bytes, damaged) == Status::Ok);
  BlockBuffer buf;
  buf.reserve(damaged);
  Decoder on, off;
  REQUIRE(on.init(damaged) == Status::Ok);
  REQUIRE(off.init(damaged, {false, Isa::Auto}) == Status::Ok);
  CHECK(on.decode_block(b, buf) == Status::ChecksumMismatch);
  CHECK(on.decode_block(b, buf) == Status::ChecksumMismatch);  // still, the second time
  CHECK(on.decode_frames(b, damaged.block_bytes(b), 0, 1, buf) == Status::ChecksumMismatch);
  std::vector<uint8_t> rates(damaged.animated_count());
  CHECK(inspect::block_rates(on, b, damaged.block_bytes(b), rates) == Status::ChecksumMismatch);
  CHECK(on.decode_block(0, buf) == Status::Ok);
  CHECK(off.decode_block(b, buf) == Status::Ok);
  CHECK(off.decode_frames(b, damaged.block_bytes(b), 3, 2, buf) == Status::Ok);
  // Through the sampler: the damaged block's frames fail, the others play.
  ClipSampler s;
  REQUIRE(s.init(damaged) == Status::Ok);
  std::vector<Transform> pose(v.joint_count());
  CHECK(s.sample(20.0 / v.sample_rate(), Looping::Clamp, Rounding::None, pose) == Status::ChecksumMismatch);
  CHECK(s.seek(20.0 / v.sample_rate(), Looping::Clamp, Rounding::None, pose) == Status::ChecksumMismatch);
  CHECK(s.sample(2.0 / v.sample_rate(), Looping::Clamp, Rounding::None, pose) == Status::Ok);
  ClipSampler unchecked;
  REQUIRE(unchecked.init(damaged, {false, Isa::Auto}) == Status::Ok);
  CHECK(unchecked.sample(20.0 / v.sample_rate(), Looping::Clamp, Rounding::None, pose) == Status::Ok);
  // A block is checked the first time a decoder decodes it: one verified before the damage is not re-checked.
  std::vector<std::byte> live = d.bytes;
  ClipView lv;
  REQUIRE(ClipView::open(live, lv) == Status::Ok);
  Decoder once;
  REQUIRE(once.init(lv) == Status::Ok);
  CHECK(once.decode_block(b, buf) == Status::Ok);
  live[r.offset + r.size - 1] ^= std::byte{0x5a};
  CHECK(once.decode_block(b, buf) == Status::Ok);
  Decoder fresh;
  REQUIRE(fresh.init(lv) == Status::Ok);
  CHECK(fresh.decode_block(b, buf) == Status::ChecksumMismatch);
}

TEST_CASE("no allocation in decode or sample after init") {
  Decoded d;
  compress_into(d, frames(clip_of(kBoxing), 0, 100));  // 7 blocks, the last of 4 frames
  const ClipView& v = d.view;
  const uint32_t n = v.joint_count();
  std::vector<Decoder> decoders(supported_isas().size());
  for (size_t i = 0; i < decoders.size(); ++i) REQUIRE(decoders[i].init(v, {true, supported_isas()[i]}) == Status::Ok);
  Decoder unchecked;
  REQUIRE(unchecked.init(v, {false, Isa::Auto}) == Status::Ok);
  ClipSampler kept;  // every block's header kept: its slots are allocated at init, not on first use
  DecoderOptions keep;
  keep.keep_headers = true;
  REQUIRE(kept.init(v, keep) == Status::Ok);
  ClipSampler stored;  // PoseWrite::Stored: the constants' runs are built at init
  REQUIRE(stored.init(v, {}, {}, PoseWrite::Stored) == Status::Ok);
  BlockBuffer a, b;
  a.reserve(v);
  b.reserve(v);
  Sampler sampler;
  REQUIRE(sampler.init(v) == Status::Ok);
  std::vector<Transform> pose(n);
  std::vector<uint8_t> rates(v.animated_count());
  std::vector<int32_t> parents(n);
  for (uint32_t j = 0; j < n; ++j) parents[j] = v.parent(j);
  std::vector<Mat4> matrices(n);
  Transform one;
  uint32_t failures = 0;
  double sink = 0.0;

  const uint64_t before = g_allocations.load();
  for (Decoder& dec : decoders)
    for (uint32_t blk = 0; blk < v.block_count(); ++blk) {
      failures += dec.decode_block(blk, a) != Status::Ok;
      failures += inspect::block_rates(dec, blk, v.block_bytes(blk), rates) != Status::Ok;
      for (uint32_t f = 0; f < v.block_frames(blk); ++f)
        failures += unchecked.decode_frames(blk, v.block_bytes(blk), f, 1, b) != Status::Ok;
      failures += sampler.sample({v.block_first_frame(blk), v.block_first_frame(blk), 0.0f}, a, a, pose) != Status::Ok;
      failures += sampler.sample_joint({v.block_first_frame(blk), v.block_first_frame(blk), 0.0f}, a, a, n - 1, one) !=
                  Status::Ok;
      sink += pose[0].translation.x + one.rotation.w;
    }
  for (int pass = 0; pass < 2; ++pass)
    for (int i = -20; i < int(3 * v.frame_count()) + 20; ++i) {
      const double t = (pass == 0 ? i : -i) * 0.37 / v.sample_rate();
      for (Looping l : {Looping::Clamp, Looping::Wrap})
        for (Rounding r : {Rounding::None, Rounding::Floor, Rounding::Ceil, Rounding::Nearest}) {
          failures += d.sampler.sample(t, l, r, pose) != Status::Ok;
          sink += pose[n / 2].translation.y;
          failures += d.sampler.seek(t, l, r, pose) != Status::Ok;
          sink += pose[n / 2].rotation.x;
          d.sampler.evict_blocks();
          failures += d.sampler.sample(t, l, r, pose) != Status::Ok;
          sink += pose[n / 2].rotation.x;
          failures += kept.seek(t, l, r, pose) != Status::Ok;
          sink += pose[n / 2].rotation.y;
          failures += stored.sample(t, l, r, pose) != Status::Ok;
          failures += stored.seek(t, l, r, pose) != Status::Ok;
          sink += pose[n / 2].rotation.z;
        }
      for (uint32_t j = 0; j < n; ++j) {
        failures += d.sampler.sample_joint(t, Looping::Wrap, j, one) != Status::Ok;
        sink += one.scale.z;
        failures += d.sampler.seek_joint(t, Looping::Wrap, j, one) != Status::Ok;
        sink += one.rotation.w;
      }
      const SamplePoint p = locate(v.frame_count(), v.sample_rate(), t, Looping::Wrap);
      sink += p.alpha;
    }
  failures += v.apply_constants(pose) != Status::Ok;
  failures += local_to_object(pose, parents, matrices) != Status::Ok;
  const uint64_t allocations = g_allocations.load() - before;

  CHECK(failures == 0);
  CHECK(allocations == 0);
  CHECK(std::isfinite(sink));
}

namespace {

void put_at(std::vector<std::byte>& b, size_t at, const void* value, size_t size) {
  std::memcpy(b.data() + at, value, size);
}

// Recomputes the metadata checksum (wherever the version keeps it), so that only the check under test fails.
void reseal(std::vector<std::byte>& b, uint32_t metadata) {
  const uint32_t at = b[4] == std::byte{1} ? uint32_t(format::v1::kMetadataChecksumOffset)
                                           : uint32_t(format::v2::kMetadataChecksumOffset);
  const uint32_t sum = metadata_checksum(b.data(), metadata);
  put_at(b, at, &sum, 4);
}

Status open_bytes(std::span<const std::byte> bytes) {
  ClipView v;
  return ClipView::open(bytes, v);
}

// A version-2 file with `record` (tag, LEB128 length, body) inserted before the end of the records, every
// offset after it moved and the checksum resealed.
std::vector<std::byte> with_record(const std::vector<std::byte>& good, const std::vector<uint8_t>& record) {
  ClipView v;
  REQUIRE(ClipView::open(good, v) == Status::Ok);
  REQUIRE((v.flags() & format::kFlagPageAligned) == 0);
  const inspect::SectionSizes sz = inspect::section_sizes(v);
  const uint32_t at = sz.header + sz.records - 1;  // the end tag
  const uint32_t index = sz.header + sz.records + sz.kinds + sz.constants + sz.clip_ranges;
  const uint32_t delta = uint32_t(record.size());
  std::vector<std::byte> b = good;
  b.insert(b.begin() + at, reinterpret_cast<const std::byte*>(record.data()),
           reinterpret_cast<const std::byte*>(record.data()) + record.size());
  auto bump = [&](size_t where) {
    uint32_t x;
    std::memcpy(&x, b.data() + where, 4);
    x += delta;
    put_at(b, where, &x, 4);
  };
  bump(format::v2::kMetadataSizeOffset);
  bump(format::v2::kFileSizeOffset);
  for (uint32_t i = 0; i + 1 < v.block_count(); ++i) bump(index + delta + i * 4);
  reseal(b, v.metadata_size() + delta);
  return b;
}

}  // namespace

TEST_CASE("ClipView rejects bad input with the right Status") {
  Decoded d;
  compress_into(d, short_clip(40));
  const std::vector<std::byte>& good = d.bytes;
  const uint32_t metadata = d.view.metadata_size();
  REQUIRE(d.view.version() == format::kVersion);
  auto modified = [&](auto edit, bool seal) {
    std::vector<std::byte> b = good;
    edit(b);
    if (seal) reseal(b, metadata);
    return open_bytes(b);
  };
  auto corrupt = [&](uint32_t at, auto value) {
    return modified([&](auto& b) { put_at(b, at, &value, sizeof value); }, true);
  };
  using namespace format::v2;

  CHECK(open_bytes(good) == Status::Ok);
  CHECK(open_bytes({}) == Status::Truncated);
  CHECK(open_bytes(std::span(good).first(3)) == Status::Truncated);
  CHECK(open_bytes(std::span(good).first(10)) == Status::Truncated);
  CHECK(open_bytes(std::span(good).first(kHeaderSize - 1)) == Status::Truncated);
  CHECK(open_bytes(std::span(good).first(metadata - 1)) == Status::Truncated);
  CHECK(open_bytes(std::span(good).first(metadata)) == Status::Ok);  // the metadata alone opens (streaming)
  uint32_t peeked = 0;
  uint64_t peeked_file = 0;
  CHECK(ClipView::peek_sizes(std::span(good).first(format::kPeekBytes), peeked, peeked_file) == Status::Ok);
  CHECK(peeked == metadata);
  CHECK(peeked_file == good.size());
  CHECK(ClipView::peek_sizes(std::span(good).first(kHeaderSize), peeked, peeked_file) == Status::Ok);
  CHECK(ClipView::peek_sizes(std::span(good).first(kHeaderSize - 1), peeked, peeked_file) == Status::Truncated);

  CHECK(modified([](auto& b) { b[0] = std::byte{'X'}; }, true) == Status::BadMagic);
  CHECK(modified([](auto& b) { b[3] = std::byte{'z'}; }, true) == Status::BadMagic);
  std::vector<std::byte> text(100, std::byte{'a'});
  CHECK(open_bytes(text) == Status::BadMagic);
  CHECK(corrupt(kVersionOffset, uint16_t(3)) == Status::UnsupportedVersion);
  CHECK(corrupt(kVersionOffset, uint16_t(0)) == Status::UnsupportedVersion);
  CHECK(corrupt(kTrackTypeOffset, uint8_t(2)) == Status::UnsupportedVersion);  // a track type from the future
  CHECK(corrupt(kTrackTypeOffset, uint8_t(1)) == Status::Corrupt);  // scalar tracks only, yet joints and no record 5

  // Impossible header values, each with a valid checksum.
  CHECK(corrupt(kFlagsOffset, uint16_t(d.view.flags() | (1u << 7))) == Status::Corrupt);
  CHECK(corrupt(kJointCountOffset, uint16_t(0)) == Status::Corrupt);
  CHECK(corrupt(kJointCountOffset, uint16_t(d.view.joint_count() + 1)) == Status::Corrupt);
  CHECK(corrupt(kFrameCountOffset, 0u) == Status::Corrupt);
  CHECK(corrupt(kFrameCountOffset, 60u) == Status::Corrupt);  // 4 blocks: the index holds 3
  CHECK(corrupt(kBlockFramesOffset, uint8_t(0)) == Status::Corrupt);
  CHECK(corrupt(kBlockFramesOffset, uint8_t(format::kMaxBlockFrames + 1)) == Status::Corrupt);
  CHECK(corrupt(kBlockFramesOffset, uint8_t(8)) == Status::Corrupt);  // 5 blocks: the index holds 3
  // A denormal rate (6.6e-39 Hz, found by fuzz_streaming) would give an infinite duration; past 10 kHz is no clip.
  for (float rate : {0.0f, -30.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                     6.6e-39f, 9e-6f, 1.1e4f})
    CHECK(corrupt(kSampleRateOffset, rate) == Status::Corrupt);
  CHECK(corrupt(kSampleRateOffset, float(format::kMinSampleRate)) == Status::Ok);
  CHECK(corrupt(kSampleRateOffset, float(format::kMaxSampleRate)) == Status::Ok);
  CHECK(corrupt(kMetadataSizeOffset, 10u) == Status::Corrupt);
  CHECK(corrupt(kFileSizeOffset, uint32_t(metadata - 1)) == Status::Corrupt);
  CHECK(corrupt(kFileSizeOffset, uint32_t(d.view.block_range(d.view.block_count() - 1).offset - 1)) == Status::Corrupt);
  // Rotation clip range codes past [-1, 1]: the first rotation's first component, min code + extent code > 65535.
  {
    const inspect::SectionSizes sz = inspect::section_sizes(d.view);
    const uint32_t ranges = sz.header + sz.records + sz.kinds + sz.constants;
    REQUIRE(d.view.kind(0, format::kRotation) == format::kAnimated);
    CHECK(corrupt(ranges, uint32_t(0xffff0001u)) == Status::Corrupt);
    CHECK(corrupt(ranges, uint32_t(0x0000ffffu)) == Status::Ok);  // min -1, extent 2: the whole of [-1, 1]
  }
  // Without its flag the skeleton is metadata no section accounts for.
  CHECK(corrupt(kFlagsOffset, uint16_t(d.view.flags() & ~format::kFlagSkeleton)) == Status::Corrupt);
  if (metadata % format::kPageSize != 0)
    CHECK(corrupt(kFlagsOffset, uint16_t(d.view.flags() | format::kFlagPageAligned)) == Status::Corrupt);
  // A plausible value without a matching checksum: the checksum is the guard.
  const float rate60 = 60.0f;
  CHECK(modified([&](auto& b) { put_at(b, kSampleRateOffset, &rate60, 4); }, false) == Status::ChecksumMismatch);
  CHECK(modified([&](auto& b) { put_at(b, kSampleRateOffset, &rate60, 4); }, true) == Status::Ok);
  CHECK(modified([&](auto& b) { b[metadata - 1] ^= std::byte{1}; }, false) == Status::ChecksumMismatch);
  CHECK(modified([&](auto& b) { b[kMetadataChecksumOffset] ^= std::byte{1}; }, false) == Status::ChecksumMismatch);
  // A failed open leaves an empty view.
  std::vector<std::byte> bad = good;
  bad[0] = std::byte{0};
  ClipView v = d.view;
  CHECK(ClipView::open(bad, v) == Status::BadMagic);
  CHECK(v.joint_count() == 0);
  CHECK(v.block_count() == 0);
}

TEST_CASE("version 2 metadata records: known ones read, unknown ones skipped unless required") {
  Clip clip = short_clip(40);
  clip.name = "walk cycle";
  clip.source = "01_01.bvh";
  clip.start_time = 12.5;
  Decoded d;
  compress_into(d, clip);
  const ClipView& v = d.view;
  CHECK(v.clip_name() == "walk cycle");
  CHECK(v.source_name() == "01_01.bvh");
  CHECK(v.start_time() == 12.5);
  CHECK(v.track_type() == format::kTransforms);
  CHECK_FALSE(v.additive());
  CHECK(v.block_frames() == 16);
  const inspect::SectionSizes sz = inspect::section_sizes(v);
  CHECK(sz.header == format::v2::kHeaderSize);
  CHECK(sz.records == (2 + 10) + (2 + 9) + (2 + 8) + (2 + 8) + 1);

  // A later writer's optional record: older readers skip it and read the rest the same.
  const std::vector<std::byte> extra = with_record(d.bytes, {0x21, 3, 'a', 'b', 'c'});
  ClipView e;
  REQUIRE(ClipView::open(extra, e) == Status::Ok);
  CHECK(e.clip_name() == "walk cycle");
  CHECK(inspect::section_sizes(e).records == sz.records + 5);
  ClipSampler a, b;
  REQUIRE(a.init(v) == Status::Ok);
  REQUIRE(b.init(e) == Status::Ok);
  std::vector<Transform> pa(v.joint_count()), pb(v.joint_count());
  for (double t : {0.0, 0.3, 1.1}) {
    REQUIRE(a.sample(t, Looping::Clamp, Rounding::None, pa) == Status::Ok);
    REQUIRE(b.sample(t, Looping::Clamp, Rounding::None, pb) == Status::Ok);
    CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Transform)) == 0);
  }
  // A record it must understand to play the clip: refused as a version it does not read.
  CHECK(open_bytes(with_record(d.bytes, {0xa1, 0})) == Status::UnsupportedVersion);
  // Known records twice, of the wrong size, or running past the metadata.
  CHECK(open_bytes(with_record(d.bytes, {format::v2::kClipName, 1, 'x'})) == Status::Corrupt);
  CHECK(open_bytes(with_record(d.bytes, {0x22, 1, 'x', format::v2::kStartTime, 4, 0, 0, 0, 0})) == Status::Corrupt);
  CHECK(open_bytes(with_record(d.bytes, {0x22, 0xff, 0xff, 0xff, 0xff, 0x0f})) == Status::Corrupt);
  CHECK(open_bytes(with_record(d.bytes, {0x22, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01})) == Status::Corrupt);
  // A start time that is not finite.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<uint8_t> bad_time{0x23, 8};
  bad_time.resize(10);
  std::memcpy(bad_time.data() + 2, &inf, 8);
  bad_time[0] = format::v2::kStartTime;
  clip.start_time = 0.0;  // so that the inserted record is the only one
  Decoded plain;
  compress_into(plain, clip);
  CHECK(plain.view.start_time() == 0.0);
  CHECK(open_bytes(with_record(plain.bytes, bad_time)) == Status::Corrupt);

  // A clip named after its file names itself as a prefix of the source name (record 6): 2 + 1 bytes, not 2 + 5.
  using format::v2::kNamePrefix;
  clip.name = "01_01";
  Decoded named;
  compress_into(named, clip);
  CHECK(named.view.clip_name() == "01_01");
  CHECK(named.view.source_name() == "01_01.bvh");
  CHECK(inspect::section_sizes(named.view).records == (2 + 9) + (2 + 1) + (2 + 8) + 1);
  CHECK(open_bytes(with_record(named.bytes, {format::v2::kClipName, 1, 'x'})) == Status::Corrupt);  // both names
  clip.name.clear();
  Decoded unnamed;
  compress_into(unnamed, clip);
  CHECK(unnamed.view.clip_name().empty());
  ClipView whole;  // a view of bytes that must outlive it (ASan caught a temporary here)
  const std::vector<std::byte> whole_bytes = with_record(unnamed.bytes, {kNamePrefix, 1, 9});
  REQUIRE(ClipView::open(whole_bytes, whole) == Status::Ok);
  CHECK(whole.clip_name() == "01_01.bvh");
  CHECK(open_bytes(with_record(unnamed.bytes, {kNamePrefix, 1, 10})) == Status::Corrupt);     // past the source
  CHECK(open_bytes(with_record(unnamed.bytes, {kNamePrefix, 2, 3, 0})) == Status::Corrupt);   // not its length
  clip.source.clear();
  Decoded anonymous;
  compress_into(anonymous, clip);
  CHECK(open_bytes(with_record(anonymous.bytes, {kNamePrefix, 1, 0})) == Status::Corrupt);    // no source
}

TEST_CASE("additive clips play default sub-tracks as the identity") {
  Clip clip = short_clip(20);
  clip.additive = true;
  // Every sub-track a small offset from the identity, the hips moving: most become default or constant.
  for (uint32_t f = 0; f < clip.frame_count; ++f)
    for (uint32_t j = 0; j < clip.joint_count(); ++j) {
      Transform& t = clip.at(f, j);
      t = Transform{};
      if (j == 0) t.translation = {0.01f * float(f), 0.0f, 0.0f};
    }
  Decoded d;
  compress_into(d, clip);
  REQUIRE(d.view.additive());
  CHECK(d.view.animated_count() >= 1);
  // The skeleton's rest pose is far from the identity; an additive clip ignores it.
  ClipSampler s;
  std::vector<Transform> rest(d.view.joint_count());
  for (Transform& t : rest) t.translation = {5.0f, 5.0f, 5.0f};
  REQUIRE(s.init(d.view, {}, rest) == Status::Ok);
  std::vector<Transform> pose(d.view.joint_count());
  REQUIRE(s.sample(10.5 / clip.sample_rate, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  for (uint32_t j = 1; j < pose.size(); ++j) {
    CHECK(pose[j].translation.x == doctest::Approx(0.0).epsilon(1e-4));
    CHECK(std::fabs(pose[j].rotation.w) == doctest::Approx(1.0).epsilon(1e-4));
  }
  CHECK(pose[0].translation.x == doctest::Approx(0.105).epsilon(1e-3));
}

TEST_CASE("the block length comes from the file, not from a constant") {
  // A one-block clip reads the same whatever block length >= its frame count the header names: its bytes do
  // not depend on it. 32 frames per block then sizes the buffers and masks for 32.
  Decoded d;
  compress_into(d, short_clip(12));
  REQUIRE(d.view.block_count() == 1);
  for (uint8_t length : {uint8_t(12), uint8_t(13), uint8_t(32)}) {
    CAPTURE(int(length));
    std::vector<std::byte> b = d.bytes;
    put_at(b, format::v2::kBlockFramesOffset, &length, 1);
    reseal(b, d.view.metadata_size());
    ClipView v;
    REQUIRE(ClipView::open(b, v) == Status::Ok);
    CHECK(v.block_frames() == length);
    CHECK(v.block_count() == 1);
    BlockBuffer buf;
    buf.reserve(v);
    CHECK(buf.block_frames() == length);
    CHECK(buf.floats().size() == size_t(buf.groups()) * 32 * length);
    ClipSampler a, s;
    REQUIRE(a.init(d.view) == Status::Ok);
    REQUIRE(s.init(v) == Status::Ok);
    std::vector<Transform> pa(v.joint_count()), pb(v.joint_count());
    for (uint32_t step = 0; step < 2 * 12; ++step) {
      const double t = step * 0.5 / v.sample_rate();
      REQUIRE(a.sample(t, Looping::Wrap, Rounding::None, pa) == Status::Ok);
      REQUIRE(s.sample(t, Looping::Wrap, Rounding::None, pb) == Status::Ok);
      CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Transform)) == 0);
      REQUIRE(s.seek(t, Looping::Wrap, Rounding::None, pb) == Status::Ok);
      CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Transform)) == 0);
    }
  }
}

TEST_CASE("version 1 files: the header checks still hold") {
  const std::string path = std::string(ANIMZ_SOURCE_DIR) + "/tests/data/v1/walk_24f_1cm.animz";
  const std::vector<std::byte> good = read_file(path);
  ClipView view;
  REQUIRE(ClipView::open(good, view) == Status::Ok);
  CHECK(view.version() == 1);
  CHECK(view.block_frames() == 16);
  CHECK(view.clip_name().empty());
  CHECK(inspect::section_sizes(view).header == 64);
  const uint32_t metadata = view.metadata_size();
  auto corrupt = [&](uint32_t at, auto value) {
    std::vector<std::byte> b = good;
    put_at(b, at, &value, sizeof value);
    reseal(b, metadata);
    return open_bytes(b);
  };
  using namespace format::v1;
  CHECK(open_bytes(std::span(good).first(kHeaderSize - 1)) == Status::Truncated);
  CHECK(corrupt(kHeaderSizeOffset, uint16_t(63)) == Status::Corrupt);
  CHECK(corrupt(kFlagsOffset, view.flags() | (1u << 7)) == Status::Corrupt);
  CHECK(corrupt(kFlagsOffset, view.flags() | format::kFlagAdditive) == Status::Corrupt);  // not a version-1 flag
  CHECK(corrupt(kJointCountOffset, 0u) == Status::Corrupt);
  CHECK(corrupt(kJointCountOffset, 70000u) == Status::Corrupt);
  CHECK(corrupt(kFrameCountOffset, 0u) == Status::Corrupt);
  CHECK(corrupt(kFrameCountOffset, 40u) == Status::Corrupt);  // 3 blocks, the header says 2
  CHECK(corrupt(kBlockCountOffset, 3u) == Status::Corrupt);
  CHECK(corrupt(kSampleRateOffset, 0.0f) == Status::Corrupt);
  CHECK(corrupt(kAnimatedCountOffset, view.animated_count() + 1) == Status::Corrupt);
  CHECK(corrupt(kConstantCountOffset, view.joint_count() * 3u) == Status::Corrupt);
  CHECK(corrupt(kMetadataSizeOffset, 10u) == Status::Corrupt);
  CHECK(corrupt(kFileSizeOffset, uint64_t(metadata - 1)) == Status::Corrupt);
  CHECK(corrupt(kFileSizeOffset, uint64_t(good.size() + 1)) == Status::Corrupt);
  CHECK(corrupt(kSkeletonOffset, 0u) == Status::Corrupt);
  CHECK(corrupt(kFlagsOffset, view.flags() & ~format::kFlagSkeleton) == Status::Corrupt);
  CHECK(corrupt(kSampleRateOffset, 60.0f) == Status::Ok);
  std::vector<std::byte> unsealed = good;
  unsealed[kMetadataChecksumOffset] ^= std::byte{1};
  CHECK(open_bytes(unsealed) == Status::ChecksumMismatch);
}

TEST_CASE("describe() names every status") {
  std::set<std::string> seen;
  for (Status s : {Status::Ok, Status::Truncated, Status::BadMagic, Status::UnsupportedVersion, Status::Corrupt,
                   Status::ChecksumMismatch, Status::BadArgument, Status::NoRestPose}) {
    const char* text = describe(s);
    REQUIRE(text != nullptr);
    CHECK(std::strlen(text) > 0);
    CHECK(std::string(text) != "unknown status");
    seen.insert(text);
  }
  CHECK(seen.size() == kStatusCount);
}

TEST_CASE("bad arguments to the decoder and samplers") {
  Decoded d;
  compress_into(d, short_clip(40));
  const ClipView& v = d.view;
  REQUIRE(v.animated_count() > 0);
  const uint32_t n = v.joint_count(), last = v.block_count() - 1;
  Decoder dec;
  REQUIRE(dec.init(v) == Status::Ok);
  BlockBuffer buf, empty;
  buf.reserve(v);
  CHECK(buf.tracks() == v.animated_count());
  CHECK(buf.groups() == (v.animated_count() + 7) / 8);
  CHECK(buf.bytes() == BlockBuffer::bytes_for(v));
  CHECK(buf.floats().size() == size_t(buf.groups()) * 32 * v.block_frames());
  CHECK(reinterpret_cast<uintptr_t>(buf.floats().data()) % 64 == 0);
  CHECK(buf.block() == BlockBuffer::kNoBlock);
  CHECK_FALSE(buf.holds(0));

  CHECK(dec.decode_block(v.block_count(), buf) == Status::BadArgument);
  // Another block's bytes: a size mismatch, or (same size) a checksum mismatch.
  CHECK(dec.decode_block(0, v.block_bytes(1), buf) != Status::Ok);
  CHECK(dec.decode_block(0, v.block_bytes(0).first(v.block_bytes(0).size() - 1), buf) == Status::BadArgument);
  CHECK(dec.decode_block(0, empty) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 0, 0, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 0, 17, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 3, 14, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 16, 1, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 15, 2, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(last, v.block_bytes(last), v.block_frames(last), 1, buf) == Status::BadArgument);
  CHECK(dec.decode_frames(0, v.block_bytes(0), 0, 1, empty) == Status::BadArgument);
  CHECK(dec.decode_frames(v.block_count(), v.block_bytes(0), 0, 1, buf) == Status::BadArgument);
  std::vector<uint8_t> rates(v.animated_count());
  CHECK(inspect::block_rates(dec, 0, v.block_bytes(0), std::span(rates).first(rates.size() - 1)) == Status::BadArgument);
  REQUIRE(inspect::block_rates(dec, 0, v.block_bytes(0), rates) == Status::Ok);
  for (uint8_t r : rates) CHECK(r < format::kRateCount);
  if (best_isa() != Isa::Avx2) CHECK(Decoder{}.init(v, {true, Isa::Avx2}) == Status::BadArgument);

  // The view's own range checks.
  CHECK(v.block_frames(v.block_count()) == 0);
  CHECK(v.block_range(v.block_count()).size == 0);
  CHECK(v.block_bytes(v.block_count()).empty());
  std::vector<inspect::AnimatedTrack> tracks(v.animated_count() + 1);
  CHECK(inspect::animated_tracks(v, tracks) == Status::BadArgument);
  tracks.pop_back();
  REQUIRE(inspect::animated_tracks(v, tracks) == Status::Ok);
  for (size_t i = 1; i < tracks.size(); ++i)
    CHECK(tracks[i - 1].joint * 3 + tracks[i - 1].sub_track < tracks[i].joint * 3 + tracks[i].sub_track);
  for (const inspect::AnimatedTrack& t : tracks) CHECK(v.kind(t.joint, t.sub_track) == format::kAnimated);
  std::vector<Transform> pose(n), wrong(n + 1);
  CHECK(v.apply_constants(wrong) == Status::BadArgument);

  // Sampler: buffers that do not hold the frames, and wrong spans, leave the output untouched.
  Sampler s;
  CHECK(s.init(v, std::span(wrong)) == Status::BadArgument);
  REQUIRE(s.init(v) == Status::Ok);
  CHECK(s.base_pose().size() == n);
  REQUIRE(dec.decode_block(0, buf) == Status::Ok);
  Transform marker;
  marker.translation = {123.0f, 0, 0};
  std::fill(pose.begin(), pose.end(), marker);
  CHECK(s.sample({16, 16, 0.0f}, buf, buf, pose) == Status::BadArgument);
  CHECK(s.sample({15, 16, 0.5f}, buf, buf, pose) == Status::BadArgument);
  CHECK(pose[0].translation.x == 123.0f);
  CHECK(s.sample({3, 4, 0.5f}, buf, buf, wrong) == Status::BadArgument);
  CHECK(s.sample({3, 4, 0.5f}, buf, buf, pose) == Status::Ok);
  Transform one;
  CHECK(s.sample_joint({3, 4, 0.5f}, buf, buf, n, one) == Status::BadArgument);
  CHECK(s.sample_joint({20, 20, 0.0f}, buf, buf, 0, one) == Status::BadArgument);
  CHECK(s.sample_joint({3, 4, 0.5f}, buf, buf, n - 1, one) == Status::Ok);
  CHECK(same_bits(one, pose[n - 1]));
  // sample_block: frames outside the block, not neighbours, another clip's decoder, wrong spans and joints.
  std::vector<Transform> direct(n);
  CHECK(s.sample_block(dec, 0, v.block_bytes(0), {3, 4, 0.5f}, direct) == Status::Ok);
  CHECK(same_bits(direct, pose));
  CHECK(s.sample_block_joint(dec, 0, v.block_bytes(0), {3, 4, 0.5f}, n - 1, one) == Status::Ok);
  CHECK(same_bits(one, pose[n - 1]));
  CHECK(s.sample_block(dec, 1, v.block_bytes(1), {3, 4, 0.5f}, direct) == Status::BadArgument);
  CHECK(s.sample_block(dec, 0, v.block_bytes(0), {15, 16, 0.5f}, direct) == Status::BadArgument);
  CHECK(s.sample_block(dec, 0, v.block_bytes(0), {3, 5, 0.5f}, direct) == Status::BadArgument);
  CHECK(s.sample_block(dec, 0, v.block_bytes(0), {4, 3, 0.5f}, direct) == Status::BadArgument);
  CHECK(s.sample_block(dec, v.block_count(), v.block_bytes(0), {3, 4, 0.5f}, direct) == Status::BadArgument);
  CHECK(s.sample_block(dec, 0, v.block_bytes(1), {3, 4, 0.5f}, direct) != Status::Ok);
  CHECK(s.sample_block(dec, 0, v.block_bytes(0), {3, 4, 0.5f}, wrong) == Status::BadArgument);
  CHECK(s.sample_block_joint(dec, 0, v.block_bytes(0), {3, 4, 0.5f}, n, one) == Status::BadArgument);
  Decoder unbound;
  CHECK(s.sample_block(unbound, 0, v.block_bytes(0), {3, 4, 0.5f}, direct) == Status::BadArgument);
  // A buffer with only some frames decoded holds only those.
  REQUIRE(dec.decode_frames(1, v.block_bytes(1), 4, 2, buf) == Status::Ok);
  CHECK(buf.holds(20));
  CHECK(buf.holds(21));
  CHECK_FALSE(buf.holds(19));
  CHECK_FALSE(buf.holds(22));
  CHECK_FALSE(buf.holds(3));
  CHECK(s.sample({20, 21, 0.5f}, buf, buf, pose) == Status::Ok);
  CHECK(s.sample({21, 22, 0.5f}, buf, buf, pose) == Status::BadArgument);
  buf.clear();
  CHECK_FALSE(buf.holds(20));

  // ClipSampler: wrong spans and joints.
  CHECK(d.sampler.sample(0.1, Looping::Clamp, Rounding::None, wrong) == Status::BadArgument);
  CHECK(d.sampler.seek(0.1, Looping::Clamp, Rounding::None, wrong) == Status::BadArgument);
  CHECK(d.sampler.sample_joint(0.1, Looping::Clamp, n, one) == Status::BadArgument);
  CHECK(d.sampler.sample(0.1, Looping::Clamp, Rounding::None, pose) == Status::Ok);
  ClipSampler rest_mismatch;
  CHECK(rest_mismatch.init(v, {}, std::span(wrong)) == Status::BadArgument);
  // A sampler whose init failed, or that was never initialised, fails its calls (it takes Sampler::sample's
  // checked path, not the one for a sampler known to be set up).
  CHECK(rest_mismatch.sample(0.1, Looping::Clamp, Rounding::None, pose) != Status::Ok);
  ClipSampler never;
  CHECK(never.sample(0.1, Looping::Clamp, Rounding::None, pose) != Status::Ok);
}
