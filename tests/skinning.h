// An independent skinning for tests: linear blend skinning of vertices the test describes itself (their own
// influence lists and inverse binds), with the runtime's float matrices, against a compressed file's decoding.
#pragma once

#include <animz/compression/clip.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/matrix.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace animz::test {

struct Skin {
  std::vector<Vec3> positions;
  std::vector<std::vector<std::pair<int32_t, double>>> influences;  // per vertex: (skeleton joint, weight)
  std::vector<Mat4> inverse_bind;                                   // per skeleton joint
};

// Largest displacement of the skin's vertices between the clip and the file's decoding, over every frame and
// midpoint; independent of SkinnedMesh, the importer and the metric.

inline double max_displacement(const offline::Clip& clip, const Skin& skin, const std::vector<std::byte>& bytes) {
  ClipView view;
  REQUIRE(ClipView::open(bytes, view) == Status::Ok);
  ClipSampler sampler;
  REQUIRE(sampler.init(view, {}, clip.skeleton.rest) == Status::Ok);
  const size_t n = clip.joint_count();
  std::vector<Transform> raw(n), lossy(n);
  std::vector<Mat4> a(n), b(n);
  auto apply = [](const Mat4& m, const double* p, double* out) {
    for (int r = 0; r < 4; ++r) out[r] = m.m[r] * p[0] + m.m[4 + r] * p[1] + m.m[8 + r] * p[2] + m.m[12 + r] * p[3];
  };
  double worst = 0.0;
  for (uint32_t step = 0; step + 1 < 2 * clip.frame_count; ++step) {
    const double t = step * 0.5 / clip.sample_rate;
    offline::sample_local(clip, t, offline::Wrap::Clamp, raw.data());
    REQUIRE(sampler.sample(t, Looping::Clamp, Rounding::None, lossy) == Status::Ok);
    REQUIRE(local_to_object(raw, clip.skeleton.parents, a) == Status::Ok);
    REQUIRE(local_to_object(lossy, clip.skeleton.parents, b) == Status::Ok);
    for (size_t v = 0; v < skin.positions.size(); ++v) {
      const double p[4] = {skin.positions[v].x, skin.positions[v].y, skin.positions[v].z, 1};
      double d[3] = {0, 0, 0};
      for (const auto& [j, w] : skin.influences[v]) {
        double bind[4], x[4], y[4];
        apply(skin.inverse_bind[size_t(j)], p, bind);
        apply(a[size_t(j)], bind, x);
        apply(b[size_t(j)], bind, y);
        for (int r = 0; r < 3; ++r) d[r] += w * (x[r] - y[r]);
      }
      worst = std::max(worst, std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    }
  }
  return worst;
}

}  // namespace animz::test
