// Scalar tracks end to end (docs/scalar_tracks.md): glTF morph weights (AnimatedMorphCube, Debian
// assimp-testmodels) within their precision at every frame and midpoint; 1 to 4 components beside a real
// skeleton without changing its poses; default and constant stripping; bad tracks and corrupt records refused.
#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/compression/export.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <unistd.h>
#include <limits>
#include <string>
#include <vector>

#include "codec_test_util.h"

using namespace animz;
using namespace animz::offline;
using namespace animz::test;

namespace {

const std::string kMorphCube =
    "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";

// A scalar track's raw value at t (linear between frames, clamped), as playback interpolates.
float raw_at(const Clip& clip, const ScalarTrack& t, double time, uint32_t c) {
  const double f = std::clamp(time * clip.sample_rate, 0.0, double(clip.frame_count - 1));
  const uint32_t a = uint32_t(f), b = std::min(a + 1, clip.frame_count - 1);
  const float alpha = float(f - a), va = t.values[size_t(a) * t.components + c], vb = t.values[size_t(b) * t.components + c];
  return va + (vb - va) * alpha;
}

// Largest error over every frame and midpoint of each track, as a share of its precision (<= 1 holds it).
double worst_share(const Clip& clip, const std::vector<std::byte>& bytes, ClipView& view, ScalarTracks& tracks) {
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  REQUIRE(tracks.init(view) == Status::Ok);
  REQUIRE(tracks.track_count() == clip.scalars.size());
  std::vector<float> out(tracks.value_count());
  double worst = 0;
  for (uint32_t step = 0; step < 2 * clip.frame_count - 1; ++step) {
    const double t = step * 0.5 / clip.sample_rate;
    REQUIRE(tracks.sample(t, Looping::Clamp, Rounding::None, out) == Status::Ok);
    for (uint32_t i = 0; i < tracks.track_count(); ++i) {
      const ScalarTrack& s = clip.scalars[i];
      CHECK(tracks.track(i).name == s.name);
      CHECK(tracks.track(i).components == s.components);
      for (uint32_t c = 0; c < s.components; ++c)
        worst = std::max(worst, std::fabs(double(out[tracks.track(i).first + c]) - raw_at(clip, s, t, c)) / s.precision);
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("AnimatedMorphCube: morph weights only (no joint), within the precision at every frame and midpoint") {
  require_file(kMorphCube);
  const Import imported = import_file(kMorphCube);
  REQUIRE(imported.clips.size() == 1);
  const Clip& clip = imported.clips[0];
  CHECK(clip.joint_count() == 0);
  REQUIRE(clip.scalars.size() == 2);  // the mesh has two morph targets and no extras.targetNames
  CHECK(clip.scalars[0].name == "AnimatedMorphCube/0");
  CHECK(clip.scalars[1].name == "AnimatedMorphCube/1");
  float hi = 0;
  for (float v : clip.scalars[1].values) hi = std::max(hi, v);
  CHECK(hi > 0.5f);  // it moves: the weights go up to 1
  for (float precision : {0.01f, 0.001f, 0.0001f}) {
    CAPTURE(precision);
    Clip c = clip;
    for (ScalarTrack& t : c.scalars) t.precision = precision;
    const std::vector<std::byte> bytes = compress(c);
    ClipView view;
    ScalarTracks tracks;
    const double share = worst_share(c, bytes, view, tracks);
    MESSAGE("AnimatedMorphCube at precision " << precision << ": " << bytes.size() << " bytes (raw "
                                              << c.raw_bytes() << "), worst " << share * precision);
    CHECK(share <= 1.0);
    CHECK(view.track_type() == format::kScalarsOnly);
    CHECK(view.joint_count() == 0);
  }
}

TEST_CASE("scalar tracks of 1 to 4 components beside the knight's Walk: within precision, poses unchanged") {
  const Clip& walk = clips_of(kKnight).at(4);
  REQUIRE(walk.name == "Walk");
  Clip clip = walk;
  const float precisions[4] = {0.001f, 0.01f, 0.0001f, 0.05f};
  for (uint32_t n = 1; n <= 4; ++n) {
    ScalarTrack t;
    t.name = "curve" + std::to_string(n);
    t.components = n;
    t.precision = precisions[n - 1];
    for (uint32_t f = 0; f < clip.frame_count; ++f)
      for (uint32_t c = 0; c < n; ++c) t.values.push_back(float(std::sin(0.2 * f + c) * (c + 1) * 10.0 + c));
    clip.scalars.push_back(t);
  }
  ScalarTrack zero{"zero", 2, 0.001f, std::vector<float>(size_t(clip.frame_count) * 2, 0.0004f)};
  ScalarTrack constant{"constant", 3, 0.001f, {}};
  for (uint32_t f = 0; f < clip.frame_count; ++f) constant.values.insert(constant.values.end(), {1.5f, -2.0f, 1e3f});
  clip.scalars.push_back(zero);
  clip.scalars.push_back(constant);

  const std::vector<std::byte> bytes = compress(clip), plain = compress(walk);
  ClipView view;
  ScalarTracks tracks;
  CHECK(worst_share(clip, bytes, view, tracks) <= 1.0);
  CHECK(tracks.track(4).kind == format::kDefault);
  CHECK(tracks.track(5).kind == format::kConstant);
  for (uint32_t i = 0; i < 4; ++i) CHECK(tracks.track(i).kind == format::kAnimated);
  MESSAGE("knight Walk + 6 scalar tracks: " << bytes.size() << " bytes, " << plain.size() << " without them");
  // The transforms decode to the same bits as the clip without scalar tracks.
  ClipView plain_view;
  REQUIRE(ClipView::open(plain, plain_view) == Status::Ok);
  ClipSampler a, b;
  REQUIRE(a.init(view) == Status::Ok);
  REQUIRE(b.init(plain_view) == Status::Ok);
  std::vector<Transform> pa(walk.joint_count()), pb(walk.joint_count());
  for (double t = 0; t < walk.duration(); t += 0.013) {
    REQUIRE(a.sample(t, Looping::Clamp, Rounding::None, pa) == Status::Ok);
    REQUIRE(b.sample(t, Looping::Clamp, Rounding::None, pb) == Status::Ok);
    CHECK(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Transform)) == 0);
  }
  // A clip without scalar tracks has none.
  ScalarTracks none;
  CHECK(none.init(plain_view) == Status::Ok);
  CHECK(none.track_count() == 0);
  std::vector<float> empty;
  CHECK(none.sample(0.1, Looping::Clamp, Rounding::None, empty) == Status::Ok);
  std::vector<float> wrong(3);
  CHECK(tracks.sample(0.1, Looping::Clamp, Rounding::None, wrong) == Status::BadArgument);
}

TEST_CASE("bad scalar tracks are refused by name; a corrupt scalar record is Corrupt") {
  Clip clip = clips_of(kKnight).at(3);
  ScalarTrack t{"w", 1, 0.001f, std::vector<float>(clip.frame_count, 0.5f)};
  auto refused = [&](ScalarTrack bad, const char* message) {
    Clip c = clip;
    c.scalars.push_back(bad);
    CHECK_THROWS_WITH_AS(compress(c), doctest::Contains(message), Error);
  };
  ScalarTrack bad = t;
  bad.components = 5;
  refused(bad, "scalar track 'w': 5 components (1 to 4)");
  bad = t;
  bad.components = 0;
  refused(bad, "0 components");
  bad = t;
  bad.values[3] = std::numeric_limits<float>::quiet_NaN();
  refused(bad, "scalar track 'w', frame 3: NaN or infinite value");
  bad = t;
  bad.precision = 0.0f;
  refused(bad, "precision must be positive");
  bad = t;
  bad.values.pop_back();
  refused(bad, "values, expected frames x components");

  // Tamper the components byte of the first track (after u16 count, u16 name length, name) and fix the checksum.
  Clip c = clip;
  t.values[2] = 0.9f;
  c.scalars.push_back(t);
  std::vector<std::byte> bytes = compress(c);
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  const size_t at = size_t(view.scalar_record().data() - bytes.data()) + 2 + 2 + 1;
  for (uint8_t v : {uint8_t(0), uint8_t(5)}) {
    std::vector<std::byte> x = bytes;
    x[at] = std::byte(v);
    std::memset(x.data() + format::v2::kMetadataChecksumOffset, 0, 4);
    const uint32_t sum = metadata_checksum(x.data(), view.metadata_size());
    std::memcpy(x.data() + format::v2::kMetadataChecksumOffset, &sum, 4);
    ClipView tampered;
    REQUIRE(ClipView::open(x, tampered) == Status::Ok);  // an optional record: the transforms still open
    ScalarTracks s;
    CHECK(s.init(tampered) == Status::Corrupt);
  }
}

TEST_CASE("to_gltf: 1-component scalar tracks beside a skeleton are morph weights that import back; others are left out") {
  const Clip& walk = clips_of(kKnight).at(4);
  Clip clip = walk;
  const std::string joint = clip.skeleton.names.at(3);
  auto curve = [&](std::string name, uint32_t components, double phase) {
    ScalarTrack t{std::move(name), components, 0.001f, {}};
    for (uint32_t f = 0; f < clip.frame_count; ++f)
      for (uint32_t c = 0; c < components; ++c) t.values.push_back(float(0.5 + 0.5 * std::sin(0.3 * f + phase + c)));
    return t;
  };
  clip.scalars = {curve("Face/smile", 1, 0.0), curve("Face/blink", 1, 1.0), curve("ik", 3, 2.0),
                  curve("hip_weight", 1, 3.0), curve(joint + "/jaw", 1, 4.0)};
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("animz_scalar_gltf_" + std::to_string(::getpid()) + ".glb")).string();
  write_file_atomic(path, to_gltf(clip, true));
  const Import back = import_file(path);
  std::filesystem::remove(path);
  REQUIRE(back.clips.size() == 1);
  const Clip& b = back.clips[0];
  CHECK(b.skeleton.names == clip.skeleton.names);  // the joints as before, a weights channel beside them
  CHECK(b.frame_count == clip.frame_count);
  // Grouped by the name before '/': Face's two targets, the joint's own (its node holds the mesh), and a track
  // without a node in a node "scalars". The 3-component track has no glTF form.
  std::vector<std::string> names;
  for (const ScalarTrack& t : b.scalars) names.push_back(t.name);
  CHECK(names == std::vector<std::string>{"Face/smile", "Face/blink", "scalars/hip_weight", joint + "/jaw"});
  for (const ScalarTrack& t : b.scalars) {
    const std::string want = t.name.rfind("scalars/", 0) == 0 ? t.name.substr(8) : t.name;
    const auto it = std::find_if(clip.scalars.begin(), clip.scalars.end(), [&](const ScalarTrack& x) { return x.name == want; });
    REQUIRE(it != clip.scalars.end());
    CHECK(t.values == it->values);  // keyed at every frame: the same floats back
  }
}
