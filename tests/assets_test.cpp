// The committed assets are exactly what the project's generators make, and the importers read them.
#include <animz/compression/import.h>

#include <fstream>
#include <sstream>

#include "procedural.h"
#include "test_data.h"

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kAssetsDir = std::string(ANIMZ_SOURCE_DIR) + "/assets";

}  // namespace

TEST_CASE("every committed asset equals its regeneration") {
  for (const animz::assets::Asset& asset : animz::assets::all()) {
    CAPTURE(asset.file);
    const std::string path = kAssetsDir + "/" + asset.file;
    animz::test::require_file(path);
    const std::string committed = read_all(path);
    const std::string made = asset.make();
    INFO("regenerate with: animz_make_assets (then commit " << path << ")");
    CHECK(committed.size() == made.size());
    CHECK(committed == made);
  }
}

TEST_CASE("procedural_walk.bvh is small and deterministic") {
  const std::string a = animz::assets::procedural_walk_bvh();
  CHECK(a == animz::assets::procedural_walk_bvh());
  CHECK(a.size() < 100 * 1024);
}

TEST_CASE("procedural_walk.bvh imports as a 20-joint, 61-frame, 30 Hz walk") {
  animz::offline::ImportOptions options;
  options.bvh_unit = 0.01f;  // the asset is in centimetres
  const animz::offline::Import imported = animz::offline::import_bvh(kAssetsDir + "/procedural_walk.bvh", options);
  REQUIRE(imported.clips.size() == 1);
  const animz::offline::Clip& clip = imported.clips[0];
  animz::offline::validate(clip, "procedural_walk.bvh");
  CHECK(clip.joint_count() == animz::assets::kWalkJoints);
  CHECK(clip.frame_count == animz::assets::kWalkFrames);
  CHECK(clip.sample_rate == doctest::Approx(animz::assets::kWalkSampleRate).epsilon(1e-4));
  CHECK(clip.duration() == doctest::Approx(2.0).epsilon(1e-4));
  CHECK(clip.skeleton.names[0] == "Hips");
  CHECK(clip.skeleton.find("LeftToeBase") >= 0);
  // The root walks forward (+Z) at 1.2 m/s for 2 s.
  const animz::Vec3 start = clip.at(0, 0).translation, end = clip.at(clip.frame_count - 1, 0).translation;
  CHECK(end.z - start.z == doctest::Approx(2.4).epsilon(0.05));
}
