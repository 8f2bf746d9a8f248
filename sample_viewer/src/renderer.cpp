#include "renderer.h"

#include "heat.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace animz::view {

using namespace gl;

namespace {

// Palette rows (a texture, not a uniform array: the knight alone needs 2 x 50 matrices, more than GL 3.3
// promises for vertex uniforms). Each joint is three texels: the rows of its 3x4 affine matrix.
constexpr const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in uvec4 a_joints;
layout(location = 3) in vec4 a_weights;
layout(location = 4) in vec3 a_position_lossy;  // the lossy pose's morphed vertex (a_position without morphs)
layout(location = 5) in vec3 a_normal_lossy;
uniform sampler2D u_palette;
uniform int u_pose;    // palette row drawn: 0 raw, 1 lossy
uniform int u_error;   // 1: also skin with the other row and pass the distance between the two
uniform mat4 u_view_proj;
out vec3 v_normal;
out vec3 v_world;
out float v_error;

mat4 bone(int row, uint joint) {
  int x = 3 * int(joint);
  vec4 r0 = texelFetch(u_palette, ivec2(x, row), 0);
  vec4 r1 = texelFetch(u_palette, ivec2(x + 1, row), 0);
  vec4 r2 = texelFetch(u_palette, ivec2(x + 2, row), 0);
  return transpose(mat4(r0, r1, r2, vec4(0.0, 0.0, 0.0, 1.0)));
}

mat4 skin(int row) {
  return a_weights.x * bone(row, a_joints.x) + a_weights.y * bone(row, a_joints.y) +
         a_weights.z * bone(row, a_joints.z) + a_weights.w * bone(row, a_joints.w);
}

vec3 position(int row) { return row == 0 ? a_position : a_position_lossy; }

void main() {
  mat4 s = skin(u_pose);
  vec4 p = s * vec4(position(u_pose), 1.0);
  v_error = 0.0;
  if (u_error != 0) v_error = distance(p.xyz, (skin(1 - u_pose) * vec4(position(1 - u_pose), 1.0)).xyz);
  v_normal = mat3(s) * (u_pose == 0 ? a_normal : a_normal_lossy);
  v_world = p.xyz;
  gl_Position = u_view_proj * p;
}
)";

constexpr const char* kMeshFragment = R"(
in vec3 v_normal;
in vec3 v_world;
in float v_error;
uniform int u_mode;  // 0 plain colour, 1 heat, 2 ghost
uniform vec3 u_color;
uniform float u_threshold;
uniform vec3 u_eye;
uniform vec3 u_light;
out vec4 o_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  if (dot(n, v) < 0.0) n = -n;  // two-sided: imported meshes are not always closed
  if (u_mode == 2) {
    float rim = 1.0 - abs(dot(n, v));
    o_color = vec4(u_color, 0.15 + 0.55 * rim * rim);
    return;
  }
  vec3 base = u_mode == 1 ? heat_color(v_error, u_threshold) : u_color;
  float key = max(dot(n, u_light), 0.0);
  float sky = 0.5 + 0.5 * n.y;
  float spec = pow(max(dot(n, normalize(u_light + v)), 0.0), 32.0) * 0.12;
  o_color = vec4(base * (0.32 * sky + 0.72 * key) + vec3(spec), 1.0);
}
)";

constexpr const char* kFloorVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_view_proj;
out vec3 v_world;
void main() {
  v_world = a_position;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
)";

// Antialiased grid lines from screen-space derivatives; fades out towards the edge of the quad.
constexpr const char* kFloorFragment = R"(#version 330 core
in vec3 v_world;
uniform vec3 u_center;
uniform float u_radius;
uniform float u_cell;
uniform vec3 u_background;
out vec4 o_color;
float grid(float cell) {
  vec2 g = v_world.xz / cell;
  vec2 d = abs(fract(g - 0.5) - 0.5) / max(fwidth(g), vec2(1e-6));
  return 1.0 - min(min(d.x, d.y), 1.0);
}
void main() {
  float minor = grid(u_cell), major = grid(u_cell * 5.0);
  vec3 floor_color = u_background + vec3(0.07);
  vec3 c = mix(floor_color, vec3(0.40, 0.42, 0.46), max(0.35 * minor, 0.8 * major));
  float fade = 1.0 - smoothstep(0.45 * u_radius, u_radius, distance(v_world.xz, u_center.xz));
  o_color = vec4(c, fade);
}
)";

constexpr const char* kLineVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
uniform mat4 u_view_proj;
out vec3 v_normal;
out vec3 v_color;
void main() {
  v_normal = a_normal;
  v_color = a_color;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
)";

constexpr const char* kLineFragment = R"(#version 330 core
in vec3 v_normal;
in vec3 v_color;
uniform vec3 u_light;
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal);
  o_color = vec4(v_color * (0.45 + 0.55 * abs(dot(n, u_light))), 1.0);
}
)";

GLuint compile(GLenum type, const std::string& source, const char* what) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string(what) + " shader: " + log);
  }
  return shader;
}

GLuint link(const std::string& vertex, const std::string& fragment, const char* what) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex, what), fs = compile(GL_FRAGMENT_SHADER, fragment, what);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw std::runtime_error(std::string(what) + " program: " + log);
  }
  return program;
}

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

struct GpuVertex {
  float position[3];
  float normal[3];
  uint16_t joints[4];
  float weights[4];
};

// Smooth normals from the triangles, for meshes imported without any.
std::vector<glm::vec3> face_normals(const SkinnedMesh& mesh) {
  std::vector<glm::vec3> n(mesh.positions.size(), glm::vec3(0.0f));
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
    const glm::vec3 pa = to_glm(mesh.positions[a]), pb = to_glm(mesh.positions[b]), pc = to_glm(mesh.positions[c]);
    const glm::vec3 f = glm::cross(pb - pa, pc - pa);
    n[a] += f, n[b] += f, n[c] += f;
  }
  for (glm::vec3& v : n) v = glm::length(v) > 0.0f ? glm::normalize(v) : glm::vec3(0, 1, 0);
  return n;
}

// A "nice" grid cell (1, 2 or 5 x 10^k metres) near an eighth of the character's height.
float grid_cell(float height) {
  const float target = std::max(height / 8.0f, 1e-4f);
  const float decade = std::pow(10.0f, std::floor(std::log10(target)));
  for (float m : {1.0f, 2.0f, 5.0f})
    if (target <= m * decade * 1.5f) return m * decade;
  return 10.0f * decade;
}

}  // namespace

Renderer::Renderer() {
  mesh_program_ = link(kMeshVertex, std::string("#version 330 core\n") + kHeatGlsl + kMeshFragment, "mesh");
  floor_program_ = link(kFloorVertex, kFloorFragment, "floor");
  line_program_ = link(kLineVertex, kLineFragment, "bone");

  glGenVertexArrays(1, &mesh_vao_);
  glGenBuffers(1, &mesh_vbo_);
  glGenBuffers(1, &mesh_ibo_);
  glBindVertexArray(mesh_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh_ibo_);
  const auto stride = GLsizei(sizeof(GpuVertex));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GpuVertex, position)));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GpuVertex, normal)));
  glEnableVertexAttribArray(2);
  glVertexAttribIPointer(2, 4, GL_UNSIGNED_SHORT, stride, reinterpret_cast<void*>(offsetof(GpuVertex, joints)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(GpuVertex, weights)));
  glEnableVertexAttribArray(4);
  glEnableVertexAttribArray(5);
  glGenBuffers(1, &morph_vbo_);

  glGenVertexArrays(1, &floor_vao_);
  glGenBuffers(1, &floor_vbo_);
  glBindVertexArray(floor_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, floor_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);

  glGenVertexArrays(1, &bone_vao_);
  glGenBuffers(1, &bone_vbo_);
  glBindVertexArray(bone_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, bone_vbo_);
  for (GLuint a = 0; a < 3; ++a) {
    glEnableVertexAttribArray(a);
    glVertexAttribPointer(a, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float), reinterpret_cast<void*>(a * 3 * sizeof(float)));
  }
  glBindVertexArray(0);

  glGenTextures(1, &palette_);
  glBindTexture(GL_TEXTURE_2D, palette_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glBindTexture(GL_TEXTURE_2D, 0);
}

Renderer::~Renderer() {
  glDeleteTextures(1, &palette_);
  const GLuint buffers[] = {mesh_vbo_, mesh_ibo_, floor_vbo_, bone_vbo_, morph_vbo_};
  glDeleteBuffers(5, buffers);
  const GLuint arrays[] = {mesh_vao_, floor_vao_, bone_vao_};
  glDeleteVertexArrays(3, arrays);
  glDeleteProgram(mesh_program_);
  glDeleteProgram(floor_program_);
  glDeleteProgram(line_program_);
}

void Renderer::set_mesh(const SkinnedMesh& mesh) {
  if (mesh_ == &mesh) return;
  mesh_ = &mesh;
  const std::vector<glm::vec3> computed = mesh.normals.size() == mesh.positions.size() ? std::vector<glm::vec3>{}
                                                                                        : face_normals(mesh);
  std::vector<GpuVertex> vertices(mesh.positions.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    GpuVertex& v = vertices[i];
    const Vec3& p = mesh.positions[i];
    const glm::vec3 n = computed.empty() ? to_glm(mesh.normals[i]) : computed[i];
    v = {{p.x, p.y, p.z}, {n.x, n.y, n.z}, {}, {}};
    for (size_t k = 0; k < 4; ++k) v.joints[k] = mesh.joints[i][k], v.weights[k] = mesh.weights[i][k];
  }
  glBindVertexArray(mesh_vao_);  // holds the index buffer binding; the vertex buffer binding is global state
  glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(GpuVertex)), vertices.data(), GL_STATIC_DRAW);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)), mesh.indices.data(),
               GL_STATIC_DRAW);
  point_positions(mesh_vbo_, 0, 1, sizeof(GpuVertex), offsetof(GpuVertex, position), offsetof(GpuVertex, normal));
  point_positions(mesh_vbo_, 4, 5, sizeof(GpuVertex), offsetof(GpuVertex, position), offsetof(GpuVertex, normal));
  morph_bound_ = false;
  glBindVertexArray(0);
  index_count_ = GLsizei(mesh.indices.size());
  deforming_.assign(mesh.inverse_bind.size(), false);
  for (size_t v = 0; v < mesh.joints.size(); ++v)
    for (size_t k = 0; k < 4; ++k)
      if (mesh.weights[v][k] > 0.0f && mesh.joints[v][k] < deforming_.size()) deforming_[mesh.joints[v][k]] = true;
}

void Renderer::point_positions(GLuint buffer, GLuint position, GLuint normal, size_t stride, size_t position_offset,
                               size_t normal_offset) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glVertexAttribPointer(position, 3, GL_FLOAT, GL_FALSE, GLsizei(stride), reinterpret_cast<void*>(position_offset));
  glVertexAttribPointer(normal, 3, GL_FLOAT, GL_FALSE, GLsizei(stride), reinterpret_cast<void*>(normal_offset));
}

void Renderer::upload_morphs(const FrameState& frame) {
  // Per vertex: raw position, raw normal, lossy position, lossy normal (12 floats), into attributes 0, 1, 4, 5.
  const size_t n = frame.raw_positions.size();
  morph_texels_.resize(n * 12);
  for (size_t v = 0; v < n; ++v) {
    const glm::vec3* from[4] = {&frame.raw_positions[v], &frame.raw_normals[v], &frame.lossy_positions[v],
                                &frame.lossy_normals[v]};
    for (size_t k = 0; k < 4; ++k)
      for (int c = 0; c < 3; ++c) morph_texels_[v * 12 + k * 3 + size_t(c)] = (*from[k])[c];
  }
  glBindVertexArray(mesh_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, morph_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(morph_texels_.size() * sizeof(float)), morph_texels_.data(), GL_STREAM_DRAW);
  if (!morph_bound_) {
    const size_t stride = 12 * sizeof(float);
    point_positions(morph_vbo_, 0, 1, stride, 0, 3 * sizeof(float));
    point_positions(morph_vbo_, 4, 5, stride, 6 * sizeof(float), 9 * sizeof(float));
    morph_bound_ = true;
  }
  glBindVertexArray(0);
}

void Renderer::upload_palettes(const FrameState& frame) {
  const int joints = int(frame.raw_palette.size());
  palette_texels_.resize(size_t(joints) * 2 * 12);
  for (int row = 0; row < 2; ++row) {
    const std::vector<glm::mat4>& palette = row == 0 ? frame.raw_palette : frame.lossy_palette;
    for (int j = 0; j < joints; ++j)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) palette_texels_[(size_t(row) * joints + j) * 12 + size_t(r * 4 + c)] = palette[size_t(j)][c][r];
  }
  glBindTexture(GL_TEXTURE_2D, palette_);
  if (joints != palette_joints_) {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, 3 * joints, 2, 0, GL_RGBA, GL_FLOAT, palette_texels_.data());
    palette_joints_ = joints;
  } else {
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 3 * joints, 2, GL_RGBA, GL_FLOAT, palette_texels_.data());
  }
}

void Renderer::draw_mesh(const glm::mat4& view_proj, const glm::vec3& eye, const glm::vec3& light, int pose, int mode,
                         const glm::vec3& color, float threshold) {
  glUseProgram(mesh_program_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, palette_);
  glUniform1i(uniform(mesh_program_, "u_palette"), 0);
  glUniform1i(uniform(mesh_program_, "u_pose"), pose);
  glUniform1i(uniform(mesh_program_, "u_error"), mode == 1 ? 1 : 0);
  glUniform1i(uniform(mesh_program_, "u_mode"), mode);
  glUniformMatrix4fv(uniform(mesh_program_, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  glUniform3fv(uniform(mesh_program_, "u_color"), 1, glm::value_ptr(color));
  glUniform1f(uniform(mesh_program_, "u_threshold"), threshold);
  glUniform3fv(uniform(mesh_program_, "u_eye"), 1, glm::value_ptr(eye));
  glUniform3fv(uniform(mesh_program_, "u_light"), 1, glm::value_ptr(light));
  glBindVertexArray(mesh_vao_);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
}

void Renderer::draw_floor(const glm::mat4& view_proj, const OrbitCamera& camera, const Bounds& bounds) {
  const glm::vec3 size = bounds.size();
  const float height = std::max({size.x, size.y, size.z, 1e-3f});
  const float radius = std::max(2.5f * std::max(size.x, size.z), 3.0f * height);
  const glm::vec3 c(camera.target.x, bounds.min.y, camera.target.z);
  const float quad[] = {c.x - radius, c.y, c.z - radius, c.x + radius, c.y, c.z - radius,
                        c.x - radius, c.y, c.z + radius, c.x + radius, c.y, c.z + radius};
  glBindVertexArray(floor_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, floor_vbo_);
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
  glUseProgram(floor_program_);
  glUniformMatrix4fv(uniform(floor_program_, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  glUniform3fv(uniform(floor_program_, "u_center"), 1, glm::value_ptr(c));
  glUniform1f(uniform(floor_program_, "u_radius"), radius);
  glUniform1f(uniform(floor_program_, "u_cell"), grid_cell(size.y > 0.0f ? size.y : height));
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);  // the floor is the backdrop; the character's shadowless feet may dip into it
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
}

void Renderer::draw_bones(const glm::mat4& view_proj, const glm::vec3& light,
                          const Skeleton& skeleton, const FrameState& frame, const Bounds& bounds,
                          const DrawSettings& settings, bool lossy_pose) {
  const std::vector<Transform>& object = lossy_pose ? frame.lossy_object : frame.raw_object;
  const float height = std::max(bounds.size().y, 1e-3f);
  const glm::vec3 plain(0.86f, 0.88f, 0.95f);
  auto color = [&](uint32_t joint) {
    return settings.overlay && frame.has_lossy ? heat_color(frame.joint_error[joint], settings.heat_threshold)
                                               : plain;
  };
  bone_vertices_.clear();
  auto vertex = [&](const glm::vec3& p, const glm::vec3& n, const glm::vec3& c) {
    bone_vertices_.insert(bone_vertices_.end(), {p.x, p.y, p.z, n.x, n.y, n.z, c.x, c.y, c.z});
  };
  // An octahedral stick per bone, thick end at the parent, each end coloured by its own joint's error.
  for (uint32_t j = 0; j < skeleton.joint_count(); ++j) {
    const int32_t p = skeleton.parents[j];
    if (p < 0) continue;
    const glm::vec3 a = to_glm(object[size_t(p)].translation), b = to_glm(object[j].translation);
    const float length = glm::length(b - a);
    if (length < 1e-3f * height) continue;
    const glm::vec3 d = (b - a) / length;
    const glm::vec3 helper = std::fabs(d.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 u = glm::normalize(glm::cross(helper, d)), v = glm::cross(d, u);
    // Bones of joints no vertex follows (rig controls, IK targets) are drawn half as thick.
    const float w = std::clamp(0.05f * length, 0.003f * height, 0.01f * height) *
                    (size_t(p) < deforming_.size() && deforming_[size_t(p)] ? 1.0f : 0.5f);
    const glm::vec3 ring_center = a + 0.2f * length * d;
    const glm::vec3 ring[4] = {ring_center + w * u, ring_center + w * v, ring_center - w * u, ring_center - w * v};
    const glm::vec3 ca = color(uint32_t(p)), cb = color(j), cr = glm::mix(ca, cb, 0.2f);
    for (int k = 0; k < 4; ++k) {
      const glm::vec3 &r0 = ring[k], &r1 = ring[(k + 1) % 4];
      const glm::vec3 n0 = glm::normalize(glm::cross(r0 - a, r1 - a)), n1 = glm::normalize(glm::cross(r1 - b, r0 - b));
      vertex(a, n0, ca), vertex(r0, n0, cr), vertex(r1, n0, cr);
      vertex(b, n1, cb), vertex(r1, n1, cr), vertex(r0, n1, cr);
    }
  }
  if (bone_vertices_.empty()) return;
  glBindVertexArray(bone_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, bone_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bone_vertices_.size() * sizeof(float)), bone_vertices_.data(),
               GL_STREAM_DRAW);
  glUseProgram(line_program_);
  glUniformMatrix4fv(uniform(line_program_, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  glUniform3fv(uniform(line_program_, "u_light"), 1, glm::value_ptr(light));
  // X-ray: the sticks show through the mesh but still hide each other.
  glClear(GL_DEPTH_BUFFER_BIT);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(bone_vertices_.size() / 9));
}

glm::mat4 view_projection_for(const OrbitCamera& camera, int width, int height, int inset) {
  const float aspect = float(width) / float(std::max(height, 1));
  const float shift = float(inset) / float(std::max(width, 1));  // NDC x of the uncovered part's centre
  return glm::translate(glm::mat4(1.0f), glm::vec3(shift, 0.0f, 0.0f)) * camera.projection(aspect) * camera.view();
}

void Renderer::draw(const OrbitCamera& camera, int width, int height, int inset, const Skeleton& skeleton,
                    const FrameState& frame, const Bounds& bounds, const DrawSettings& settings) {
  glViewport(0, 0, width, height);
  glClearColor(settings.background.r, settings.background.g, settings.background.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);

  const glm::mat4 view_proj = view_projection_for(camera, width, height, inset);
  const glm::vec3 eye = camera.eye();
  // A key light over the viewer's right shoulder, so the character is always lit from the front.
  const glm::mat4 view = camera.view();
  const glm::vec3 right(view[0][0], view[1][0], view[2][0]), up(view[0][1], view[1][1], view[2][1]);
  const glm::vec3 light = glm::normalize(glm::normalize(eye - camera.target) + 0.9f * up + 0.5f * right);

  if (settings.floor) draw_floor(view_proj, camera, bounds);
  if (index_count_ > 0 && !frame.raw_palette.empty()) {
    upload_palettes(frame);
    if (frame.morphed && frame.raw_positions.size() == mesh_->positions.size()) upload_morphs(frame);
    const bool lossy = settings.show == Show::Compressed && frame.has_lossy;
    const glm::vec3 clay(0.78f, 0.74f, 0.68f);
    const int mode = settings.overlay ? 1 : 0;
    draw_mesh(view_proj, eye, light, lossy ? 1 : 0, mode, clay, settings.heat_threshold);
    if (settings.show == Show::Both && frame.has_lossy) {
      // The compressed pose as a ghost: nudged towards the viewer so it wins where the poses agree.
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(-1.0f, -1.0f);
      draw_mesh(view_proj, eye, light, 1, 2, glm::vec3(0.45f, 0.75f, 1.0f), settings.heat_threshold);
      glDisable(GL_POLYGON_OFFSET_FILL);
      glDepthMask(GL_TRUE);
      glDisable(GL_BLEND);
    }
    if (settings.bones) draw_bones(view_proj, light, skeleton, frame, bounds, settings, lossy);
  }
  glBindVertexArray(0);
  glUseProgram(0);
}

RenderTarget::RenderTarget(int width, int height, int samples) : width_(width), height_(height) {
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &color_);
  glGenRenderbuffers(1, &depth_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("offscreen framebuffer incomplete");
  glGenFramebuffers(1, &resolve_fbo_);
  glGenRenderbuffers(1, &resolve_color_);
  glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
  glBindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("resolve framebuffer incomplete");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

RenderTarget::~RenderTarget() {
  const GLuint fbos[] = {fbo_, resolve_fbo_};
  glDeleteFramebuffers(2, fbos);
  const GLuint rbs[] = {color_, depth_, resolve_color_};
  glDeleteRenderbuffers(3, rbs);
}

void RenderTarget::bind() { glBindFramebuffer(GL_FRAMEBUFFER, fbo_); }

void RenderTarget::read(std::vector<uint8_t>& rgba) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  read_pixels(width_, height_, rgba);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void read_pixels(int width, int height, std::vector<uint8_t>& rgba) {
  const size_t row = size_t(width) * 4;
  std::vector<uint8_t> flipped(row * size_t(height));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
  rgba.resize(flipped.size());
  for (int y = 0; y < height; ++y)  // GL's first row is the bottom one
    std::copy_n(&flipped[size_t(height - 1 - y) * row], row, &rgba[size_t(y) * row]);
}

}  // namespace animz::view
