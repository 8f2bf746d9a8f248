// animz_bench_tracks: additive clips on real characters (docs/additive.md). For each (clip, base): the bytes of the
// additive clip against the same clip compressed plainly, the error applied over the base, and the runtime's
// cost: ClipSampler::sample forward (every frame, block decodes included) of the plain and the additive file,
// and AdditiveJob::run over the pose, ns per pose and per joint. Warm cache, median of timed samples
// (bench_common.h measure). Asserts nothing; not part of ctest. Pin it to one core: taskset -c 1.
//
// Scalar tracks: ScalarTracks::sample at every frame and midpoint in order, ns per sample and per track, for
// AnimatedMorphCube and for 64 generated 1-component curves (sines of different rates, 300 frames, precision
// 0.001); and ClipSampler::sample of the knight's Walk with and without 64 such tracks beside it (the pose's ns
// must not change).
//
// Usage: animz_bench_tracks [--budget-ms N]
#include "bench_common.h"

#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/import.h>
#include <animz/runtime/additive.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/scalar_tracks.h>

#include <cmath>

using namespace animz;
using namespace animz::offline;
using namespace animz::bench;

namespace {

volatile float g_sink = 0.0f;

const Clip& pick(const std::vector<Clip>& clips, const std::string& name) {
  for (const Clip& c : clips)
    if (c.name == name) return c;
  std::fprintf(stderr, "error: no clip %s\n", name.c_str());
  std::exit(1);
}

// ns per pose of ClipSampler::sample at every frame time, in order.
double forward_ns(const std::vector<std::byte>& bytes, double budget_ns) {
  ClipView view;
  ClipSampler sampler;
  if (ClipView::open(bytes, view) != Status::Ok || sampler.init(view) != Status::Ok) std::exit(1);
  std::vector<Transform> pose(view.joint_count());
  const uint32_t frames = view.frame_count();
  return measure([&] {
    for (uint32_t f = 0; f < frames; ++f) {
      (void)sampler.sample(f / double(view.sample_rate()), Looping::Clamp, Rounding::None, pose);
      g_sink = g_sink + pose[0].rotation.x;
    }
  }, [] {}, frames, budget_ns).median_ns;
}

void run(const char* label, const Clip& clip, const std::vector<Transform>& base, double budget_ns) {
  const Clip additive = make_additive(clip, base, label);
  CompressSettings s;
  s.additive_base = base;
  CompressStats st;
  const std::vector<std::byte> add_bytes = compress(additive, s, &st);
  const std::vector<std::byte> plain = compress(clip);
  const double plain_ns = forward_ns(plain, budget_ns), add_ns = forward_ns(add_bytes, budget_ns);
  const uint32_t n = clip.joint_count();
  std::vector<Transform> out(n), delta(additive.samples.begin(), additive.samples.begin() + n);
  const Timing job = measure([&] {
    (void)AdditiveJob{base, delta, 0.5f, out}.run();
    g_sink = g_sink + out[n - 1].rotation.y;
  }, [] {}, 1.0, budget_ns);
  std::printf("| %s | %u | %u | %zu | %zu | %.3f | %.4f | %.1f | %.1f | %.1f | %.2f |\n", label, n, clip.frame_count,
              plain.size(), add_bytes.size(), double(add_bytes.size()) / double(plain.size()), st.max_error * 1000.0,
              plain_ns, add_ns, job.median_ns, job.median_ns / n);
}

// ns per ScalarTracks::sample over every frame and midpoint, in order.
double scalar_ns(const std::vector<std::byte>& bytes, double budget_ns, uint32_t& tracks_out) {
  ClipView view;
  ScalarTracks tracks;
  if (ClipView::open(bytes, view) != Status::Ok || tracks.init(view) != Status::Ok) std::exit(1);
  tracks_out = tracks.track_count();
  std::vector<float> out(tracks.value_count());
  const uint32_t steps = 2 * view.frame_count() - 1;
  return measure([&] {
    for (uint32_t s = 0; s < steps; ++s) {
      (void)tracks.sample(s * 0.5 / view.sample_rate(), Looping::Clamp, Rounding::None, out);
      g_sink = g_sink + out[0];
    }
  }, [] {}, steps, budget_ns).median_ns;
}

std::vector<ScalarTrack> curves(uint32_t count, uint32_t frames) {
  std::vector<ScalarTrack> out(count);
  for (uint32_t i = 0; i < count; ++i) {
    out[i].name = "curve" + std::to_string(i);
    for (uint32_t f = 0; f < frames; ++f) out[i].values.push_back(0.5f + 0.5f * float(std::sin(0.05 * (i + 1) * f)));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  double budget_ms = 300;
  animz::cli::Parser p("animz_bench_tracks", "[options]", "Additive clips: bytes, error over the base, runtime cost.");
  p.number("--budget-ms", "N", "a whole number", "time spent per figure (default 300)", &budget_ms, animz::cli::Positive);
  if (auto code = p.parse(argc, argv)) return *code;
  print_machine("animz_bench_tracks");
  const std::string cge = "/usr/share/doc/castle-game-engine-doc/examples/animations/play_animation/data/gltf_knight/knight.gltf";
  const std::string bvh = "/usr/share/assimp/models/BVH/";
  const std::vector<Clip> knight = import_file(cge).clips;
  const Clip cmu = import_file(bvh + "01_03.bvh").clips.at(0);
  std::printf("\n| additive clip | joints | frames | plain bytes | additive bytes | additive / plain | max error over base (mm) |"
              " plain sample (ns/pose) | additive sample (ns/pose) | AdditiveJob (ns/pose) | AdditiveJob (ns/joint) |\n"
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  const double budget = budget_ms * 1e6;
  for (const char* name : {"Attack", "Damaged", "Die", "Walk"}) {
    const std::string label = std::string("knight ") + name + " over Idle@0";
    run(label.c_str(), pick(knight, name), base_pose(pick(knight, "Idle"), 0.0, "Idle"), budget);
  }
  run("CMU 01_03 over its frame 0", cmu, base_pose(cmu, 0.0, "01_03"), budget);

  std::printf("\n| scalar clip | tracks | frames | raw bytes | bytes | ScalarTracks::sample (ns) | ns per track |\n"
              "|---|---:|---:|---:|---:|---:|---:|\n");
  Clip cube = import_file("/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf").clips.at(0);
  Clip gen;
  gen.name = "curves";
  gen.frame_count = 300;
  gen.sample_rate = 30.0f;
  gen.scalars = curves(64, gen.frame_count);
  for (const Clip* c : {&cube, &gen}) {
    const std::vector<std::byte> bytes = compress(*c);
    uint32_t n = 0;
    const double ns = scalar_ns(bytes, budget, n);
    std::printf("| %s | %u | %u | %llu | %zu | %.1f | %.2f |\n", c == &cube ? "AnimatedMorphCube (0.001)" : "64 sines (0.001)", n,
                c->frame_count, static_cast<unsigned long long>(c->raw_bytes()), bytes.size(), ns, ns / n);
  }
  Clip walk = pick(knight, "Walk");
  const std::vector<std::byte> plain = compress(walk);
  walk.scalars = curves(64, walk.frame_count);
  const std::vector<std::byte> with = compress(walk);
  std::printf("\nknight Walk, ClipSampler::sample forward: %.1f ns/pose without scalar tracks (%zu bytes), %.1f ns/pose "
              "with 64 beside it (%zu bytes)\n", forward_ns(plain, budget), plain.size(), forward_ns(with, budget), with.size());
  return 0;
}
