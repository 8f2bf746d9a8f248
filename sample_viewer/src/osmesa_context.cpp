#include "osmesa_context.h"

#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

namespace animz::view {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> pixels;  // OSMesa renders the default framebuffer into client memory
};

OffscreenContext::OffscreenContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                            OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                            OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!impl_->context) throw std::runtime_error("OSMesa: cannot create a core 3.3 context");
  impl_->pixels.resize(size_t(width) * size_t(height) * 4);
  if (!OSMesaMakeCurrent(impl_->context, impl_->pixels.data(), GL_UNSIGNED_BYTE, width, height)) {
    OSMesaDestroyContext(impl_->context);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
}

OffscreenContext::~OffscreenContext() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

void (*OffscreenContext::get_proc(const char* name))() { return OSMesaGetProcAddress(name); }

}  // namespace animz::view
