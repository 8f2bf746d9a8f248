#include "ui.h"

#include "heat.h"

#include <animz/compression/metric.h>

#include <animz/runtime/format.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace animz::view {

namespace {

ImU32 to_imgui(const glm::vec3& c, float alpha = 1.0f) { return ImGui::ColorConvertFloat4ToU32({c.r, c.g, c.b, alpha}); }

std::string format_bytes(uint64_t bytes) {
  char text[32];
  if (bytes < 10000) std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  else if (bytes < 10000000) std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
  else std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / 1048576.0);
  return text;
}

std::string format_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// The heat scale as a bar: green up to the threshold, then log-spaced to red at 10x.
void heat_legend(float threshold) {
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = ImGui::GetContentRegionAvail().x, height = 12.0f;
  const float green = width * 0.15f, mid = green + (width - green) * 0.5f;
  draw->AddRectFilled(origin, {origin.x + green, origin.y + height}, to_imgui(kHeatGreen));
  draw->AddRectFilledMultiColor({origin.x + green, origin.y}, {origin.x + mid, origin.y + height}, to_imgui(kHeatGreen),
                                to_imgui(kHeatYellow), to_imgui(kHeatYellow), to_imgui(kHeatGreen));
  draw->AddRectFilledMultiColor({origin.x + mid, origin.y}, {origin.x + width, origin.y + height}, to_imgui(kHeatYellow),
                                to_imgui(kHeatRed), to_imgui(kHeatRed), to_imgui(kHeatYellow));
  ImGui::Dummy({width, height});
  const std::string lo = format_mm(threshold), mid_label = format_mm(threshold * std::sqrt(10.0)),
                    hi = format_mm(threshold * 10.0);
  ImGui::SetCursorScreenPos({origin.x + green - ImGui::CalcTextSize(lo.c_str()).x * 0.5f, ImGui::GetCursorScreenPos().y});
  ImGui::TextUnformatted(lo.c_str());
  ImGui::SameLine(mid - ImGui::CalcTextSize(mid_label.c_str()).x * 0.5f + ImGui::GetStyle().WindowPadding.x);
  ImGui::TextUnformatted(mid_label.c_str());
  ImGui::SameLine(width - ImGui::CalcTextSize(hi.c_str()).x + ImGui::GetStyle().WindowPadding.x);
  ImGui::TextUnformatted(hi.c_str());
}

// Max error per frame (bars, log height, heat colours) over the bit rate per block (steps), with the playback
// cursor; click or drag to scrub.
void timeline_strip(App& app) {
  const Clip& clip = app.session.clip();
  const std::vector<float>& errors = app.session.error_strip();
  PoseSource* lossy = app.session.lossy();
  const std::vector<float> rates = lossy ? lossy->block_bit_rates() : std::vector<float>{};
  const uint32_t block_frames = lossy && lossy->block_frames() ? lossy->block_frames() : 1;
  const float threshold = app.draw.heat_threshold;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const ImVec2 o = ImGui::GetCursorScreenPos();
  const float width = std::max(ImGui::GetContentRegionAvail().x, 32.0f), error_h = 44.0f, rate_h = 22.0f;
  const float bottom = o.y + error_h;
  draw->PushClipRect(o, {o.x + width, o.y + error_h + rate_h + 2.0f}, true);
  draw->AddRectFilled(o, {o.x + width, o.y + error_h + rate_h + 2.0f}, IM_COL32(30, 32, 36, 255));
  const uint32_t frames = std::max(app.session.frame_count(), 1u);
  auto x_of = [&](double frame) { return o.x + float(frame / std::max(frames - 1, 1u)) * width; };
  // Heights span 0.01x to 100x the threshold, log scale; the threshold sits at half height.
  auto y_of = [&](double e) {
    const double s = std::clamp((std::log10(std::max(e, 1e-12) / threshold) + 2.0) / 4.0, 0.0, 1.0);
    return bottom - float(s) * error_h;
  };
  for (uint32_t f = 0; f < errors.size(); ++f) {
    const float x0 = x_of(f) - 0.5f * width / frames, x1 = x0 + std::max(width / frames, 1.0f);
    draw->AddRectFilled({x0, y_of(errors[f])}, {x1, bottom}, to_imgui(heat_color(errors[f], threshold)));
  }
  draw->AddLine({o.x, y_of(threshold)}, {o.x + width, y_of(threshold)}, IM_COL32(255, 255, 255, 90));
  const float rate_top = bottom + 2.0f;
  for (size_t b = 0; b < rates.size(); ++b) {
    const double f0 = double(b * block_frames), f1 = std::min<double>(f0 + block_frames, frames - 1);
    const float h = std::clamp(rates[b] / 16.0f, 0.0f, 1.0f) * rate_h;  // full height: 16 bits or more
    draw->AddRectFilled({x_of(f0), rate_top + rate_h - h}, {std::max(x_of(f1), x_of(f0) + 1.0f), rate_top + rate_h},
                        IM_COL32(90, 150, 230, 255));
    draw->AddLine({x_of(f0), rate_top}, {x_of(f0), rate_top + rate_h}, IM_COL32(0, 0, 0, 160));
  }
  const float cursor = x_of(app.playback.time * clip.sample_rate);
  draw->AddLine({cursor, o.y}, {cursor, rate_top + rate_h}, IM_COL32(255, 255, 255, 230), 1.5f);
  draw->PopClipRect();

  ImGui::InvisibleButton("strip", {width, error_h + rate_h + 2.0f});
  if (ImGui::IsItemActive()) {
    const float u = std::clamp((ImGui::GetIO().MousePos.x - o.x) / width, 0.0f, 1.0f);
    app.playback.time = double(u) * app.session.duration();
  }
  if (ImGui::IsItemHovered()) {
    const float u = std::clamp((ImGui::GetIO().MousePos.x - o.x) / width, 0.0f, 1.0f);
    const uint32_t f = uint32_t(std::lround(u * (frames - 1)));
    const size_t b = f / block_frames;
    ImGui::BeginTooltip();
    ImGui::Text("frame %u", f);
    if (f < errors.size()) ImGui::Text("max joint error %s", format_mm(errors[f]).c_str());
    if (b < rates.size()) ImGui::Text("block %zu: %.2f bits per component", b, double(rates[b]));
    ImGui::EndTooltip();
  }
  if (!app.session.has_lossy()) ImGui::TextDisabled("no compressed clip: compress or pass --compressed");
  else ImGui::TextDisabled("max error per frame (log; line: threshold); bits per block (top: 16)");
}

// The additive layer: what it is, its size and bound, and the weight slider.
void additive_section(App& app) {
  AdditiveLayer* layer = app.session.layer();
  if (!layer) return;
  ImGui::Separator();
  ImGui::Text("additive: %s over %s", layer->clip_name.c_str(), layer->base_spec.c_str());
  if (!app.session.layer_applies()) {
    ImGui::TextDisabled("(another skeleton than this clip's: not applied)");
    return;
  }
  float weight = layer->weight;
  ImGui::SetNextItemWidth(-FLT_MIN);
  if (ImGui::SliderFloat("##additive_weight", &weight, 0.0f, 1.0f, "additive weight %.2f"))
    app.session.set_layer_weight(weight);
  if (!layer->file.empty()) {
    ImGui::TextDisabled("%s -> %s, %s", format_bytes(layer->clip.raw_bytes()).c_str(),
                        format_bytes(layer->lossy->size_bytes()).c_str(), layer->lossy->label().c_str());
    return;
  }
  ImGui::TextDisabled("%s -> %s at %s (%s metric: %s)", format_bytes(layer->clip.raw_bytes()).c_str(),
                      format_bytes(layer->lossy->size_bytes()).c_str(), format_mm(layer->threshold).c_str(),
                      metric_name(layer->stats.metric),
                      format_mm(layer->stats.metric == MetricKind::Mesh ? layer->stats.mesh_max_error
                                                                        : layer->stats.joint_metric_error)
                          .c_str());
}

// Each scalar track's raw and decoded curves over the clip (one plot per component, decoded drawn over raw),
// the playback time marked, and the track's error now and over the clip.
void scalar_section(App& app) {
  const Clip& clip = app.session.clip();
  if (clip.scalars.empty()) return;
  ImGui::Separator();
  const std::vector<float>& decoded = app.session.decoded_scalars();
  const std::vector<double>& clip_error = app.session.scalar_clip_error();
  const uint32_t values = scalar_value_count(clip);
  ImGui::Text("scalar tracks: %zu (raw grey, decoded orange)", clip.scalars.size());
  const float plot_h = 36.0f;
  ImGui::BeginChild("##scalars", {0.0f, std::min(float(values) * (plot_h + 2.0f * ImGui::GetTextLineHeightWithSpacing()), 320.0f)});
  uint32_t at = 0;
  std::vector<float> raw_curve(clip.frame_count), decoded_curve(clip.frame_count);
  for (size_t k = 0; k < clip.scalars.size(); ++k) {
    const ScalarTrack& track = clip.scalars[k];
    ImGui::Text("%s  %s now, %s over the clip (precision %g)", track.name.c_str(),
                k < app.frame.scalar_error.size() ? format_number(app.frame.scalar_error[k]).c_str() : "-",
                k < clip_error.size() ? format_number(clip_error[k]).c_str() : "-", double(track.precision));
    for (uint32_t c = 0; c < track.components; ++c, ++at) {
      float lo = 0.0f, hi = 0.0f;
      for (uint32_t f = 0; f < clip.frame_count; ++f) {
        raw_curve[f] = track.values[size_t(f) * track.components + c];
        decoded_curve[f] = decoded.empty() ? raw_curve[f] : decoded[size_t(f) * values + at];
        lo = std::min({lo, raw_curve[f], decoded_curve[f]}), hi = std::max({hi, raw_curve[f], decoded_curve[f]});
      }
      if (hi <= lo) hi = lo + 1.0f;
      ImGui::PushID(int(at));
      const ImVec2 origin = ImGui::GetCursorScreenPos();
      const float width = ImGui::GetContentRegionAvail().x;
      ImGui::PushStyleColor(ImGuiCol_PlotLines, IM_COL32(170, 170, 170, 255));
      ImGui::PlotLines("##raw", raw_curve.data(), int(raw_curve.size()), 0, nullptr, lo, hi, {width, plot_h});
      ImGui::PopStyleColor();
      if (!decoded.empty()) {
        ImGui::SetCursorScreenPos(origin);
        ImGui::PushStyleColor(ImGuiCol_FrameBg, IM_COL32(0, 0, 0, 0));
        ImGui::PushStyleColor(ImGuiCol_PlotLines, IM_COL32(255, 150, 40, 255));
        ImGui::PlotLines("##decoded", decoded_curve.data(), int(decoded_curve.size()), 0, nullptr, lo, hi, {width, plot_h});
        ImGui::PopStyleColor(2);
      }
      // The playback time.
      const float u = clip.frame_count > 1 ? float(app.playback.time * clip.sample_rate / double(clip.frame_count - 1)) : 0.0f;
      const float x = origin.x + std::clamp(u, 0.0f, 1.0f) * width;
      ImGui::GetWindowDrawList()->AddLine({x, origin.y}, {x, origin.y + plot_h}, IM_COL32(255, 255, 255, 230), 1.5f);
      ImGui::PopID();
    }
  }
  ImGui::EndChild();
}

}  // namespace

int panel_inset(const App& app) {
  return app.panel_right > 0.0f && float(app.width) > 2.2f * app.panel_right ? int(app.panel_right) : 0;
}

std::string format_mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g mm", metres * 1000.0);
  return text;
}

void draw_panel(App& app) {
  ImGui::SetNextWindowPos({10, 10}, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize({410, 0}, ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints({240, 120}, {FLT_MAX, std::max(ImGui::GetIO().DisplaySize.y - 20.0f, 120.0f)});
  // The file name in the title; "###" keeps the window's identity (position, size) when the file changes.
  const std::string title = "animz-view: " + std::filesystem::path(app.session.scene().path).filename().string() + "###panel";
  const bool open = ImGui::Begin(title.c_str());
  const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  app.panel_right = open && pos.x < 40.0f ? pos.x + size.x : 0.0f;
  if (!open) {
    ImGui::End();
    return;
  }
  const Scene& scene = app.session.scene();
  const Clip& clip = app.session.clip();

  // Clips.
  if (ImGui::BeginListBox("##clips", {-FLT_MIN, ImGui::GetTextLineHeightWithSpacing() * std::min<float>(5.5f, float(scene.clips.size()) + 0.5f)})) {
    for (size_t c = 0; c < scene.clips.size(); ++c) {
      const Clip& k = scene.clips[c];
      char label[256];
      std::snprintf(label, sizeof label, "%s  (%u frames, %g Hz, %u joints)", k.name.c_str(), k.frame_count,
                    double(k.sample_rate), k.joint_count());
      if (ImGui::Selectable(label, c == app.session.clip_index()) && c != app.session.clip_index())
        app.select_clip(c);
    }
    ImGui::EndListBox();
  }

  // Playback.
  Playback& p = app.playback;
  if (ImGui::Button(p.playing ? "Pause" : "Play", {60, 0})) p.playing = !p.playing;
  ImGui::SameLine();
  if (ImGui::ArrowButton("##back", ImGuiDir_Left)) {
    p.playing = false;
    p.time = std::max(0.0, std::round(p.time * clip.sample_rate - 1.0) / clip.sample_rate);
  }
  ImGui::SameLine();
  if (ImGui::ArrowButton("##fwd", ImGuiDir_Right)) {
    p.playing = false;
    p.time = std::min(app.session.duration(), std::round(p.time * clip.sample_rate + 1.0) / clip.sample_rate);
  }
  ImGui::SameLine();
  ImGui::Checkbox("loop", &p.loop);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-FLT_MIN);
  ImGui::SliderFloat("##speed", &p.speed, -2.0f, 2.0f, "speed %.2fx");
  float t = float(p.time);
  char time_label[64];
  std::snprintf(time_label, sizeof time_label, "%%.3f s  (frame %.1f)", p.time * clip.sample_rate);
  ImGui::SetNextItemWidth(-FLT_MIN);
  if (ImGui::SliderFloat("##time", &t, 0.0f, float(app.session.duration()), time_label)) p.time = t;

  // Display.
  const bool lossy = app.session.has_lossy();
  int show = int(app.draw.show);
  ImGui::RadioButton("raw", &show, int(Show::Raw));
  ImGui::BeginDisabled(!lossy);
  ImGui::SameLine();
  ImGui::RadioButton("compressed", &show, int(Show::Compressed));
  ImGui::SameLine();
  ImGui::RadioButton("both (ghost)", &show, int(Show::Both));
  ImGui::EndDisabled();
  app.draw.show = Show(show);
  ImGui::Checkbox("error overlay", &app.draw.overlay);
  ImGui::SameLine();
  ImGui::Checkbox("bones", &app.draw.bones);
  ImGui::SameLine();
  ImGui::Checkbox("floor", &app.draw.floor);
  float heat_mm = app.draw.heat_threshold * 1000.0f;
  ImGui::SetNextItemWidth(120);
  if (ImGui::DragFloat("heat threshold", &heat_mm, 0.01f, 0.001f, 100.0f, "%.3g mm", ImGuiSliderFlags_Logarithmic))
    app.draw.heat_threshold = std::max(heat_mm, 1e-3f) * 0.001f;
  heat_legend(app.draw.heat_threshold);

  // Compression.
  ImGui::Separator();
  ImGui::SetNextItemWidth(120);
  ImGui::DragFloat("bound", &app.threshold_mm, 0.01f, 0.001f, 100.0f, "%.3g mm", ImGuiSliderFlags_Logarithmic);
  ImGui::SameLine();
  if (ImGui::Button("Compress")) app.compress_current();
  ImGui::SameLine();
  ImGui::Checkbox("every clip", &app.compress_on_select);
  if (app.compressed_here)
    ImGui::TextDisabled("%.2f s; sub-tracks: %u animated, %u constant, %u default",
                        app.compress_stats.seconds, app.compress_stats.animated_tracks,
                        app.compress_stats.constant_tracks, app.compress_stats.default_tracks);
  if (!app.status.empty()) ImGui::TextColored({1.0f, 0.4f, 0.35f, 1.0f}, "%s", app.status.c_str());

  // Stats.
  const FrameFigures& f = app.frame.figures;
  const std::vector<float>& strip = app.session.error_strip();
  if (ImGui::BeginTable("stats", 2, ImGuiTableFlags_SizingStretchProp)) {
    auto row = [](const char* name, const std::string& value) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(name);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(value.c_str());
    };
    char text[128];
    if (!app.session.lossy()) row("raw size", format_bytes(clip.raw_bytes()));
    if (app.session.layer_applies() && !app.session.lossy()) {
      row("max error, frame", format_mm(f.max_joint_error) + "  at " + joint_name(clip, f.worst_joint));
      row("max vertex error", format_mm(f.max_vertex_error));
    }
    if (app.session.lossy()) {
      const uint64_t bytes = app.session.lossy()->size_bytes();
      std::snprintf(text, sizeof text, " (%.1f : 1)", double(clip.raw_bytes()) / double(std::max<uint64_t>(bytes, 1)));
      row("size", format_bytes(clip.raw_bytes()) + " -> " + format_bytes(bytes) + text);
      row("lossy clip", app.session.lossy()->label());
      if (clip.joint_count() > 0) {  // a clip of scalar tracks only has no joint error
        row("max error, clip", strip.empty() ? "-" : format_mm(*std::max_element(strip.begin(), strip.end())));
        row("max error, frame", format_mm(f.max_joint_error) + "  at " + joint_name(clip, f.worst_joint));
      }
      row("max vertex error", format_mm(f.max_vertex_error));
      const StreamStats s = app.session.lossy()->stream_stats();
      if (s.streamed) {
        std::snprintf(text, sizeof text, "%u / %u resident, %llu misses", s.resident_blocks, s.total_blocks,
                      static_cast<unsigned long long>(s.misses));
        row("stream blocks", text);
      }
    }
    std::snprintf(text, sizeof text, "%.1f us", f.decode_us);
    row("decode / frame", text);
    std::snprintf(text, sizeof text, "%.1f ms", app.render_ms);
    row("render / frame", text);
    ImGui::EndTable();
  }
  timeline_strip(app);
  additive_section(app);
  scalar_section(app);
  ImGui::End();
}

}  // namespace animz::view
