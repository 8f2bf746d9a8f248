// animz-view: a skinned-mesh viewer comparing a compressed clip with its source, in a window or headless.
#include "frontends.h"

#include <malloc.h>

#include <exception>
#include <iostream>

// Sanitized builds (ANIMZ_SANITIZE): the GL drivers, LLVM and fontconfig keep allocations for the life of the
// process, which LeakSanitizer would report as the viewer's leaks and turn into a failing exit status.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }

int main(int argc, char** argv) {
  // llvmpipe allocates and frees large buffers every frame; letting glibc return them to the system makes it
  // spend most of a frame in page faults (about 100 ms instead of 30 ms at 256x192).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  using namespace animz::view;
  try {
    Options options;
    if (const auto code = parse_options(argc, argv, options)) return *code;
    return options.headless ? run_headless(options) : run_window(options);
  } catch (const UsageError& e) {
    std::cerr << "animz-view: " << e.what() << "\n(see 'animz-view --help')\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "animz-view: " << e.what() << "\n";
    return 1;
  }
}
