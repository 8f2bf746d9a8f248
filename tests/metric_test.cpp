// The error metric (metric.h): its point sets, the mesh bound against an independent skinning, and the cost of
// deep hierarchies.
#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/compression/import.h>
#include <animz/compression/metric.h>
#include <animz/runtime/clip_sampler.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_data.h"

using namespace animz;

namespace {

// N joints 1 cm apart, each turning a little at every frame: a chain (each the child of the last) or a fan.
Clip hierarchy_clip(uint32_t joints, uint32_t frames, bool chain) {
  Clip clip;
  clip.name = chain ? "chain" : "fan";
  clip.frame_count = frames;
  for (uint32_t j = 0; j < joints; ++j) {
    clip.skeleton.names.push_back("j" + std::to_string(j));
    clip.skeleton.parents.push_back(j == 0 ? -1 : chain ? int32_t(j - 1) : 0);
    clip.skeleton.rest.push_back({{0, 0, 0, 1}, {j == 0 ? 0.0f : 0.01f, 0, 0}, {1, 1, 1}});
  }
  clip.joint_error = default_joint_error(clip.skeleton);
  clip.samples.resize(size_t(frames) * joints);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t j = 0; j < joints; ++j) {
      const float a = 0.01f * float(f) * float(1 + j % 7);
      clip.at(f, j) = {{0, 0, std::sin(a * 0.5f), std::cos(a * 0.5f)}, clip.skeleton.rest[j].translation, {1, 1, 1}};
    }
  return clip;
}

ErrorReport decode_and_measure(const Clip& clip, const std::vector<std::byte>& bytes, const Metric& metric,
                               const SkinnedMesh* mesh = nullptr) {
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view, {}, clip.skeleton.rest) == Status::Ok);
  std::vector<Transform> pose(clip.joint_count());
  return measure_error(
      clip, metric,
      [&](double t, Transform* out) {
        REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, pose) == Status::Ok);
        std::copy(pose.begin(), pose.end(), out);
      },
      true, mesh);
}

}  // namespace

TEST_CASE("hierarchy: a chain past the depth limit is refused at once, one within it compresses within its bound") {
  // 65,535 joints in a chain: the sum of depths is 2.1e9, far past kMaxDepthSum.
  const Clip deep = hierarchy_clip(65535, 2, true);
  try {
    (void)compress(deep);
    FAIL("a 65,535-joint chain was not refused");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("too deep") != std::string::npos);
  }
  // A 300-joint chain (a tail, a rope) compresses, and its bound holds on the decoded file.
  const Clip rope = hierarchy_clip(300, 20, true);
  CompressStats stats;
  const std::vector<std::byte> bytes = compress(rope, {}, &stats);
  const ErrorReport r = decode_and_measure(rope, bytes, Metric(rope.skeleton, rope.joint_error));
  CHECK(r.bound_held);
  CHECK(r.max == doctest::Approx(stats.max_error).epsilon(1e-9));
}

TEST_CASE("hierarchy: a wide fan compresses within its bound") {
  const Clip fan = hierarchy_clip(4000, 3, false);
  const std::vector<std::byte> bytes = compress(fan);
  CHECK(decode_and_measure(fan, bytes, Metric(fan.skeleton, fan.joint_error)).bound_held);
}
