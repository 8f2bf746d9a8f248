// Headless frontend: an OSMesa context, an offscreen multisampled target, PNG + JSON per run.
#include "frontends.h"

#include "app.h"
#include "image.h"
#include "json.h"
#include "osmesa_context.h"
#include "skinning.h"
#include "ui.h"

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace animz::view {

namespace {

using namespace gl;

// Pixel bounds (x0, y0, x1, y1; top-left origin, inclusive-exclusive) of the drawn mesh.
std::string json_floats(const std::vector<float>& values) {
  std::string out = "[";
  for (size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + json_float(values[i]);
  return out + "]";
}

std::array<int, 4> screen_bounds(const App& app, const glm::mat4& view_proj, int width, int height) {
  const bool lossy = app.draw.show == Show::Compressed && app.frame.has_lossy;
  std::vector<glm::vec3> skinned;
  app.session.drawn_positions(app.frame, lossy, skinned);
  float x0 = float(width), y0 = float(height), x1 = 0.0f, y1 = 0.0f;
  for (const glm::vec3& p : skinned) {
    const glm::vec4 c = view_proj * glm::vec4(p, 1.0f);
    if (c.w <= 0.0f) continue;
    const float x = (c.x / c.w * 0.5f + 0.5f) * float(width), y = (0.5f - c.y / c.w * 0.5f) * float(height);
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
  }
  auto clamp = [](float v, int hi) { return std::clamp(int(std::floor(v)), 0, hi); };
  if (x1 < x0) return {0, 0, 0, 0};
  return {clamp(x0, width), clamp(y0, height), clamp(x1 + 1.0f, width), clamp(y1 + 1.0f, height)};
}

}  // namespace

int run_headless(const Options& options) {
  const int w = options.width, h = options.height;
  OffscreenContext context(w, h);
  if (const char* missing = gl::load(&OffscreenContext::get_proc))
    throw std::runtime_error(std::string("OSMesa lacks ") + missing);

  auto app = make_app(options, w, h);
  const Clip& clip = app->session.clip();
  const int begin = options.frame_begin;
  const int frames = int(app->session.frame_count());  // the clip's, or the additive layer's when longer
  const int end = options.frame_end < 0 ? frames : std::min(options.frame_end, frames);
  if (begin >= end) throw UsageError("--frames: clip '" + clip.name + "' has frames 0:" + std::to_string(frames));

  Renderer renderer;
  RenderTarget target(w, h, options.samples);
  if (options.ui) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = {float(w), float(h)};
    io.DeltaTime = 1.0f / 30.0f;
    ImGui::StyleColorsDark();
    ImGui_ImplOpenGL3_Init("#version 330");
  }

  std::filesystem::create_directories(options.out_dir);
  std::ostringstream frames_json;
  std::vector<uint8_t> rgba;
  double total_ms = 0.0, first_ms = 0.0;  // the first frame also compiles shaders: kept apart
  int rendered = 0;
  for (int f = begin; f < end; f += options.frame_step, ++rendered) {
    app->playback.time = double(f) / clip.sample_rate;
    app->evaluate();
    renderer.set_mesh(app->session.mesh());
    const auto start = std::chrono::steady_clock::now();
    if (options.ui) {
      // Auto-sized windows take a frame to measure themselves: lay the panel out once unseen first.
      for (int pass = f == begin ? 0 : 1; pass < 2; ++pass) {
        ImGui_ImplOpenGL3_NewFrame();
        ImGui::NewFrame();
        draw_panel(*app);
        ImGui::Render();
      }
      app->set_viewport(w, h, panel_inset(*app));
    }
    target.bind();
    renderer.draw(app->camera, w, h, app->inset, clip.skeleton, app->frame, app->session.bounds(), app->draw);
    if (options.ui) ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glFinish();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    app->render_ms = ms;
    if (rendered == 0) first_ms = ms;
    else total_ms += ms;
    target.read(rgba);

    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    const std::string path = (std::filesystem::path(options.out_dir) / name).string();
    if (!write_png(path, w, h, rgba)) throw std::runtime_error("cannot write " + path);

    const FrameFigures& fig = app->frame.figures;
    const auto box = screen_bounds(*app, app->view_projection(), w, h);
    frames_json << (f == begin ? "\n" : ",\n") << "    {\"frame\": " << f << ", \"time\": " << json_number(fig.time)
                << ", \"image\": " << json_string(name)
                << ", \"max_joint_error_mm\": " << json_number(fig.max_joint_error * 1000.0)
                << ", \"worst_joint\": " << json_string(joint_name(clip, fig.worst_joint))
                << ", \"worst_joint_index\": " << fig.worst_joint
                << ", \"max_vertex_error_mm\": " << json_number(fig.max_vertex_error * 1000.0);
    if (!clip.scalars.empty())
      frames_json << ", \"max_scalar_error\": " << json_number(fig.max_scalar_error)
                  << ", \"scalars_raw\": " << json_floats(app->frame.raw_scalars)
                  << ", \"scalars_decoded\": " << json_floats(app->frame.lossy_scalars);
    frames_json
                << ", \"decode_us\": " << json_number(fig.decode_us) << ", \"render_ms\": " << json_number(ms)
                << ", \"bbox_px\": [" << box[0] << ", " << box[1] << ", " << box[2] << ", " << box[3] << "]}";
  }
  if (options.ui) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
  }

  PoseSource* lossy = app->session.lossy();
  const std::vector<float>& strip = app->session.error_strip();
  std::ostringstream json;
  json << "{\n  \"source\": " << json_string(options.source) << ",\n  \"clip\": " << json_string(clip.name)
       << ",\n  \"clip_index\": " << app->session.clip_index() << ",\n  \"joints\": " << clip.joint_count()
       << ",\n  \"frame_count\": " << clip.frame_count << ",\n  \"timeline_frames\": " << frames << ",\n  \"sample_rate\": " << json_float(clip.sample_rate)
       << ",\n  \"vertices\": " << app->session.mesh().positions.size()
       << ",\n  \"morph_targets\": " << (app->session.morphing() ? app->session.scene().morph_targets.size() : 0)
       << ",\n  \"generated_body\": " << (app->session.scene().mesh_generated[app->session.scene().mesh_of_clip[app->session.clip_index()]] ? "true" : "false")
       << ",\n  \"width\": " << w << ",\n  \"height\": " << h
       << ",\n  \"heat_threshold_mm\": " << json_float(app->draw.heat_threshold * 1000.0f)
       << ",\n  \"lossy\": " << (lossy ? json_string(lossy->label()) : "null")
       << ",\n  \"has_lossy\": " << (app->session.has_lossy() ? "true" : "false")
       << ",\n  \"raw_bytes\": " << clip.raw_bytes()
       << ",\n  \"compressed_bytes\": " << (lossy ? std::to_string(lossy->size_bytes()) : "null")
       << ",\n  \"streamed\": " << (lossy && lossy->stream_stats().streamed ? "true" : "false")
       << ",\n  \"stream_misses\": " << (lossy ? lossy->stream_stats().misses : 0)
       << ",\n  \"clip_max_error_mm\": "
       << (strip.empty() ? "null" : json_number(*std::max_element(strip.begin(), strip.end()) * 1000.0));
  // Scalar tracks: each one's precision and largest error over the clip's frames.
  if (!clip.scalars.empty()) {
    const std::vector<double>& errors = app->session.scalar_clip_error();
    json << ",\n  \"scalar_tracks\": [";
    for (size_t k = 0; k < clip.scalars.size(); ++k)
      json << (k ? ", " : "") << "{\"name\": " << json_string(clip.scalars[k].name)
           << ", \"components\": " << clip.scalars[k].components
           << ", \"precision\": " << json_float(clip.scalars[k].precision)
           << ", \"max_error\": " << (k < errors.size() ? json_number(errors[k]) : "null") << "}";
    json << "]";
  }
  // The additive layer: what it was made from and of, its bytes, and its compression's verified figures.
  if (const AdditiveLayer* layer = app->session.layer()) {
    const CompressStats& s = layer->stats;
    json << ",\n  \"additive\": {\"clip\": " << json_string(layer->clip_name)
         << ", \"base\": " << json_string(layer->base_spec) << ", \"weight\": " << json_float(layer->weight)
         << ", \"file\": " << (layer->file.empty() ? "null" : json_string(layer->file))
         << ", \"raw_bytes\": " << layer->clip.raw_bytes() << ", \"compressed_bytes\": " << layer->lossy->size_bytes();
    if (layer->file.empty()) {
      json << ", \"threshold_mm\": " << json_float(layer->threshold * 1000.0f)
           << ", \"compress_metric\": " << json_string(metric_name(s.metric))
           << ", \"compress_joint_metric_max_mm\": " << json_number(s.joint_metric_error * 1000.0);
      if (s.metric == MetricKind::Mesh) json << ", \"compress_mesh_max_mm\": " << json_number(s.mesh_max_error * 1000.0);
    }
    json << "}";
  }
  // In-process compression (--compress): the metric and both of its verified figures, every frame and midpoint.
  if (app->compressed_here) {
    const CompressStats& s = app->compress_stats;
    json << ",\n  \"compress_metric\": " << json_string(metric_name(s.metric))
         << ",\n  \"compress_joint_metric_max_mm\": " << json_number(s.joint_metric_error * 1000.0)
         << ",\n  \"compress_joint_metric_worst_joint\": " << json_string(joint_name(clip, s.joint_metric_joint));
    if (s.metric == MetricKind::Mesh)
      json << ",\n  \"compress_mesh_max_mm\": " << json_number(s.mesh_max_error * 1000.0)
           << ",\n  \"compress_mesh_worst_vertex\": " << s.mesh_worst_vertex;
  }
  json
       << ",\n  \"first_render_ms\": " << json_number(first_ms) << ",\n  \"mean_render_ms\": "
       << json_number(rendered > 1 ? total_ms / (rendered - 1) : first_ms) << ",\n  \"frames\": ["
       << frames_json.str() << "\n  ]\n}\n";
  const std::string json_path = (std::filesystem::path(options.out_dir) / "frames.json").string();
  std::ofstream(json_path) << json.str();
  std::cout << "animz-view: " << rendered << " frames of '" << clip.name << "' (" << w << "x" << h << ") to "
            << options.out_dir << ", " << json_number(rendered > 1 ? total_ms / (rendered - 1) : first_ms)
            << " ms per frame (first " << json_number(first_ms) << " ms)\n";
  return 0;
}

}  // namespace animz::view
