// animz-view: an OSMesa offscreen OpenGL core context, for rendering with no display. Kept apart from gl.h
// because osmesa.h drags in <GL/gl.h> prototypes.
#pragma once

#include <memory>
#include <string>

namespace animz::view {

class OffscreenContext {
 public:
  // Creates a core 3.3+ context (llvmpipe gives 4.5) with a width x height RGBA + depth buffer and makes it
  // current; then load gl.h's pointers with gl::load(OffscreenContext::get_proc). Throws std::runtime_error.
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  // OSMesaGetProcAddress, with gl.h's gl::GetProc signature.
  static void (*get_proc(const char* name))();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace animz::view
