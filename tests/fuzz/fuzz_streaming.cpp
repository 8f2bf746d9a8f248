// libFuzzer target over animz::streaming: each input is played from memory, a memory-mapped file and pread, by
// players in both directions with seeks, every Ok pose compared with ClipSampler (fuzz_streaming_harness.h).
// Build with -DANIMZ_FUZZ=ON and clang; see docs/fuzzing.md.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include "fuzz_streaming_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The file sources read this file; in /dev/shm when there is one (no disk writes per input).
  static const std::string scratch = std::string(access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                     "/animz_fuzz_streaming." + std::to_string(getpid()) + ".animz";
  const animz::fuzz::StreamOutcome out =
      animz::fuzz::run_streaming({reinterpret_cast<const std::byte*>(data), size}, scratch);
  if (out.violation) {
    std::fprintf(stderr, "animz fuzz_streaming: broken promise: %s\n", out.violation);
    std::abort();
  }
  return 0;
}
