// animz-view: the two ways to run the viewer. Both build one App and one Renderer; only the context differs.
#pragma once

#include "options.h"

namespace animz::view {

// OSMesa offscreen: renders options' frames into PNGs plus frames.json under options.out_dir. Returns the exit
// code; throws on load or GL errors.
int run_headless(const Options& options);

// A GLFW window with the panel. With --frames N it runs N frames (fixed 1/60 s steps), saves --screenshot and
// exits, for smoke tests under xvfb-run.
int run_window(const Options& options);

}  // namespace animz::view
