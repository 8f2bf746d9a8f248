// animz-view: the command line.
#pragma once

#include "renderer.h"

#include <optional>
#include <stdexcept>
#include <string>

namespace animz::view {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  std::string source;            // glTF, BVH or ACL sjson
  std::string compressed;        // --compressed FILE: the lossy clip, an .animz made from the source
  bool compress = false;         // --compress, or implied by --threshold: compress in-process
  bool stream = false;           // --stream: play the lossy clip through animz::streaming
  float threshold_mm = 0.1f;     // --threshold MM: the compression bound for every joint
  float heat_mm = 0.1f;          // --heat MM: green at or below, red at 10x
  std::string clip;              // --clip NAME|INDEX
  std::string additive;          // --additive CLIP: a clip of SOURCE made additive and applied over --clip
  std::string additive_base;     // --additive-base CLIP[@TIME]: the pose it is made relative to (default CLIP@0)
  float additive_weight = 1.0f;  // --additive-weight W, 0 to 1
  bool headless = false;         // --headless: OSMesa, no display
  int frame_begin = 0;           // --frames A:B renders frames [A, B) of the clip; --frames N is 0:N
  int frame_end = -1;            // -1: to the end (headless) or forever (window)
  int frame_step = 1;            // --frames A:B:STEP
  int width = 0, height = 0;     // --size WxH; 0 picks 256x192 headless, 1280x720 in a window
  std::string out_dir = ".";     // --out DIR: headless PNGs and frames.json
  std::string screenshot;        // --screenshot FILE: window, after the last frame
  std::optional<Show> show;      // --show raw|compressed|both
  std::optional<bool> overlay;   // --overlay / --no-overlay
  std::optional<bool> bones;     // --bones / --no-bones
  bool floor = true;             // --no-floor
  bool ui = false;               // --ui: draw the panel into headless frames too
  std::optional<float> yaw_deg, pitch_deg;  // --view YAW,PITCH (degrees)
  int samples = 4;               // --msaa N
};

// Fills o from the command line (the CLI's parser, tools/cli.h). Returns nullopt to go on, or the exit code to
// return now: 0 after printing the help, 2 after printing a usage error.
std::optional<int> parse_options(int argc, char** argv, Options& o);
std::string usage();

}  // namespace animz::view
