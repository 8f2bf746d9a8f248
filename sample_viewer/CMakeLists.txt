# sample_viewer: animz-view, a skinned-mesh viewer with a per-bone and per-vertex error overlay. One binary, one
# renderer, two contexts: a GLFW window (GLX, libGL loaded by GLFW) or OSMesa offscreen (--headless). GL calls go
# through pointers loaded from the current context (src/gl.h), so the binary links neither libGL nor its stubs.
find_package(glfw3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ANIMZ_OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(ANIMZ_IMGUI REQUIRED IMPORTED_TARGET imgui)
# GLOBAL: the viewer test reads PNGs back with stb_image too.
pkg_check_modules(ANIMZ_STB REQUIRED IMPORTED_TARGET GLOBAL stb)

# Dear ImGui's GLFW and OpenGL3 backends, built here from the sources Debian ships: the prebuilt OpenGL3
# backend in libimgui.a finds GL through its own libGL loader, which cannot drive an OSMesa context. Ours calls
# through src/gl.h, force-included. Third-party code: no project warnings.
find_path(ANIMZ_IMGUI_BACKEND_DIR imgui_impl_opengl3.cpp
  PATHS /usr/share/doc/libimgui-dev/examples/backends ${ANIMZ_IMGUI_INCLUDEDIR}/imgui/backends
  NO_DEFAULT_PATH)
if(NOT ANIMZ_IMGUI_BACKEND_DIR)
  message(FATAL_ERROR "Dear ImGui's backend sources (imgui_impl_opengl3.cpp, imgui_impl_glfw.cpp) are missing: "
    "libimgui-dev ships them under /usr/share/doc/libimgui-dev/examples/backends, which images with a dpkg "
    "path-exclude for /usr/share/doc drop. Reinstall with: apt-get install --reinstall "
    "-o Dpkg::Options::=--path-include=/usr/share/doc/libimgui-dev/* libimgui-dev; or set "
    "ANIMZ_IMGUI_BACKEND_DIR, or configure with -DANIMZ_BUILD_VIEWER=OFF.")
endif()
find_path(ANIMZ_IMGUI_BACKEND_INCLUDE_DIR imgui_impl_opengl3.h PATH_SUFFIXES imgui/backends REQUIRED)
add_library(animz_view_imgui STATIC
  ${ANIMZ_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp
  ${ANIMZ_IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp)
target_include_directories(animz_view_imgui PRIVATE ${ANIMZ_IMGUI_BACKEND_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(animz_view_imgui PRIVATE IMGUI_IMPL_OPENGL_LOADER_CUSTOM GLFW_INCLUDE_NONE)
set_source_files_properties(${ANIMZ_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp PROPERTIES
  COMPILE_OPTIONS "-include;${CMAKE_CURRENT_SOURCE_DIR}/src/imgui_gl_loader.h")
target_link_libraries(animz_view_imgui PUBLIC PkgConfig::ANIMZ_IMGUI glfw)

add_library(animz_viewer STATIC
  src/app.cpp
  src/camera.cpp
  src/compressed_source.cpp
  src/gl.cpp
  src/headless.cpp
  src/image.cpp
  src/options.cpp
  src/osmesa_context.cpp
  src/renderer.cpp
  src/scene.cpp
  src/session.cpp
  src/skinning.cpp
  src/streamed_source.cpp
  src/ui.cpp
  src/window.cpp)
target_include_directories(animz_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(animz_viewer
  PUBLIC animz::compression animz::runtime animz::streaming animz_cli_parser glm::glm
  PRIVATE animz_view_imgui PkgConfig::ANIMZ_OSMESA PkgConfig::ANIMZ_STB glfw animz_warnings)

add_executable(animz-view src/main.cpp)
target_link_libraries(animz-view PRIVATE animz_viewer animz_warnings)
install(TARGETS animz-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
