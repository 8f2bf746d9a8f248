#include "app.h"

#include "naming.h"

#include "compressed_source.h"
#include "json.h"

#include <animz/compression/additive.h>
#include <animz/runtime/clip_view.h>

#include <animz/compression/file_io.h>

#include <charconv>
#include <cstdlib>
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

void App::make_layer(const std::string& additive_name, const std::string& base_spec, float weight) {
  const auto& clips = session.scene().clips;
  // FILE.animz: an additive file made by `animz compress --additive-base` from a clip of the source (its name is
  // in the file). It does not record its base, so the base must be named.
  std::vector<std::byte> file;
  size_t additive = 0;
  if (additive_name.ends_with(".animz") && std::filesystem::exists(additive_name)) {
    file = read_animz_file(additive_name);
    ClipView view;
    if (const Status s = ClipView::open(file, view); s != Status::Ok)
      throw Error(additive_name + ": " + std::string(describe(s)));
    if (!view.additive())
      throw Error(additive_name + ": not an additive clip (make one with animz compress --additive-base)");
    if (base_spec.empty())
      throw UsageError("--additive " + additive_name + ": the file does not record its base; name it with --additive-base CLIP[@TIME]");
    try {
      additive = clip_from_option(std::string(view.clip_name()));
    } catch (const UsageError&) {
      throw Error(additive_name + ": made from clip '" + std::string(view.clip_name()) + "', which " + options.source +
                  " does not have");
    }
  } else {
    additive = clip_from_option(additive_name);
  }
  // CLIP[@TIME], as the CLI's --additive-base FILE[:CLIP[@TIME]] within the source.
  std::string base_name = base_spec.empty() ? clips[additive].name : base_spec;
  double time = 0.0;
  if (const size_t at = base_name.rfind('@'); at != std::string::npos) {
    const std::string t = base_name.substr(at + 1);
    char* end = nullptr;
    time = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(time))
      throw UsageError("--additive-base " + base_spec + ": '" + t + "' after '@' is not a time in seconds");
    base_name.resize(at);
  }
  const Clip& base = clips[clip_from_option(base_name)];
  if (time < 0.0 || time > double(base.duration()) + 0.5 / double(base.sample_rate))
    throw UsageError("--additive-base " + base_spec + ": " + std::to_string(time) + " s is outside clip '" + base.name +
                     "' (0 to " + std::to_string(base.duration()) + " s)");
  const std::string spec = base.name + "@" + json_number(time);
  check_same_skeleton(clips[additive].skeleton, base.skeleton, "additive base " + spec);

  auto layer = std::make_unique<AdditiveLayer>();
  layer->clip_name = clips[additive].name;
  layer->base_spec = spec;
  layer->base = base_pose(base, time, spec);
  layer->clip = make_additive(clips[additive], layer->base, layer->clip_name);
  layer->weight = weight;
  layer->raw = std::make_unique<RawPoseSource>(layer->clip);
  if (!file.empty()) {
    layer->file = additive_name;
    layer->lossy = decode_source(std::move(file), layer->clip, std::filesystem::path(additive_name).filename().string());
  } else {
    layer->threshold = threshold_mm * 0.001f;
    std::vector<std::byte> bytes = compress_additive_bytes(layer->clip, layer->base, layer->threshold,
                                                           session.skinned_mesh(additive), &layer->stats);
    layer->lossy = decode_source(std::move(bytes), layer->clip, compressed_label(layer->threshold) + " additive");
  }
  session.set_layer(std::move(layer));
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
  if (!options.additive.empty()) {
    app->make_layer(options.additive, options.additive_base, options.additive_weight);
    if (!app->session.layer_applies())
      throw Error("--additive " + options.additive + ": clip '" + clips[clip].name + "' has another skeleton");
  }

  const bool lossy = app->session.has_lossy();
  app->draw.show = options.show.value_or(lossy ? Show::Both : Show::Raw);
  app->draw.overlay = options.overlay.value_or(lossy);
  app->draw.bones = options.bones.value_or(false);
  return app;
}

}  // namespace animz::view
