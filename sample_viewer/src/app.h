// animz-view: the viewer's state and the actions the panel and the command line share (select a clip,
// compress it, frame the camera). The window and the headless renderer each drive one App.
#pragma once

#include "camera.h"
#include "options.h"
#include "renderer.h"
#include "session.h"

#include <animz/compression/compress.h>

#include <memory>
#include <string>

namespace animz::view {

using namespace animz::offline;

struct App {
  Options options;
  Session session;
  Playback playback;
  DrawSettings draw;
  OrbitCamera camera;
  FrameState frame;
  bool compress_on_select = false;  // compress every clip in-process when it is selected
  float threshold_mm = 0.1f;        // the bound for in-process compression
  CompressStats compress_stats;     // of the current clip's in-process compression
  bool compressed_here = false;     // the current lossy source came from compress_current()
  std::string status;               // the last message or error, for the panel
  double render_ms = 0.0;           // the last frame's draw time, CPU side, GPU finished
  // The frame's size in pixels; the 3D view is the part right of `inset` (the panel's right edge, when the
  // panel is docked on the left), so the character is framed where the panel does not cover it.
  int width = 1, height = 1, inset = 0;
  bool auto_frame = true;           // reframe on resize and clip change, until the user moves the camera
  float panel_right = 0.0f;         // where draw_panel() last put the panel's right edge; 0 when hidden

  App(Options o, Scene scene);

  // Selects a clip (rewinds, makes its lossy source when compressing in-process, reframes the camera).
  void select_clip(size_t index);
  // Compresses the current clip at threshold_mm and makes it the lossy source. Errors go to status.
  void compress_current();
  // A lossy source over the .animz bytes for the current clip: decoded directly, or streamed with --stream
  // (from path when given, else from memory; headless waits for blocks so that frames are deterministic).
  std::unique_ptr<PoseSource> lossy_source(std::vector<std::byte> bytes, const std::string& path, std::string label);
  // Makes clip `additive` of the source an additive layer relative to base_spec (CLIP[@TIME] of the source;
  // empty: the additive clip at 0), compressed at threshold_mm with its error bounded over that base, at
  // weight. `additive` may instead be an additive .animz made from a clip of the source (its lossy layer; the
  // base must then be given). Throws UsageError for an unknown clip or a bad time, Error when the skeletons
  // differ or the file is not an additive clip of the source.
  void make_layer(const std::string& additive, const std::string& base_spec, float weight);
  void frame_camera();
  // Sets the frame size and inset; reframes when they change and auto_frame is on.
  void set_viewport(int width, int height, int inset);
  // Projection (with the inset's lens shift) times view.
  glm::mat4 view_projection() const;
  // The index --clip names (a name or a number); throws UsageError.
  size_t clip_from_option(const std::string& name_or_index) const;
  // Evaluates the frame at the playback time.
  void evaluate() { session.evaluate(playback.time, frame); }
};

// Loads the source, applies the options (clip, --compressed, --compress) and prints the importer's notes to
// stderr. Throws animz::offline::Error or UsageError.
std::unique_ptr<App> make_app(const Options& options, int width, int height);

}  // namespace animz::view
