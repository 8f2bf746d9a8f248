// Window frontend: GLFW (its GLX context, loaded through glfwGetProcAddress) and the Dear ImGui panel.
#include "frontends.h"

#include "app.h"
#include "image.h"
#include "ui.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

namespace animz::view {

namespace {

using namespace gl;

void glfw_error(int code, const char* message) { std::cerr << "animz-view: GLFW " << code << ": " << message << "\n"; }

// Mouse and keys the panel did not take: left drag orbits, right or middle drag pans, the wheel zooms.
void handle_input(App& app) {
  const ImGuiIO& io = ImGui::GetIO();
  if (!io.WantCaptureMouse) {
    const bool moved = io.MouseDelta.x != 0.0f || io.MouseDelta.y != 0.0f;
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && moved) {
      app.camera.orbit(-io.MouseDelta.x * 0.008f, io.MouseDelta.y * 0.008f);
      app.auto_frame = false;
    }
    if ((ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) && moved) {
      app.camera.pan(io.MouseDelta.x / float(app.width), io.MouseDelta.y / float(app.height));
      app.auto_frame = false;
    }
    if (io.MouseWheel != 0.0f) {
      app.camera.zoom(std::pow(0.9f, io.MouseWheel));
      app.auto_frame = false;
    }
  }
  if (io.WantCaptureKeyboard) return;
  const Clip& clip = app.session.clip();
  Playback& p = app.playback;
  // Dear ImGui 1.86 indexes keys by the platform's key codes.
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) p.playing = !p.playing;
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT) || ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) {
    p.playing = false;
    const double step = ImGui::IsKeyPressed(GLFW_KEY_LEFT) ? -1.0 : 1.0;
    p.time = std::clamp(std::round(p.time * clip.sample_rate + step) / clip.sample_rate, 0.0, app.session.duration());
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME)) p.time = 0.0;
  if (ImGui::IsKeyPressed(GLFW_KEY_F)) app.frame_camera();
  if (ImGui::IsKeyPressed(GLFW_KEY_O)) app.draw.overlay = !app.draw.overlay;
  if (ImGui::IsKeyPressed(GLFW_KEY_B)) app.draw.bones = !app.draw.bones;
  if (ImGui::IsKeyPressed(GLFW_KEY_1)) app.draw.show = Show::Raw;
  if (ImGui::IsKeyPressed(GLFW_KEY_2) && app.session.lossy()) app.draw.show = Show::Compressed;
  if (ImGui::IsKeyPressed(GLFW_KEY_3) && app.session.lossy()) app.draw.show = Show::Both;
}

}  // namespace

int run_window(const Options& options) {
  glfwSetErrorCallback(glfw_error);
  if (!glfwInit()) {
    std::cerr << "animz-view: no display (set DISPLAY, run under xvfb-run -a, or use --headless)\n";
    return 1;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, options.samples > 1 ? options.samples : 0);
  const std::string title = "animz-view - " + std::filesystem::path(options.source).filename().string();
  GLFWwindow* window = glfwCreateWindow(options.width, options.height, title.c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  const bool scripted = options.frame_end > 0;
  glfwSwapInterval(scripted ? 0 : 1);
  int status = 0;
  {
    if (const char* missing = gl::load(&glfwGetProcAddress))
      throw std::runtime_error(std::string("the OpenGL context lacks ") + missing);
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    auto app = make_app(options, fw, fh);
    Renderer renderer;

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330");

    // --frames A:B in a window: start at frame A and run B - A frames.
    if (scripted) app->playback.time = double(options.frame_begin) / app->session.clip().sample_rate;
    const int frame_count = options.frame_end - options.frame_begin;
    auto last = std::chrono::steady_clock::now();
    for (int frame = 0; !glfwWindowShouldClose(window); ++frame) {
      glfwPollEvents();
      glfwGetFramebufferSize(window, &fw, &fh);
      if (fw <= 0 || fh <= 0) continue;  // minimised
      const auto now = std::chrono::steady_clock::now();
      // Scripted runs step a fixed 1/60 s so a smoke test sees the same frames on any machine.
      const double dt = scripted ? 1.0 / 60.0 : std::chrono::duration<double>(now - last).count();
      last = now;

      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      handle_input(*app);
      app->playback.advance(dt, app->session.duration());
      app->evaluate();
      const size_t clip_before = app->session.clip_index();
      const double time_before = app->playback.time;
      draw_panel(*app);  // shows this frame's figures; may pick a clip or scrub
      ImGui::Render();
      if (app->session.clip_index() != clip_before || app->playback.time != time_before) app->evaluate();
      app->set_viewport(fw, fh, panel_inset(*app));
      renderer.set_mesh(app->session.mesh());

      const auto start = std::chrono::steady_clock::now();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      renderer.draw(app->camera, fw, fh, app->inset, app->session.clip().skeleton, app->frame, app->session.bounds(),
                    app->draw);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      glFinish();  // so the panel's render time is the real cost, not the submission
      app->render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

      const bool last_frame = scripted && frame + 1 >= frame_count;
      if (last_frame && !options.screenshot.empty()) {
        std::vector<uint8_t> rgba;
        glReadBuffer(GL_BACK);
        read_pixels(fw, fh, rgba);
        if (!write_png(options.screenshot, fw, fh, rgba)) {
          std::cerr << "animz-view: cannot write " << options.screenshot << "\n";
          status = 1;
        } else {
          std::cout << "animz-view: " << (frame + 1) << " frames, screenshot " << options.screenshot << " (" << fw
                    << "x" << fh << ")\n";
        }
      }
      glfwSwapBuffers(window);
      if (last_frame) break;
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace animz::view
