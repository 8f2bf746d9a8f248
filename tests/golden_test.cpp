// Released formats keep decoding bit for bit: every committed golden clip (tests/data/v*/, made by that
// version's writer) opens and its poses, through playback and seeks on every instruction set, have the
// digests that version's runtime wrote (tests/data/README.md).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "golden/golden_poses.h"
#include "test_data.h"

namespace {

std::vector<std::byte> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  const std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(c.size());
  std::memcpy(out.data(), c.data(), c.size());
  return out;
}

std::vector<std::string> read_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

std::vector<animz::Isa> isas() {
  std::vector<animz::Isa> out{animz::Isa::Scalar};
  const animz::Isa best = animz::best_isa();
  if (best != animz::Isa::Scalar) out.push_back(animz::Isa::Sse2);
  if (best == animz::Isa::Avx2) out.push_back(animz::Isa::Avx2);
  return out;
}

// Checks every golden clip of one version folder; returns how many there were.
size_t check_version(const std::string& folder, uint16_t version) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(folder))
    if (e.path().extension() == ".animz") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    CAPTURE(f.string());
    const std::vector<std::byte> bytes = read_bytes(f);
    REQUIRE(bytes.size() > 6);
    CHECK(uint16_t(uint16_t(bytes[4]) | uint16_t(bytes[5]) << 8) == version);
    animz::ClipView v;
    REQUIRE(animz::ClipView::open(bytes, v) == animz::Status::Ok);
    CHECK(v.version() == version);
    std::filesystem::path poses = f;
    poses.replace_extension(".poses");
    const std::vector<std::string> expected = read_lines(poses);
    REQUIRE(expected.size() == animz::golden::times(v).size());
    for (animz::Isa isa : isas())
      for (bool seek : {false, true}) {
        CAPTURE(animz::isa_name(isa));
        CAPTURE(seek);
        CHECK(animz::golden::lines(v, isa, seek) == expected);
      }
  }
  return files.size();
}

}  // namespace

TEST_CASE("version 1 golden clips decode to the poses version 1 decoded") {
  CHECK(check_version(std::string(ANIMZ_SOURCE_DIR) + "/tests/data/v1", 1) == 6);
}

TEST_CASE("version 2 golden clips decode to the poses version 2 decoded") {
  CHECK(check_version(std::string(ANIMZ_SOURCE_DIR) + "/tests/data/v2", 2) == 11);
}

// Found by fuzzing (tests/regressions/ubsan-sampler-null-memcpy-scalar-tracks-only.animz): ClipSampler copied an
// empty base pose with memcpy's null pointers. The sanitizer build's regression_test catches the UB; this checks
// that such a clip plays as a pose of no joints on every instruction set.
TEST_CASE("a clip of scalar tracks only plays through ClipSampler as a pose of no joints") {
  const std::vector<std::byte> bytes = read_bytes(std::string(ANIMZ_SOURCE_DIR) + "/tests/data/v2/scalars_only_24f.animz");
  animz::ClipView v;
  REQUIRE(animz::ClipView::open(bytes, v) == animz::Status::Ok);
  REQUIRE(v.joint_count() == 0);
  for (animz::Isa isa : isas()) {
    animz::ClipSampler s;
    REQUIRE(s.init(v, {true, isa}) == animz::Status::Ok);
    std::vector<animz::Transform> none;
    for (double t : {0.0, 0.4, 10.0}) {
      CHECK(s.sample(t, animz::Looping::Wrap, animz::Rounding::None, none) == animz::Status::Ok);
      CHECK(s.seek(t, animz::Looping::Clamp, animz::Rounding::None, none) == animz::Status::Ok);
    }
    std::vector<animz::Transform> one(1);
    CHECK(s.sample(0.0, animz::Looping::Wrap, animz::Rounding::None, one) == animz::Status::BadArgument);
  }
}
