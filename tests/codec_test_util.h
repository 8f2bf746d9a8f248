// Helpers shared by the codec tests (compression_test, runtime_test) and the fuzz seed generator: real clips,
// clip surgery (frame ranges, joint subsets, big synthetic skeletons) and decoding through the public API.
#pragma once

#include <animz/compression/compress.h>
#include <animz/compression/error.h>
#include <animz/compression/import.h>
#include <animz/runtime/clip_sampler.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "clip_surgery.h"
#include "test_data.h"

namespace animz::test {

using namespace animz::offline;

// Sanitizer builds run every test too, several times slower: the biggest clips are cut to their first frames.
#if defined(ANIMZ_TEST_SANITIZED) || defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

inline const std::string kBvh0101 = kBvhDir + "/01_01.bvh";
inline const std::string kBvh0103 = kBvhDir + "/01_03.bvh";
inline const std::string kBoxing = kBvhDir + "/Boxing_Toes.bvh";

// Every clip in a file (imported once per process).
inline const std::vector<Clip>& clips_of(const std::string& path) {
  static std::map<std::string, std::vector<Clip>> cache;
  auto it = cache.find(path);
  if (it == cache.end()) {
    require_file(path);
    it = cache.emplace(path, import_file(path).clips).first;
  }
  return it->second;
}

inline const Clip& clip_of(const std::string& path, size_t index = 0) {
  const std::vector<Clip>& clips = clips_of(path);
  REQUIRE(index < clips.size());
  return clips[index];
}

// The ACL clips of ../shared (acl/ and acl-cge/), sorted; empty when ../shared is absent.
inline std::vector<std::string> shared_acl_files() {
  std::vector<std::string> out;
  for (const char* dir : {"/data/acl", "/data/acl-cge"}) {
    const std::filesystem::path p = shared_dir() + dir;
    if (!std::filesystem::is_directory(p)) continue;
    for (const auto& e : std::filesystem::directory_iterator(p))
      if (e.path().string().ends_with(".acl.sjson")) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// At most max_frames frames, in a sanitizer build only.
inline Clip cut_when_sanitized(const Clip& c, uint32_t max_frames) {
  return kSanitized && c.frame_count > max_frames ? frames(c, 0, max_frames) : c;
}

// A big skeleton made of real joints: a new root with `copies` copies of the clip's whole skeleton under it
// (each copy's root offset sideways and its motion shifted in time), then the first `extra` joints once more,
// frame_count frames.
inline Clip replicate(const Clip& c, uint32_t copies, uint32_t extra, uint32_t frame_count) {
  const uint32_t n = c.joint_count();
  REQUIRE(extra <= n);
  REQUIRE(frame_count <= c.frame_count);
  Clip out;
  out.name = c.name + "_x" + std::to_string(copies);
  out.sample_rate = c.sample_rate;
  out.frame_count = frame_count;
  out.skeleton.names.push_back("big_root");
  out.skeleton.parents.push_back(-1);
  out.skeleton.rest.push_back(Transform{});
  struct Source {
    uint32_t joint, copy;
  };
  std::vector<Source> source{{0, 0}};
  for (uint32_t k = 0; k <= copies; ++k) {
    const uint32_t count = k < copies ? n : extra;
    const int32_t base = int32_t(out.skeleton.names.size());
    for (uint32_t j = 0; j < count; ++j) {
      out.skeleton.names.push_back(c.skeleton.names[j] + "_" + std::to_string(k));
      const int32_t p = c.skeleton.parents[j];
      out.skeleton.parents.push_back(p < 0 ? 0 : base + p);
      Transform rest = c.skeleton.rest[j];
      if (p < 0) rest.translation.x += 1.5f * float(k);
      out.skeleton.rest.push_back(rest);
      source.push_back({j, k});
    }
  }
  const uint32_t total = uint32_t(source.size());
  for (uint32_t f = 0; f < frame_count; ++f)
    for (uint32_t i = 0; i < total; ++i) {
      if (i == 0) {
        out.samples.push_back(Transform{});
        continue;
      }
      const Source& s = source[i];
      // Copy k plays the clip from frame 7k on (wrapping), so the copies do not move in lockstep.
      const uint32_t from = (f + 7 * s.copy) % c.frame_count;
      Transform t = c.at(from, s.joint);
      if (c.skeleton.parents[s.joint] < 0) t.translation.x += 1.5f * float(s.copy);
      out.samples.push_back(t);
    }
  out.joint_error.assign(total, JointError{});
  return out;
}

// A decoded compressed clip.
struct Decoded {
  std::vector<std::byte> bytes;
  ClipView view;
  ClipSampler sampler;
};

// Opens bytes (moved in) and initialises a sampler over them; REQUIREs both to succeed.
inline void open_decoded(Decoded& d, const DecoderOptions& options = {}, std::span<const Transform> rest = {}) {
  REQUIRE(ClipView::open(d.bytes, d.view) == Status::Ok);
  REQUIRE(d.sampler.init(d.view, options, rest) == Status::Ok);
}

// The error of a compressed clip against its source, measured with ClipSampler playback at every frame and
// midpoint (independent of CompressStats).
inline ErrorReport measure(const Clip& clip, Decoded& d) {
  std::vector<Transform> pose(clip.joint_count());
  bool ok = true;
  const ErrorReport r = measure_error(
      clip,
      [&](double t, Transform* out) {
        ok &= d.sampler.sample(t, Looping::Clamp, Rounding::None, std::span<Transform>(out, clip.joint_count())) ==
              Status::Ok;
      },
      true);
  CHECK(ok);
  return r;
}

inline std::string mm(double metres) { return std::to_string(metres * 1000.0) + " mm"; }

}  // namespace animz::test
