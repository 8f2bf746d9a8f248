// Golden poses: what the runtime decodes from a committed clip file, as one FNV-1a 64 digest of the pose's
// float bits per sample time, so that any later change to the reader or decoder that alters a single bit of
// a released format's decoding fails a test. Shared by tests/golden/make_golden_poses.cpp (which wrote the
// committed tests/data/v*/*.poses) and tests/golden_test.cpp (which checks them), so the two sample the same
// times the same way.
#pragma once

#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace animz::golden {

// A sample time: frame f at t = f / rate and the midpoint after it, clamped, then the wrapped midpoint from
// the last frame back to the first.
struct Time {
  double t;
  Looping looping;
};

inline std::vector<Time> times(const ClipView& v) {
  std::vector<Time> out;
  const uint32_t steps = v.frame_count() > 1 ? 2 * v.frame_count() - 1 : 1;
  for (uint32_t s = 0; s < steps; ++s) out.push_back({s * 0.5 / v.sample_rate(), Looping::Clamp});
  out.push_back({(v.frame_count() - 0.5) / v.sample_rate(), Looping::Wrap});
  return out;
}

inline uint64_t digest_floats(const float* f, size_t n, uint64_t h = 0xcbf29ce484222325ull) {
  for (size_t i = 0; i < n; ++i) {
    unsigned char b[4];
    std::memcpy(b, f + i, 4);
    for (unsigned char c : b) h = (h ^ c) * 0x100000001b3ull;
  }
  return h;
}

inline uint64_t digest(const std::vector<Transform>& pose) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const Transform& t : pose) {
    const float f[10] = {t.rotation.x,    t.rotation.y,    t.rotation.z, t.rotation.w, t.translation.x,
                         t.translation.y, t.translation.z, t.scale.x,    t.scale.y,    t.scale.z};
    h = digest_floats(f, 10, h);
  }
  return h;
}

// The rest pose a golden clip without a skeleton section is played with: identity transforms.
inline std::vector<Transform> rest_for(const ClipView& v) {
  return v.has_skeleton() ? std::vector<Transform>{} : std::vector<Transform>(v.joint_count());
}

// One line per sample time: "<index> <digest as 16 hex digits>", from ClipSampler::sample (seek = false) or
// ClipSampler::seek; a clip with no joints (scalar tracks only) has "-" for the pose. A clip with scalar tracks
// (record 7) adds " <digest of ScalarTracks::sample's values>". Empty on any failure status.
inline std::vector<std::string> lines(const ClipView& v, Isa isa, bool seek) {
  ClipSampler s;
  const std::vector<Transform> rest = rest_for(v);
  const bool joints = v.joint_count() > 0;
  if (joints && s.init(v, {true, isa}, rest) != Status::Ok) return {};
  ScalarTracks scalars;
  if (scalars.init(v) != Status::Ok) return {};
  std::vector<Transform> pose(v.joint_count());
  std::vector<float> values(scalars.value_count());
  std::vector<std::string> out;
  const std::vector<Time> ts = times(v);
  for (size_t i = 0; i < ts.size(); ++i) {
    char buf[80];
    int n = std::snprintf(buf, sizeof buf, "%zu ", i);
    if (joints) {
      const Status st = seek ? s.seek(ts[i].t, ts[i].looping, Rounding::None, pose)
                             : s.sample(ts[i].t, ts[i].looping, Rounding::None, pose);
      if (st != Status::Ok) return {};
      n += std::snprintf(buf + n, sizeof buf - size_t(n), "%016llx", static_cast<unsigned long long>(digest(pose)));
    } else {
      n += std::snprintf(buf + n, sizeof buf - size_t(n), "-");
    }
    if (scalars.track_count() > 0) {
      if (scalars.sample(ts[i].t, ts[i].looping, Rounding::None, values) != Status::Ok) return {};
      std::snprintf(buf + n, sizeof buf - size_t(n), " %016llx",
                    static_cast<unsigned long long>(digest_floats(values.data(), values.size())));
    }
    out.push_back(buf);
  }
  return out;
}

}  // namespace animz::golden
