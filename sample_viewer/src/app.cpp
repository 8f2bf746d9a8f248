#include "app.h"

#include "naming.h"

#include "compressed_source.h"

#include <animz/compression/file_io.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

namespace animz::view {

using namespace animz::offline;

App::App(Options o, Scene scene) : options(std::move(o)), session(std::move(scene)) {}

void App::frame_camera() {
  camera.yaw = options.yaw_deg ? *options.yaw_deg * std::numbers::pi_v<float> / 180.0f : 0.52f;
  camera.pitch = options.pitch_deg ? *options.pitch_deg * std::numbers::pi_v<float> / 180.0f : 0.25f;
  camera.frame(session.points(), float(std::max(width - inset, 1)) / float(std::max(height, 1)));
  auto_frame = true;
}

void App::set_viewport(int w, int h, int left) {
  if (w == width && h == height && left == inset) return;
  width = w, height = h, inset = left;
  if (auto_frame) frame_camera();
}

glm::mat4 App::view_projection() const { return view_projection_for(camera, width, height, inset); }

void App::select_clip(size_t index) {
  session.select_clip(index);
  playback.time = 0.0;
  compressed_here = false;
  if (compress_on_select && !session.lossy()) compress_current();
  frame_camera();
}

void App::compress_current() {
  try {
    const float threshold = threshold_mm * 0.001f;
    std::vector<std::byte> bytes = compress_bytes(session.clip(), threshold, session.skinned_mesh(), &compress_stats);
    session.set_lossy(session.clip_index(), lossy_source(std::move(bytes), "", compressed_label(threshold)));
    compressed_here = true;
    status.clear();
  } catch (const std::exception& e) {
    status = std::string("compression failed: ") + e.what();
    std::cerr << "animz-view: " << status << "\n";
  }
}

std::unique_ptr<PoseSource> App::lossy_source(std::vector<std::byte> bytes, const std::string& path, std::string label) {
  if (options.stream) return stream_source(std::move(bytes), path, session.clip(), std::move(label), options.headless);
  return decode_source(std::move(bytes), session.clip(), std::move(label));
}

size_t App::clip_from_option(const std::string& name) const {
  const auto& clips = session.scene().clips;
  for (size_t c = 0; c < clips.size(); ++c)
    if (clips[c].name == name) return c;
  size_t index = 0;
  const auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), index);
  if (ec == std::errc() && p == name.data() + name.size() && index < clips.size()) return index;
  // A glob (the CLI's rule, tools/naming.h): the first clip it matches.
  for (size_t c = 0; c < clips.size(); ++c)
    if (animz::cli::clip_selected(clips[c].name, {name})) return c;
  std::string names;
  for (const Clip& c : clips) names += (names.empty() ? "" : ", ") + c.name;
  throw UsageError("--clip: no clip '" + name + "' (the file has " + names + ")");
}

std::unique_ptr<App> make_app(const Options& options, int width, int height) {
  auto app = std::make_unique<App>(options, load_scene(options.source));
  app->width = std::max(width, 1), app->height = std::max(height, 1);
  for (const std::string& note : app->session.scene().notes) std::cerr << "animz-view: " << note << "\n";
  const auto& clips = app->session.scene().clips;

  size_t clip = options.clip.empty() ? 0 : app->clip_from_option(options.clip);
  std::vector<std::byte> compressed;
  if (!options.compressed.empty()) {
    compressed = read_animz_file(options.compressed);
    if (options.clip.empty()) {
      const int match = find_matching_clip(compressed, clips);
      if (match < 0) throw Error(options.compressed + ": fits no clip of " + options.source + " (joint or frame count)");
      clip = size_t(match);
    }
  }
  app->threshold_mm = options.threshold_mm;
  app->compress_on_select = options.compress;
  app->draw.heat_threshold = options.heat_mm * 0.001f;
  app->draw.floor = options.floor;
  app->session.select_clip(clip);
  if (!compressed.empty())
    app->session.set_lossy(clip, app->lossy_source(std::move(compressed), options.compressed,
                                                   std::filesystem::path(options.compressed).filename().string()));
  app->select_clip(clip);
  if (options.compress && !app->session.lossy()) throw Error("clip '" + clips[clip].name + "': " + app->status);

  const bool lossy = app->session.lossy() != nullptr;
  app->draw.show = options.show.value_or(lossy ? Show::Both : Show::Raw);
  app->draw.overlay = options.overlay.value_or(lossy);
  app->draw.bones = options.bones.value_or(false);
  return app;
}

}  // namespace animz::view
