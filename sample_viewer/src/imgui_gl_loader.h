// Force-included (-include) into Dear ImGui's OpenGL3 backend, built with IMGUI_IMPL_OPENGL_LOADER_CUSTOM:
// its gl* calls then go through the viewer's pointer table (gl.h) instead of ImGui's own loader, which only
// knows libGL and so cannot drive an OSMesa context.
#pragma once
#include "gl.h"
using namespace animz::gl;  // NOLINT: the backend calls unqualified gl* names
