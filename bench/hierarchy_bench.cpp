// animz_bench_hierarchy: compression time and peak memory for synthetic hierarchies of any shape, the cost that
// grows with depth (issue 12.2). One case per run, so the process's peak resident size is that case's:
//
//   animz_bench_hierarchy --shape chain|fan --joints N [--frames F] [--threads T]
//
// Every joint is 1 cm from its parent and turns a little, differently, at every frame, so every track is animated.
// Prints shape, joints, frames, depth-sum, seconds, peak RSS (MB), bytes (or the error when the clip is refused).
// Asserts nothing; not part of ctest.

#include <animz/compression/compress.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli.h"

using namespace animz;
using namespace animz::offline;

int main(int argc, char** argv) {
  std::string shape = "chain";
  uint32_t joints = 1000, frames = 2, threads = 1;
  animz::cli::Parser p("animz_bench_hierarchy", "--shape chain|fan --joints N [--frames F] [--threads T]",
                       "Compresses one synthetic hierarchy and prints its time and peak resident size.");
  p.choice("--shape", "chain|fan", "a chain (each joint the child of the last) or a fan (all children of joint 0)",
           {"chain", "fan"}, &shape);
  p.number("--joints", "N", "a whole number", "joints (default 1000)", &joints, animz::cli::Positive);
  p.number("--frames", "F", "a whole number", "frames (default 2)", &frames, animz::cli::Positive);
  p.number("--threads", "T", "a whole number", "compression threads (default 1)", &threads, animz::cli::Positive);
  if (auto code = p.parse(argc, argv)) return *code;
  Clip clip;
  clip.name = shape + "_" + std::to_string(joints);
  clip.frame_count = frames;
  for (uint32_t j = 0; j < joints; ++j) {
    clip.skeleton.names.push_back("j" + std::to_string(j));
    clip.skeleton.parents.push_back(j == 0 ? -1 : shape == "chain" ? int32_t(j - 1) : 0);
    clip.skeleton.rest.push_back({{0, 0, 0, 1}, {j == 0 ? 0.0f : 0.01f, 0, 0}, {1, 1, 1}});
  }
  clip.joint_error = default_joint_error(clip.skeleton);
  clip.samples.resize(size_t(frames) * joints);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t j = 0; j < joints; ++j) {
      const float angle = 0.01f * float(f) * float(1 + j % 7), s = std::sin(angle * 0.5f), c = std::cos(angle * 0.5f);
      clip.at(f, j) = {{0, 0, s, c}, clip.skeleton.rest[j].translation, {1, 1, 1}};
    }
  uint64_t depth_sum = 0;
  {
    std::vector<uint32_t> depth(joints, 1);
    for (uint32_t j = 0; j < joints; ++j) {
      if (clip.skeleton.parents[j] >= 0) depth[j] = depth[size_t(clip.skeleton.parents[j])] + 1;
      depth_sum += depth[j];
    }
  }
  CompressSettings settings;
  settings.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  std::string result;
  try {
    result = std::to_string(compress(clip, settings).size()) + " bytes";
  } catch (const std::exception& e) {
    result = std::string("refused: ") + e.what();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  std::printf("%s joints %u frames %u depth-sum %llu: %.3f s, peak %.1f MB, %s\n", shape.c_str(), joints, frames,
              static_cast<unsigned long long>(depth_sum), seconds, double(u.ru_maxrss) / 1024.0, result.c_str());
  return 0;
}
