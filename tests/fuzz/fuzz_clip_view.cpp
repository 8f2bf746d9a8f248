// libFuzzer target over the runtime's whole read path: ClipView::open, Decoder::decode_block (every block, every
// instruction set, checksums on and off), Decoder::decode_frames, and ClipSampler sample / seek / sample_joint.
// Build with -DANIMZ_FUZZ=ON and clang; see docs/fuzzing.md.
#include <cstdio>
#include <cstdlib>

#include "fuzz_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const animz::fuzz::Outcome out = animz::fuzz::run({reinterpret_cast<const std::byte*>(data), size});
  if (out.violation) {
    std::fprintf(stderr, "animz fuzz: broken promise: %s\n", out.violation);
    std::abort();
  }
  return 0;
}
