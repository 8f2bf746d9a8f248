// Writes the golden poses of a clip file (golden_poses.h) to stdout:
//   animz_golden_poses FILE.animz > FILE.poses
// Run once, with the runtime of the version that wrote FILE, when a golden clip is added (tests/data/README.md).
#include <cstdio>
#include <fstream>
#include <iterator>

#include "golden_poses.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: animz_golden_poses FILE.animz\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(c.size());
  std::memcpy(bytes.data(), c.data(), c.size());
  animz::ClipView v;
  if (const animz::Status s = animz::ClipView::open(bytes, v); s != animz::Status::Ok) {
    std::fprintf(stderr, "%s: %s\n", argv[1], animz::describe(s));
    return 1;
  }
  const std::vector<std::string> lines = animz::golden::lines(v, animz::Isa::Scalar, false);
  if (lines.empty()) {
    std::fprintf(stderr, "%s: does not decode\n", argv[1]);
    return 1;
  }
  for (const std::string& l : lines) std::printf("%s\n", l.c_str());
  return 0;
}
