// animz-view: the one renderer both contexts use (GLFW window, OSMesa offscreen). OpenGL 3.3 core: linear blend
// skinning in the vertex shader from a palette texture holding both poses (row 0 raw, row 1 lossy), so the
// shader can also skin the other pose and colour each vertex by how far the two disagree.
#pragma once

#include "camera.h"
#include "gl.h"
#include "session.h"

#include <cstdint>
#include <vector>

namespace animz::view {

enum class Show { Raw, Compressed, Both };  // Both: raw solid, compressed as a ghost over it

struct DrawSettings {
  Show show = Show::Raw;
  bool overlay = false;             // colour the mesh and the bones by error (heat.h)
  bool bones = false;               // sticks for every bone, drawn through the mesh
  bool floor = true;                // floor grid
  float heat_threshold = 0.0001f;   // metres: green at or below, red at 10x
  glm::vec3 background{0.14f, 0.15f, 0.17f};
};

class Renderer {
 public:
  // Needs a current context with gl.h loaded. Throws std::runtime_error if a shader does not build.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads a mesh; call again when the clip's mesh changes (set_mesh ignores the mesh it already holds).
  void set_mesh(const SkinnedMesh& mesh);

  // Clears and draws the frame into the bound framebuffer, viewport (0, 0, width, height), centred on the part
  // right of inset pixels (view_projection_for). bounds places the floor (at its lowest point) and sizes the grid.
  void draw(const OrbitCamera& camera, int width, int height, int inset, const Skeleton& skeleton,
            const FrameState& frame, const Bounds& bounds, const DrawSettings& settings);

 private:
  void upload_palettes(const FrameState& frame);
  // The morphed vertices of both poses (FrameState::morphed) into morph_vbo_, which then feeds the positions.
  void upload_morphs(const FrameState& frame);
  // Points the position and normal attributes of mesh_vao_ (bound) at buffer.
  void point_positions(GLuint buffer, GLuint position, GLuint normal, size_t stride, size_t position_offset,
                       size_t normal_offset);
  void draw_mesh(const glm::mat4& view_proj, const glm::vec3& eye, const glm::vec3& light, int pose, int mode,
                 const glm::vec3& color, float threshold);
  void draw_floor(const glm::mat4& view_proj, const OrbitCamera& camera, const Bounds& bounds);
  void draw_bones(const glm::mat4& view_proj, const glm::vec3& light, const Skeleton& skeleton,
                  const FrameState& frame, const Bounds& bounds, const DrawSettings& settings, bool lossy_pose);

  GLuint mesh_program_ = 0, floor_program_ = 0, line_program_ = 0;
  GLuint mesh_vao_ = 0, mesh_vbo_ = 0, mesh_ibo_ = 0;
  GLuint floor_vao_ = 0, floor_vbo_ = 0;
  GLuint bone_vao_ = 0, bone_vbo_ = 0;
  GLuint palette_ = 0;
  GLuint morph_vbo_ = 0;
  bool morph_bound_ = false;  // attributes 0, 1, 4, 5 read morph_vbo_ (else the mesh's own positions)
  GLsizei index_count_ = 0;
  int palette_joints_ = 0;
  const SkinnedMesh* mesh_ = nullptr;
  std::vector<float> palette_texels_, bone_vertices_, morph_texels_;
  std::vector<bool> deforming_;  // per joint: some vertex follows it
};

// The camera's projection times view for a width x height frame whose left inset pixels are covered (by the
// panel): a lens shift moves the view's centre to the middle of the rest.
glm::mat4 view_projection_for(const OrbitCamera& camera, int width, int height, int inset);

// An offscreen multisampled framebuffer, resolved into a single-sampled one for reading back.
class RenderTarget {
 public:
  RenderTarget(int width, int height, int samples);
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;

  void bind();
  // Resolves the samples and reads RGBA8, top row first.
  void read(std::vector<uint8_t>& rgba);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
};

// Reads the bound read framebuffer's (0, 0, width, height) as RGBA8, top row first.
void read_pixels(int width, int height, std::vector<uint8_t>& rgba);

}  // namespace animz::view
