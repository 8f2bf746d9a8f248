// glTF 2.0 (.gltf with external or data-URI buffers, .glb) through tinygltf. The skeleton is every skin's joints
// and their ancestors; each animation is resampled uniformly into a Clip; the skinned mesh is merged for the
// viewer and the mesh error metric. Every index and byte range in the file is checked before it is used.
#include <animz/compression/import.h>

#include "file_io.h"
#include "gltf_model.h"

#include <tiny_gltf.h>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace animz::offline {
namespace {

constexpr uint64_t kMaxSamples = uint64_t(1) << 26;  // frames x joints of one clip
constexpr size_t kMaxJoints = 65535;                 // SkinnedMesh joint indices are 16-bit
constexpr float kDefaultRate = 30.0f;

// Whole numbers in full (a count of 1000000000000 reads better than 1e+12), others to 10 digits.
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, v == std::floor(v) && std::fabs(v) < 1e15 ? "%.0f" : "%.10g", v);
  return buf;
}

// Skips image decoding: only geometry and animation matter here.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "an unknown type";
  }
}

size_t component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

double load_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// One line of at most kMaxMessage characters from a loader's message: newlines joined with "; ", a data URI
// cut to its media type and length (tinygltf echoes whole base64 payloads), the rest cut with "...".
constexpr size_t kMaxMessage = 300;
std::string one_line(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size() && out.size() <= kMaxMessage;) {
    if (text.compare(i, 5, "data:") == 0) {
      size_t end = i;
      while (end < text.size() && text[end] != ' ' && text[end] != '\'' && text[end] != '"' && text[end] != '\n') ++end;
      const size_t comma = text.find(',', i);
      const std::string media = text.substr(i, std::min(comma < end ? comma : end, i + 60) - i);
      out += media + ",<" + std::to_string(end - i) + " characters>";
      i = end;
      continue;
    }
    const char c = text[i++];
    if (c == '\n' || c == '\r') {
      while (!out.empty() && out.back() == ' ') out.pop_back();
      if (!out.empty() && i < text.size() && out.back() != ';') out += "; ";
    } else {
      out += (static_cast<unsigned char>(c) < 0x20 ? ' ' : c);
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  if (out.size() > kMaxMessage) out = out.substr(0, kMaxMessage) + "...";
  return out;
}

// tinygltf's file access for external buffers and images: only files inside the glTF's own folder or a folder
// the caller names (ImportOptions::resource_folders), after resolving "..", and symlinks; regular files only,
// read by the one bounded reader. A refused URI is remembered for one clear message.
class ExternalFiles {
 public:
  ExternalFiles(const std::string& gltf, const std::vector<std::string>& extra) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path folder = fs::path(gltf).has_parent_path() ? fs::path(gltf).parent_path() : fs::path(".");
    base_ = folder.string();
    add_root(folder);
    for (const std::string& f : extra) add_root(f);
  }
  const std::string& base() const { return base_; }
  const std::string& refused() const { return refused_; }

  static bool exists(const std::string& path, void* self) { return static_cast<ExternalFiles*>(self)->allowed(path); }
  static std::string expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion
  static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* self) {
    if (!static_cast<ExternalFiles*>(self)->allowed(path)) return false;
    try {
      const std::string bytes = read_text_file(path);
      out->assign(bytes.begin(), bytes.end());
      return true;
    } catch (const Error& e) {
      if (err) *err = e.what();
      return false;
    }
  }
  static bool write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

 private:
  bool allowed(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path real = fs::weakly_canonical(fs::path(path), ec).lexically_normal();
    if (ec) return false;
    for (const fs::path& root : roots_) {
      const auto [r, p] = std::mismatch(root.begin(), root.end(), real.begin(), real.end());
      if (r == root.end()) return fs::exists(real, ec);
    }
    if (refused_.empty() && fs::exists(real, ec))  // (tinygltf also tries the URI against the working folder)
      refused_ = "external file '" + one_line(path) + "' is outside the glTF's folder " + roots_[0].string() +
                 " (resolved to " + one_line(real.string()) + "): refused";
    return false;
  }

  void add_root(const std::filesystem::path& folder) {
    std::error_code ec;
    std::filesystem::path root = std::filesystem::weakly_canonical(folder, ec).lexically_normal();
    if (root.filename().empty() && root.has_parent_path() && root != root.root_path()) root = root.parent_path();
    roots_.push_back(root);  // "a/b/" -> "a/b": no empty last component to match
  }

  std::string base_, refused_;
  std::vector<std::filesystem::path> roots_;
};

class Gltf {
 public:
  Gltf(const std::string& path, const tinygltf::Model& model) : path_(path), m_(model) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }

  // An accessor's components as doubles, count * components of type, bounds-checked, sparse applied.
  std::vector<double> read(int index, int type, const std::string& what) const {
    if (index < 0 || size_t(index) >= m_.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = m_.accessors[size_t(index)];
    const std::string where = what + ": accessor " + std::to_string(index);
    if (a.type != type) fail(where + " is " + type_name(a.type) + ", expected " + type_name(type));
    const size_t width = size_t(tinygltf::GetNumComponentsInType(uint32_t(type)));
    const size_t csize = component_size(a.componentType);
    if (csize == 0) fail(where + ": unknown component type " + std::to_string(a.componentType));
    const size_t elem = width * csize;
    std::vector<double> out;
    if (a.bufferView >= 0) {
      const auto [data, stride] = view(a.bufferView, a.byteOffset, a.count, elem, where);
      out.resize(a.count * width);
      for (size_t i = 0; i < a.count; ++i)
        for (size_t c = 0; c < width; ++c)
          out[i * width + c] = load_component(data + i * stride + c * csize, a.componentType, a.normalized);
    } else {
      // No data: zeros, unless sparse fills some in. Bound the count, which nothing in the file backs.
      if (a.count > std::max(total_buffer_bytes(), size_t(1) << 20))
        fail(where + ": " + std::to_string(a.count) + " elements without data");
      out.assign(a.count * width, 0.0);
    }
    if (a.sparse.isSparse) {
      const size_t n = size_t(std::max(a.sparse.count, 0));
      if (a.sparse.count < 1 || n > a.count)
        fail(where + ": sparse count " + std::to_string(a.sparse.count) + " is out of range");
      const size_t isize = component_size(a.sparse.indices.componentType);
      if (isize == 0 || a.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(where + ": sparse indices have component type " + std::to_string(a.sparse.indices.componentType));
      if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
        fail(where + ": negative sparse byte offset");
      const auto idx =
          view(a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), n, isize, where + " sparse indices");
      const auto val =
          view(a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n, elem, where + " sparse values");
      for (size_t k = 0; k < n; ++k) {
        const double i = load_component(idx.first + k * isize, a.sparse.indices.componentType, false);
        if (!(i >= 0 && i < double(a.count))) fail(where + ": sparse index " + num(i) + " is out of range");
        for (size_t c = 0; c < width; ++c)
          out[size_t(i) * width + c] = load_component(val.first + k * elem + c * csize, a.componentType, a.normalized);
      }
    }
    for (double v : out)
      if (!std::isfinite(v)) fail(where + " holds NaN or infinite values");
    return out;
  }

  size_t count(int index) const { return m_.accessors[size_t(index)].count; }

 private:
  // The start and stride of count elements of elem bytes at offset in a buffer view, all within its buffer.
  std::pair<const unsigned char*, size_t> view(int index, size_t offset, size_t count, size_t elem,
                                               const std::string& where) const {
    if (index < 0 || size_t(index) >= m_.bufferViews.size())
      fail(where + ": buffer view " + std::to_string(index) + " does not exist");
    const tinygltf::BufferView& v = m_.bufferViews[size_t(index)];
    if (v.buffer < 0 || size_t(v.buffer) >= m_.buffers.size())
      fail(where + ": buffer view " + std::to_string(index) + " names buffer " + std::to_string(v.buffer) +
           ", which does not exist");
    const std::vector<unsigned char>& data = m_.buffers[size_t(v.buffer)].data;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      fail(where + ": buffer view " + std::to_string(index) + " (bytes " + std::to_string(v.byteOffset) + " + " +
           std::to_string(v.byteLength) + ") runs past the end of its " + std::to_string(data.size()) + "-byte buffer");
    const size_t stride = v.byteStride ? v.byteStride : elem;
    if (stride < elem)
      fail(where + ": byte stride " + std::to_string(stride) + " is less than an element's " + std::to_string(elem) +
           " bytes");
    // Divided rather than multiplied out, so that no count or stride in the file can overflow the bound.
    if (count > 0 &&
        (offset > v.byteLength || elem > v.byteLength - offset || count - 1 > (v.byteLength - offset - elem) / stride))
      fail(where + ": " + std::to_string(count) + " elements at offset " + std::to_string(offset) +
           " run past the end of buffer view " + std::to_string(index) + " (" + std::to_string(v.byteLength) +
           " bytes)");
    return {data.data() + v.byteOffset + offset, stride};
  }

  size_t total_buffer_bytes() const {
    size_t n = 0;
    for (const tinygltf::Buffer& b : m_.buffers) n += b.data.size();
    return n;
  }

  std::string path_;
  const tinygltf::Model& m_;
};

struct Trs {
  glm::dvec3 t{0.0};
  glm::dquat r{1.0, 0.0, 0.0, 0.0};  // glm's constructor order is (w, x, y, z)
  glm::dvec3 s{1.0};
};

glm::dmat4 to_matrix(const Trs& x) {
  return glm::translate(glm::dmat4(1.0), x.t) * glm::mat4_cast(x.r) * glm::scale(glm::dmat4(1.0), x.s);
}

Transform to_transform(const Trs& x) {
  return {{float(x.r.x), float(x.r.y), float(x.r.z), float(x.r.w)},
          {float(x.t.x), float(x.t.y), float(x.t.z)},
          {float(x.s.x), float(x.s.y), float(x.s.z)}};
}

// A glTF quaternion (x, y, z, w), normalised.
glm::dquat load_quat(const double* q) { return glm::normalize(glm::dquat(q[3], q[0], q[1], q[2])); }

double quat_length(const double* q) { return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]); }

glm::dquat slerp_shortest(glm::dquat a, glm::dquat b, double s) {
  double d = glm::dot(a, b);
  if (d < 0.0) b = -b, d = -d;
  if (d > 0.9995) return glm::normalize(a + (b - a) * s);  // sin(angle) ~ 0: lerp is exact enough
  const double angle = std::acos(d);
  const double sa = std::sin(angle);
  return a * (std::sin((1.0 - s) * angle) / sa) + b * (std::sin(s * angle) / sa);
}

struct ChannelData {
  size_t joint;  // kWeights: the clip's first scalar track of this node's morph targets
  enum Path { kTranslation, kRotation, kScale, kWeights } path;
  size_t width = 3;  // values per key: 3, 4 for rotations, the morph target count for weights
  enum Interp { kLinear, kStep, kCubic } interp;
  const std::vector<double>* times;
  std::vector<double> values;  // width per key, or 3 * width per key for CUBICSPLINE (in-tangent, value, out)
  std::string where;
};

class Importer {
 public:
  Importer(const std::string& path, const tinygltf::Model& model, const ImportOptions& options)
      : path_(path), m_(model), g_(path, model), options_(options) {}

  Import run() {
    check_extensions();
    build_graph();
    build_skeleton();
    for (size_t a = 0; a < m_.animations.size(); ++a) out_.clips.push_back(animation(a));
    if (m_.animations.empty()) out_.notes.push_back(path_ + ": the file has no animations, so no clips");
    load_mesh();
    if (out_.mesh) out_.mesh_skeleton = skeleton_;
    load_morph_mesh();
    out_.joint_nodes = node_of_joint_;
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw Error(path_ + ": " + what); }
  void note(const std::string& what) { out_.notes.push_back(path_ + ": " + what); }

  std::string node_label(int node) const {
    const std::string& name = m_.nodes[size_t(node)].name;
    return "node " + std::to_string(node) + (name.empty() ? std::string() : " '" + name + "'");
  }

  void check_extensions() {
    for (const std::string& e : m_.extensionsRequired) {
      if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression" || e == "KHR_animation_pointer")
        fail("requires extension " + e + ", which this importer does not support");
      if (e != "KHR_mesh_quantization") note("required extension " + e + " is ignored (it does not change the motion)");
    }
  }

  void build_graph() {
    const size_t n = m_.nodes.size();
    parent_.assign(n, -1);
    trs_.assign(n, std::nullopt);
    for (size_t i = 0; i < n; ++i)
      for (int c : m_.nodes[i].children) {
        if (c < 0 || size_t(c) >= n) fail(node_label(int(i)) + ": child " + std::to_string(c) + " does not exist");
        if (parent_[size_t(c)] >= 0)
          fail(node_label(c) + " has two parents (" + std::to_string(parent_[size_t(c)]) + " and " + std::to_string(i) +
               ")");
        parent_[size_t(c)] = int(i);
      }
    // With one parent each, a node is on a cycle when its chain of parents is longer than the node count.
    std::vector<uint8_t> reaches_root(n, 0);
    for (size_t i = 0; i < n; ++i) {
      size_t steps = 0;
      std::vector<int> chain;
      for (int k = int(i); k >= 0 && !reaches_root[size_t(k)]; k = parent_[size_t(k)]) {
        if (++steps > n) fail(node_label(int(i)) + " is on a cycle of parents and children");
        chain.push_back(k);
      }
      for (int k : chain) reaches_root[size_t(k)] = 1;
    }
  }

  // A node's local transform, decomposed once (its notes too).
  const Trs& node_trs(int index) {
    std::optional<Trs>& cached = trs_[size_t(index)];
    if (!cached) cached = decompose(index);
    return *cached;
  }

  Trs decompose(int index) {
    const tinygltf::Node& node = m_.nodes[size_t(index)];
    const std::string where = node_label(index);
    Trs x;
    auto finite = [&](const std::vector<double>& v, const char* what) {
      for (double d : v)
        if (!std::isfinite(d)) fail(where + ": " + what + " holds NaN or infinite values");
    };
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16)
        fail(where + ": matrix has " + std::to_string(node.matrix.size()) + " numbers, not 16");
      finite(node.matrix, "matrix");
      const glm::dmat4 mat = glm::make_mat4(node.matrix.data());
      x.t = glm::dvec3(mat[3]);
      glm::dmat3 r(mat);
      x.s = {glm::length(r[0]), glm::length(r[1]), glm::length(r[2])};
      if (glm::determinant(r) < 0.0) x.s.x = -x.s.x;
      bool degenerate = false;
      for (int c = 0; c < 3; ++c) {
        if (std::fabs(x.s[c]) < 1e-12) {
          degenerate = true;
          break;
        }
        r[c] /= x.s[c];
      }
      if (!degenerate) x.r = glm::normalize(glm::quat_cast(r));
      const double shear =
          std::max({std::fabs(glm::dot(r[0], r[1])), std::fabs(glm::dot(r[1], r[2])), std::fabs(glm::dot(r[0], r[2]))});
      if (degenerate || shear > 1e-4 || mat[0][3] != 0.0 || mat[1][3] != 0.0 || mat[2][3] != 0.0 || mat[3][3] != 1.0)
        note(where + ": its matrix is not a rotation, translation and scale; the closest such transform is used");
      return x;
    }
    if (!node.translation.empty()) {
      if (node.translation.size() != 3) fail(where + ": translation does not have 3 numbers");
      finite(node.translation, "translation");
      x.t = {node.translation[0], node.translation[1], node.translation[2]};
    }
    if (!node.rotation.empty()) {
      if (node.rotation.size() != 4) fail(where + ": rotation does not have 4 numbers");
      finite(node.rotation, "rotation");
      if (quat_length(node.rotation.data()) < 1e-6) fail(where + ": rotation is a zero quaternion");
      x.r = load_quat(node.rotation.data());
    }
    if (!node.scale.empty()) {
      if (node.scale.size() != 3) fail(where + ": scale does not have 3 numbers");
      finite(node.scale, "scale");
      x.s = {node.scale[0], node.scale[1], node.scale[2]};
    }
    return x;
  }

  void build_skeleton() {
    const size_t n = m_.nodes.size();
    std::vector<uint8_t> in_skeleton(n, 0);
    if (m_.skins.empty()) {
      // Node animation (props, doors, cameras): the skeleton is every node an animation moves, and its
      // ancestors, so that the clip plays in the file's own hierarchy.
      size_t moved = 0, weights = 0;
      for (const tinygltf::Animation& anim : m_.animations)
        for (const tinygltf::AnimationChannel& ch : anim.channels) {
          if (ch.target_node < 0 || size_t(ch.target_node) >= n) continue;  // reported with the animation
          weights += ch.target_path == "weights";
          if (ch.target_path != "translation" && ch.target_path != "rotation" && ch.target_path != "scale") continue;
          moved += !in_skeleton[size_t(ch.target_node)];
          for (int k = ch.target_node; k >= 0 && !in_skeleton[size_t(k)]; k = parent_[size_t(k)]) in_skeleton[size_t(k)] = 1;
        }
      if (moved == 0 && weights > 0) {
        note("the file has no skin and its animations move no node: clips of morph target weights only (no joint)");
        joint_of_node_.assign(n, -1);
        return;
      }
      if (moved == 0)
        fail(m_.animations.empty() ? "the file has no skin and no animation: nothing to import"
                                   : "the file has no skin and its animations move no node: nothing to import");
      note("the file has no skin: the skeleton is the " + std::to_string(moved) +
           " node(s) its animations move and their ancestors (node animation)");
    }
    for (size_t s = 0; s < m_.skins.size(); ++s) {
      const tinygltf::Skin& skin = m_.skins[s];
      if (skin.joints.empty()) fail("skin " + std::to_string(s) + " has no joints");
      for (int j : skin.joints) {
        if (j < 0 || size_t(j) >= n)
          fail("skin " + std::to_string(s) + ": joint node " + std::to_string(j) + " does not exist");
        for (int k = j; k >= 0 && !in_skeleton[size_t(k)]; k = parent_[size_t(k)]) in_skeleton[size_t(k)] = 1;
      }
    }
    // Depth-first from the roots in node order: parents come before children, siblings keep their order.
    joint_of_node_.assign(n, -1);
    std::vector<int> stack;
    for (size_t r = 0; r < n; ++r) {
      if (!in_skeleton[r] || parent_[r] >= 0) continue;
      stack.push_back(int(r));
      while (!stack.empty()) {
        const int node = stack.back();
        stack.pop_back();
        joint_of_node_[size_t(node)] = int32_t(node_of_joint_.size());
        node_of_joint_.push_back(node);
        const std::vector<int>& children = m_.nodes[size_t(node)].children;
        for (auto c = children.rbegin(); c != children.rend(); ++c)
          if (in_skeleton[size_t(*c)]) stack.push_back(*c);
      }
    }
    if (node_of_joint_.size() > kMaxJoints)
      fail("the skeleton has " + std::to_string(node_of_joint_.size()) + " joints, more than " +
           std::to_string(kMaxJoints));
    std::map<std::string, int> used;
    for (int node : node_of_joint_) {
      const std::string& given = m_.nodes[size_t(node)].name;
      std::string name = given.empty() ? "node_" + std::to_string(node) : given;
      if (used.count(name)) {
        note(node_label(node) + ": its name is taken by node " + std::to_string(used[name]) + "; the joint is named '" +
             name + "_" + std::to_string(node) + "'");
        name += "_" + std::to_string(node);
      }
      used[name] = node;
      const int p = parent_[size_t(node)];
      skeleton_.names.push_back(name);
      skeleton_.parents.push_back(p < 0 ? -1 : joint_of_node_[size_t(p)]);
      const Trs x = node_trs(node);
      rest_.push_back(x);
      skeleton_.rest.push_back(to_transform(x));
    }
    validate(skeleton_, path_);
  }

  const std::vector<double>& times(int accessor, const std::string& where) {
    auto it = times_.find(accessor);
    if (it != times_.end()) return it->second;
    std::vector<double> t = g_.read(accessor, TINYGLTF_TYPE_SCALAR, where + " input");
    if (t.empty()) fail(where + ": the sampler has no keyframes");
    for (size_t k = 1; k < t.size(); ++k)
      if (t[k] < t[k - 1])
        fail(where + ": keyframe times decrease at key " + std::to_string(k) + " (" + num(t[k]) + " s after " +
             num(t[k - 1]) + " s)");
    return times_.emplace(accessor, std::move(t)).first->second;
  }

  // The common spacing of all key times when they lie on one uniform grid, else 0.
  static double uniform_spacing(std::vector<double> all) {
    std::sort(all.begin(), all.end());
    // Key times are float32: allow each its rounding on top of the relative tolerance.
    auto slop = [](double t) { return 4.0 * 1.2e-7 * std::fabs(t); };
    std::vector<double> keys;
    for (double t : all)
      if (keys.empty() || t - keys.back() > slop(t)) keys.push_back(t);
    if (keys.size() < 2) return 0.0;
    const double dt = (keys.back() - keys.front()) / double(keys.size() - 1);
    for (size_t k = 0; k < keys.size(); ++k)
      if (std::fabs(keys[k] - (keys.front() + double(k) * dt)) > 1e-4 * dt + slop(keys[k])) return 0.0;
    return dt;
  }

  Clip animation(size_t index) {
    const tinygltf::Animation& anim = m_.animations[index];
    Clip clip;
    clip.name = anim.name.empty() ? "animation" + std::to_string(index) : anim.name;
    const std::string label = "animation '" + clip.name + "'";
    clip.skeleton = skeleton_;
    const size_t n = skeleton_.joint_count();

    std::vector<ChannelData> channels;
    std::map<std::pair<size_t, int>, size_t> seen;  // (joint, path) -> channel index, for duplicates
    size_t weights = 0;
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      const std::string where = label + " channel " + std::to_string(c);
      if (ch.target_node < 0) {
        note(where + " has no target node: ignored");
        continue;
      }
      if (size_t(ch.target_node) >= m_.nodes.size())
        fail(where + ": target node " + std::to_string(ch.target_node) + " does not exist");
      ChannelData d;
      if (ch.target_path == "translation")
        d.path = ChannelData::kTranslation;
      else if (ch.target_path == "rotation")
        d.path = ChannelData::kRotation;
      else if (ch.target_path == "scale")
        d.path = ChannelData::kScale;
      else if (ch.target_path == "weights") {
        d.path = ChannelData::kWeights;
      } else {
        note(where + ": target path '" + ch.target_path + "' is not supported: ignored");
        continue;
      }
      const int32_t joint = d.path == ChannelData::kWeights ? morph_tracks(ch.target_node, where, clip) : joint_of_node_[size_t(ch.target_node)];
      if (d.path == ChannelData::kWeights && joint >= 0) ++weights;
      if (joint < 0 && d.path == ChannelData::kWeights) continue;  // morph_tracks noted why
      if (joint < 0) {
        note(where + " animates " + node_label(ch.target_node) + ", which is not in the skeleton: ignored");
        continue;
      }
      d.joint = size_t(joint);
      if (!seen.emplace(std::make_pair(d.joint, int(d.path)), c).second) {
        note(where + " animates the same " + ch.target_path + " of " + node_label(ch.target_node) +
             " as an earlier channel: ignored");
        continue;
      }
      if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
        fail(where + ": sampler " + std::to_string(ch.sampler) + " does not exist");
      const tinygltf::AnimationSampler& s = anim.samplers[size_t(ch.sampler)];
      if (s.interpolation.empty() || s.interpolation == "LINEAR")
        d.interp = ChannelData::kLinear;
      else if (s.interpolation == "STEP")
        d.interp = ChannelData::kStep;
      else if (s.interpolation == "CUBICSPLINE")
        d.interp = ChannelData::kCubic;
      else
        fail(where + ": unknown interpolation '" + s.interpolation + "'");
      d.where = where;
      d.times = &times(s.input, where);
      const int type = d.path == ChannelData::kRotation ? TINYGLTF_TYPE_VEC4
                       : d.path == ChannelData::kWeights ? TINYGLTF_TYPE_SCALAR : TINYGLTF_TYPE_VEC3;
      d.values = g_.read(s.output, type, where + " output");
      d.width = d.path == ChannelData::kRotation ? 4 : d.path == ChannelData::kWeights ? morph_targets(ch.target_node) : 3;
      const size_t per_key = d.interp == ChannelData::kCubic ? 3 : 1;
      const size_t keys = d.times->size();
      if (d.values.size() / (d.path == ChannelData::kWeights ? d.width : size_t(tinygltf::GetNumComponentsInType(uint32_t(type)))) != keys * per_key ||
          d.values.size() % (d.path == ChannelData::kWeights ? d.width : 1) != 0)
        fail(where + ": " + std::to_string(g_.count(s.output)) + " output values for " + std::to_string(keys) +
             " keyframes" + (per_key == 3 ? " (CUBICSPLINE needs 3 per keyframe)" : ""));
      if (d.path == ChannelData::kRotation)
        for (size_t k = 0; k < keys; ++k)
          if (quat_length(&d.values[(k * per_key + (per_key == 3 ? 1 : 0)) * 4]) < 1e-6)
            fail(where + ": keyframe " + std::to_string(k) + " is a zero quaternion");
      channels.push_back(std::move(d));
    }
    if (weights) note(label + ": " + std::to_string(weights) + " morph target weight channel(s), as scalar tracks");

    double t0 = 0.0, t1 = 0.0;
    std::vector<double> all;
    for (const ChannelData& d : channels) all.insert(all.end(), d.times->begin(), d.times->end());
    if (!all.empty()) {
      t0 = *std::min_element(all.begin(), all.end());
      t1 = *std::max_element(all.begin(), all.end());
    } else {
      note(label + " animates no joint of the skeleton: one frame of the rest pose");
    }
    double rate = options_.sample_rate;
    if (rate != 0.0)
      if (const std::string why = sample_rate_problem(rate); !why.empty()) fail("ImportOptions::sample_rate: " + why);
    if (const std::string why = duration_problem(t1 - t0); !why.empty())
      fail(label + ": keyframes from " + num(t0) + " s to " + num(t1) + " s: " + why);
    if (rate == 0.0) {
      const double dt = all.empty() ? 0.0 : uniform_spacing(all);
      rate = dt > 0.0 ? 1.0 / dt : kDefaultRate;
      if (rate >= 1.0 && std::fabs(rate - std::round(rate)) <= 1e-3) rate = std::round(rate);
      if (dt > 0.0) {
        if (const std::string why = sample_rate_problem(rate); !why.empty())
          fail(label + ": keyframes " + num(dt) + " s apart: " + why);
        note(label + ": " + num(rate) + " Hz, the spacing of its keyframes");
      } else if (t1 > t0) {
        note(label + ": keyframes not uniformly spaced, resampled at " + num(rate) + " Hz");
      }
    }
    if (t0 != 0.0) note(label + " starts at " + num(t0) + " s; its first frame is there");
    clip.start_time = t0;  // kept in the file, so decompress can restore the source's timeline
    const double frames = std::round((t1 - t0) * rate) + 1.0;
    if (!(frames * double(n + clip.scalars.size()) <= double(kMaxSamples)))
      fail(label + ": " + num(t1 - t0) + " s at " + num(rate) + " Hz is " + num(frames) + " frames of " +
           std::to_string(n) + " joints, more than the limit of " + std::to_string(kMaxSamples) + " samples");
    clip.sample_rate = float(rate);
    clip.frame_count = uint32_t(frames);
    clip.samples.resize(size_t(clip.frame_count) * n);
    for (uint32_t f = 0; f < clip.frame_count; ++f)
      std::copy(skeleton_.rest.begin(), skeleton_.rest.end(), clip.samples.begin() + std::ptrdiff_t(size_t(f) * n));
    for (ScalarTrack& t : clip.scalars) t.values.assign(size_t(clip.frame_count), 0.0f);
    for (const ChannelData& d : channels) sample(d, t0, rate, clip);
    clip.joint_error = default_joint_error(clip.skeleton, options_.high_accuracy);
    validate(clip, path_ + ": " + label);
    return clip;
  }

  // Evaluates one channel at every frame time t0 + i / rate (glTF 2.0 appendix: LINEAR slerps rotations,
  // CUBICSPLINE is a Hermite spline with tangents scaled by the key interval).
  void sample(const ChannelData& d, double t0, double rate, Clip& clip) const {
    const std::vector<double>& t = *d.times;
    const size_t width = d.width;
    const size_t per_key = d.interp == ChannelData::kCubic ? 3 : 1;
    const size_t value_at = d.interp == ChannelData::kCubic ? 1 : 0;
    auto value = [&](size_t key, size_t part) { return &d.values[(key * per_key + part) * width]; };
    const size_t n = clip.joint_count();
    size_t k = 0;
    for (uint32_t f = 0; f < clip.frame_count; ++f) {
      const double time = t0 + double(f) / rate;
      // Frame times within float rounding of a key time are that key: STEP must not fall to the previous key.
      const double eps = 1e-6 + std::fabs(time) * 1e-6;
      while (k + 1 < t.size() && t[k + 1] <= time + eps) ++k;
      double out_small[4];
      std::vector<double> out_wide(width > 4 ? width : 0);
      double* out = width > 4 ? out_wide.data() : out_small;
      if (k + 1 == t.size() || time <= t[k] + eps || d.interp == ChannelData::kStep) {
        std::copy_n(value(k, value_at), width, out);
      } else {
        const double td = t[k + 1] - t[k];
        const double s = (time - t[k]) / td;
        if (d.interp == ChannelData::kLinear) {
          if (d.path == ChannelData::kRotation) {
            const glm::dquat q = slerp_shortest(load_quat(value(k, 0)), load_quat(value(k + 1, 0)), s);
            out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
          } else {
            for (size_t c = 0; c < width; ++c) out[c] = value(k, 0)[c] + (value(k + 1, 0)[c] - value(k, 0)[c]) * s;
          }
        } else {
          const double s2 = s * s, s3 = s2 * s;
          const double h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s) * td, h01 = -2 * s3 + 3 * s2,
                       h11 = (s3 - s2) * td;
          for (size_t c = 0; c < width; ++c)
            out[c] = h00 * value(k, 1)[c] + h10 * value(k, 2)[c] + h01 * value(k + 1, 1)[c] + h11 * value(k + 1, 0)[c];
        }
      }
      if (d.path == ChannelData::kWeights) {  // one scalar track per morph target
        for (size_t c = 0; c < width; ++c) clip.scalars[d.joint + c].values[f] = float(out[c]);
        continue;
      }
      Transform& x = clip.samples[size_t(f) * n + d.joint];
      if (d.path == ChannelData::kRotation) {
        const double len = quat_length(out);
        if (!(len > 1e-9))
          fail(d.where + ": the rotation at frame " + std::to_string(f) + " interpolates to a zero quaternion");
        x.rotation = {float(out[0] / len), float(out[1] / len), float(out[2] / len), float(out[3] / len)};
      } else if (d.path == ChannelData::kTranslation) {
        x.translation = {float(out[0]), float(out[1]), float(out[2])};
      } else {
        x.scale = {float(out[0]), float(out[1]), float(out[2])};
      }
    }
  }

  // Morph targets of a node's mesh (its first primitive's), 0 without a mesh.
  size_t morph_targets(int node) const { return gltf::morph_track_names(m_, node).size(); }

  // Adds one 1-component scalar track per morph target of the node's mesh to the clip (gltf::morph_track_names).
  // Returns the first track's index, or -1 (noted) when the node has no morph targets.
  int32_t morph_tracks(int node, const std::string& where, Clip& clip) {
    const std::vector<std::string> names = gltf::morph_track_names(m_, node);
    if (names.empty()) {
      note(where + " is a morph target weight channel of " + node_label(node) + ", which has no morph targets: ignored");
      return -1;
    }
    for (size_t k = 0; k < clip.scalars.size(); ++k)  // a second channel of the same node: the same tracks
      if (clip.scalars[k].name == names[0]) return int32_t(k);
    const int32_t first = int32_t(clip.scalars.size());
    for (const std::string& name : names) {
      ScalarTrack t;
      t.name = name;
      clip.scalars.push_back(std::move(t));
    }
    return first;
  }

  // Joint node -> skeleton joint, through a skin's joint list.
  std::vector<int32_t> skin_to_skeleton(const tinygltf::Skin& skin) const {
    std::vector<int32_t> map;
    for (int node : skin.joints) map.push_back(joint_of_node_[size_t(node)]);
    return map;
  }

  std::vector<glm::dmat4> inverse_binds(size_t s) {
    const tinygltf::Skin& skin = m_.skins[s];
    std::vector<glm::dmat4> out(skin.joints.size(), glm::dmat4(1.0));
    if (skin.inverseBindMatrices < 0) return out;
    const std::string where = "skin " + std::to_string(s) + " inverseBindMatrices";
    const std::vector<double> m = g_.read(skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4, where);
    if (m.size() / 16 < skin.joints.size())
      fail(where + ": " + std::to_string(m.size() / 16) + " matrices for " + std::to_string(skin.joints.size()) +
           " joints");
    for (size_t j = 0; j < out.size(); ++j) out[j] = glm::make_mat4(&m[j * 16]);
    return out;
  }

  // glTF skins a vertex v as sum(weight * joint_world * inverse_bind * v); the node holding the mesh does not
  // move it. When the rest pose is the bind pose, joint_world * inverse_bind is one matrix B for every joint
  // (a Y-up root, say): positions become B v and inverse_bind absorbs B^-1, which skins identically and puts
  // the unskinned mesh where the skeleton's rest pose is. Otherwise (Castle Game Engine's exports pose their
  // nodes) positions and inverse_bind stay as the file has them.
  // The skeleton joint of the nearest node at or above `node` that is one, or -1.
  int32_t nearest_joint(int node) const {
    int k = node;
    while (k >= 0 && joint_of_node_[size_t(k)] < 0) k = parent_[size_t(k)];
    return k < 0 ? -1 : joint_of_node_[size_t(k)];
  }

  // A node's rest placement in the scene: its transforms from the root down (a mesh node's own transform
  // places a mesh without a skin).
  glm::dmat4 rest_placement(int node) {
    glm::dmat4 placed(1.0);
    for (int a = node; a >= 0; a = parent_[size_t(a)]) placed = to_matrix(node_trs(a)) * placed;
    return placed;
  }

  // A file without a skin (node animation): each mesh moves rigidly with the nearest node of the skeleton at or
  // above its own node, as one joint of weight 1 whose inverse bind is that joint's rest pose.
  void load_rigid_meshes() {
    const size_t joints = skeleton_.joint_count();
    std::vector<glm::dmat4> world(joints);
    for (size_t j = 0; j < joints; ++j) {
      const int32_t p = skeleton_.parents[j];
      world[j] = (p < 0 ? glm::dmat4(1.0) : world[size_t(p)]) * to_matrix(rest_[j]);
    }
    SkinnedMesh mesh;
    mesh.inverse_bind.resize(joints);
    for (size_t j = 0; j < joints; ++j) {
      const glm::dmat4 ibm = glm::inverse(world[j]);
      for (int c = 0; c < 16; ++c) mesh.inverse_bind[j][size_t(c)] = float(glm::value_ptr(ibm)[c]);
    }
    for (size_t i = 0; i < m_.nodes.size(); ++i) {
      const tinygltf::Node& node = m_.nodes[i];
      if (node.mesh < 0) continue;
      if (size_t(node.mesh) >= m_.meshes.size())
        fail(node_label(int(i)) + ": mesh " + std::to_string(node.mesh) + " does not exist");
      const int32_t k = nearest_joint(int(i));
      if (k < 0) {
        note(node_label(int(i)) + ": its mesh moves with no animated node: not part of the mesh");
        continue;
      }
      const tinygltf::Mesh& m = m_.meshes[size_t(node.mesh)];
      for (size_t p = 0; p < m.primitives.size(); ++p)
        add_primitive(m.primitives[p], "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p), {},
                      rest_placement(int(i)), mesh, k);
    }
    if (mesh.positions.empty()) return;
    note("the meshes move rigidly with their nodes (no skin)");
    finish_influences(mesh);
    out_.mesh = std::move(mesh);
  }

  // Import::morph_mesh: every node whose mesh has morph targets, placed by its nodes' rest transforms, its
  // targets' deltas moved into object space with it (normal deltas by the normal matrix, scaled as the base
  // normal is when it is normalised). All primitives of a mesh have as many targets (glTF), the first's count.
  void load_morph_mesh() {
    MorphMesh morph;
    morph.mesh.inverse_bind.push_back({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
    for (size_t i = 0; i < m_.nodes.size(); ++i) {
      const tinygltf::Node& node = m_.nodes[i];
      if (node.mesh < 0 || size_t(node.mesh) >= m_.meshes.size() || morph_targets(int(i)) == 0) continue;
      glm::dmat4 placed(1.0);
      for (int a = int(i); a >= 0; a = parent_[size_t(a)]) placed = to_matrix(node_trs(a)) * placed;
      const glm::dmat3 linear(placed), normal_matrix = glm::transpose(glm::inverse(glm::dmat3(placed)));
      const tinygltf::Mesh& m = m_.meshes[size_t(node.mesh)];
      const std::vector<std::string> names = gltf::morph_track_names(m_, int(i));
      const size_t targets = names.size();
      for (size_t p = 0; p < m.primitives.size(); ++p) {
        const tinygltf::Primitive& prim = m.primitives[p];
        const std::string where = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
        if (prim.targets.size() != targets)
          fail(where + ": " + std::to_string(prim.targets.size()) + " morph targets, primitive 0 has " +
               std::to_string(targets));
        const size_t first = morph.mesh.positions.size();
        add_primitive(prim, where, {}, placed, morph.mesh, 0);
        const size_t count = morph.mesh.positions.size() - first;
        if (count == 0) continue;  // skipped (noted)
        const auto nrm = prim.attributes.find("NORMAL");
        const std::vector<double> base_normals =
            nrm == prim.attributes.end() ? std::vector<double>{} : g_.read(nrm->second, TINYGLTF_TYPE_VEC3, where + " NORMAL");
        for (size_t t = 0; t < targets; ++t) {
          const std::string& track = names[t];
          auto found = std::find_if(morph.targets.begin(), morph.targets.end(),
                                    [&](const MorphTarget& x) { return x.track == track; });
          if (found == morph.targets.end()) {
            morph.targets.push_back({track, {}, {}});
            found = morph.targets.end() - 1;
          }
          found->position_deltas.resize(morph.mesh.positions.size(), Vec3{0, 0, 0});
          found->normal_deltas.resize(morph.mesh.positions.size(), Vec3{0, 0, 0});
          auto deltas = [&](const char* name) {
            const auto it = prim.targets[t].find(name);
            if (it == prim.targets[t].end()) return std::vector<double>{};
            std::vector<double> d = g_.read(it->second, TINYGLTF_TYPE_VEC3, where + " target " + std::to_string(t) + " " + name);
            if (d.size() != count * 3)
              fail(where + " target " + std::to_string(t) + " " + name + ": " + std::to_string(d.size() / 3) +
                   " values for " + std::to_string(count) + " vertices");
            return d;
          };
          const std::vector<double> dp = deltas("POSITION"), dn = deltas("NORMAL");
          for (size_t v = 0; v < count; ++v) {
            if (!dp.empty()) {
              const glm::dvec3 d = linear * glm::dvec3(dp[v * 3], dp[v * 3 + 1], dp[v * 3 + 2]);
              found->position_deltas[first + v] = {float(d.x), float(d.y), float(d.z)};
            }
            if (!dn.empty() && !base_normals.empty()) {
              const double len =
                  glm::length(normal_matrix * glm::dvec3(base_normals[v * 3], base_normals[v * 3 + 1], base_normals[v * 3 + 2]));
              const glm::dvec3 d = normal_matrix * glm::dvec3(dn[v * 3], dn[v * 3 + 1], dn[v * 3 + 2]) / (len > 0.0 ? len : 1.0);
              found->normal_deltas[first + v] = {float(d.x), float(d.y), float(d.z)};
            }
          }
        }
      }
    }
    if (morph.mesh.positions.empty() || morph.targets.empty()) return;
    for (MorphTarget& t : morph.targets) {  // targets of nodes added before a later one's vertices
      t.position_deltas.resize(morph.mesh.positions.size(), Vec3{0, 0, 0});
      t.normal_deltas.resize(morph.mesh.positions.size(), Vec3{0, 0, 0});
    }
    out_.morph_mesh = std::move(morph);
  }

  void load_mesh() {
    if (m_.skins.empty()) {
      load_rigid_meshes();
      return;
    }
    int skin = -1;
    std::vector<int> nodes;
    std::vector<std::pair<int, int32_t>> rigid;  // (node, joint): meshes without a skin at or below a joint node
    for (size_t i = 0; i < m_.nodes.size(); ++i) {
      const tinygltf::Node& node = m_.nodes[i];
      if (node.mesh < 0) continue;
      if (size_t(node.mesh) >= m_.meshes.size())
        fail(node_label(int(i)) + ": mesh " + std::to_string(node.mesh) + " does not exist");
      if (node.skin < 0) {
        const int32_t k = nearest_joint(int(i));
        if (k < 0)
          note(node_label(int(i)) + ": its mesh is not skinned and moves with no joint: not part of the mesh");
        else
          rigid.push_back({int(i), k});
        continue;
      }
      if (size_t(node.skin) >= m_.skins.size())
        fail(node_label(int(i)) + ": skin " + std::to_string(node.skin) + " does not exist");
      if (skin < 0) skin = node.skin;
      if (node.skin != skin) {
        note(node_label(int(i)) + ": its mesh uses skin " + std::to_string(node.skin) + ", not skin " +
             std::to_string(skin) + " as the first skinned mesh does: not merged");
        continue;
      }
      nodes.push_back(int(i));
    }
    if (skin < 0) {
      // Skins that no mesh uses: what meshes there are move rigidly with joints, as without a skin.
      if (!rigid.empty()) load_rigid_meshes();
      return;
    }

    const size_t joints = skeleton_.joint_count();
    std::vector<glm::dmat4> world(joints);
    for (size_t j = 0; j < joints; ++j) {
      const int32_t p = skeleton_.parents[j];
      world[j] = (p < 0 ? glm::dmat4(1.0) : world[size_t(p)]) * to_matrix(rest_[j]);
    }
    const std::vector<int32_t> remap = skin_to_skeleton(m_.skins[size_t(skin)]);
    std::vector<glm::dmat4> skin_ibm = inverse_binds(size_t(skin));
    glm::dmat4 b = world[size_t(remap[0])] * skin_ibm[0];
    double spread = 0.0;
    for (size_t j = 1; j < remap.size(); ++j)
      spread = std::max(spread, max_difference(world[size_t(remap[j])] * skin_ibm[j], b));
    if (spread > 1e-4 || !(std::fabs(glm::determinant(b)) > 1e-12)) {
      note("the rest pose (node transforms) is not the bind pose of the inverse bind matrices (they differ by up to " +
           num(spread) + "): positions and inverse_bind are as the file has them; pose the mesh with a clip");
      b = glm::dmat4(1.0);
    } else if (max_difference(b, glm::dmat4(1.0)) > 1e-6) {
      note(
          "the skin's bind space is the skeleton's object space moved by a common transform: positions are moved "
          "into object space and inverse_bind compensates");
    }
    const glm::dmat4 b_inverse = glm::inverse(b);

    SkinnedMesh mesh;
    std::vector<uint8_t> bound(joints, 0);
    std::vector<glm::dmat4> ibm(joints, glm::dmat4(1.0));
    for (size_t j = 0; j < remap.size(); ++j)
      if (!bound[size_t(remap[j])]) bound[size_t(remap[j])] = 1, ibm[size_t(remap[j])] = skin_ibm[j] * b_inverse;
    // Joints only other skins use keep those skins' matrices.
    for (size_t s = 0; s < m_.skins.size(); ++s) {
      if (s == size_t(skin)) continue;
      const std::vector<glm::dmat4> m = inverse_binds(s);
      const std::vector<int32_t> map = skin_to_skeleton(m_.skins[s]);
      for (size_t j = 0; j < map.size(); ++j)
        if (!bound[size_t(map[j])]) bound[size_t(map[j])] = 1, ibm[size_t(map[j])] = m[j];
    }
    // A joint that no skin binds but that carries a rigid mesh: its bind space is its rest pose.
    for (const auto& [node, joint] : rigid)
      if (!bound[size_t(joint)]) bound[size_t(joint)] = 1, ibm[size_t(joint)] = glm::inverse(world[size_t(joint)]);
    mesh.inverse_bind.resize(joints);
    for (size_t j = 0; j < joints; ++j)
      for (int c = 0; c < 16; ++c) mesh.inverse_bind[j][size_t(c)] = float(glm::value_ptr(ibm[j])[c]);

    for (int node : nodes) {
      const tinygltf::Mesh& m = m_.meshes[size_t(m_.nodes[size_t(node)].mesh)];
      for (size_t p = 0; p < m.primitives.size(); ++p)
        add_primitive(m.primitives[p],
                      "mesh " + std::to_string(m_.nodes[size_t(node)].mesh) + " primitive " + std::to_string(p), remap,
                      b, mesh);
    }
    // A mesh without a skin on a joint node or below one moves rigidly with that joint: its vertices, placed
    // relative to the joint at rest, are stored where the joint's inverse bind takes them back there.
    for (const auto& [node, joint] : rigid) {
      const glm::dmat4 w = glm::inverse(ibm[size_t(joint)]) * glm::inverse(world[size_t(joint)]) * rest_placement(node);
      const tinygltf::Mesh& m = m_.meshes[size_t(m_.nodes[size_t(node)].mesh)];
      for (size_t p = 0; p < m.primitives.size(); ++p)
        add_primitive(m.primitives[p],
                      "mesh " + std::to_string(m_.nodes[size_t(node)].mesh) + " primitive " + std::to_string(p), {},
                      w, mesh, joint);
      note(node_label(node) + ": its mesh is not skinned: it moves rigidly with joint '" +
           skeleton_.names[size_t(joint)] + "' and is part of the mesh");
    }
    if (mesh.positions.empty()) {
      note("the skinned meshes have no triangles: no mesh");
      return;
    }
    finish_influences(mesh);
    out_.mesh = std::move(mesh);
  }

  // The full influence lists are kept only when some vertex needs them (SkinnedMesh::influences).
  void finish_influences(SkinnedMesh& mesh) const {
    if (mesh_has_more_than_4_) return;
    mesh.influences = {};
    mesh.influence_first = {};
  }

  static double max_difference(const glm::dmat4& a, const glm::dmat4& b) {
    double d = 0.0;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) d = std::max(d, std::fabs(a[c][r] - b[c][r]));
    return d;
  }

  // rigid >= 0: every vertex bound to that skeleton joint with weight 1 (JOINTS_0 and WEIGHTS_0 not read).
  void add_primitive(const tinygltf::Primitive& prim, const std::string& where, const std::vector<int32_t>& remap,
                     const glm::dmat4& w, SkinnedMesh& mesh, int32_t rigid = -1) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      note(where + ": not triangles (mode " + std::to_string(mode) + "): skipped");
      return;
    }
    auto attribute = [&](const char* name) {
      const auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int pos = attribute("POSITION"), nrm = attribute("NORMAL");
    const int j0 = attribute("JOINTS_0"), w0 = attribute("WEIGHTS_0");
    if (pos < 0 || (rigid < 0 && (j0 < 0 || w0 < 0))) {
      note(where + (rigid < 0 ? ": no POSITION, JOINTS_0 or WEIGHTS_0: skipped" : ": no POSITION: skipped"));
      return;
    }
    std::vector<double> p = g_.read(pos, TINYGLTF_TYPE_VEC3, where + " POSITION");
    const size_t count = p.size() / 3;
    for (size_t v = 0; v < count; ++v) {
      const glm::dvec3 x(w * glm::dvec4(p[v * 3], p[v * 3 + 1], p[v * 3 + 2], 1.0));
      p[v * 3] = x.x, p[v * 3 + 1] = x.y, p[v * 3 + 2] = x.z;
    }
    auto per_vertex = [&](int accessor, int type, const char* name) {
      std::vector<double> v = g_.read(accessor, type, where + " " + name);
      if (v.size() != count * size_t(tinygltf::GetNumComponentsInType(uint32_t(type))))
        fail(where + " " + name + ": " + std::to_string(g_.count(accessor)) + " values for " + std::to_string(count) +
             " vertices");
      return v;
    };
    const std::vector<double> normals =
        nrm >= 0 ? per_vertex(nrm, TINYGLTF_TYPE_VEC3, "NORMAL") : std::vector<double>{};
    // Every set of influences: JOINTS_0/WEIGHTS_0, JOINTS_1/WEIGHTS_1, ... while both of a set are present.
    std::vector<std::vector<double>> joint_sets, weight_sets;
    for (size_t k = 0; rigid < 0; ++k) {
      const std::string jn = "JOINTS_" + std::to_string(k), wn = "WEIGHTS_" + std::to_string(k);
      const int ja = attribute(jn.c_str()), wa = attribute(wn.c_str());
      if (ja < 0 || wa < 0) {
        if (ja >= 0 || wa >= 0) note(where + ": " + (ja >= 0 ? jn : wn) + " without its pair: ignored");
        break;
      }
      joint_sets.push_back(per_vertex(ja, TINYGLTF_TYPE_VEC4, jn.c_str()));
      weight_sets.push_back(per_vertex(wa, TINYGLTF_TYPE_VEC4, wn.c_str()));
    }
    const size_t influences = 4 * joint_sets.size();

    const uint32_t base = uint32_t(mesh.positions.size());
    if (uint64_t(base) + count > UINT32_MAX) fail(where + ": more than 2^32 vertices in all");
    if (mesh.influence_first.empty()) mesh.influence_first.push_back(0);
    size_t unweighted = 0, more_than_4 = 0;
    for (size_t v = 0; v < count; ++v) {
      mesh.positions.push_back({float(p[v * 3]), float(p[v * 3 + 1]), float(p[v * 3 + 2])});
      if (rigid >= 0) {
        mesh.joints.push_back({uint16_t(rigid), 0, 0, 0});
        mesh.weights.push_back({1.0f, 0.0f, 0.0f, 0.0f});
        mesh.influences.push_back({uint16_t(rigid), 1.0f});
        mesh.influence_first.push_back(uint32_t(mesh.influences.size()));
        continue;
      }
      // Every influence, normalised to sum 1 as glTF clients skin (for the metric), and the 4 largest of them
      // renormalised (for a GPU's 4).
      std::vector<std::pair<double, uint16_t>>& inf = influence_scratch_;
      inf.clear();
      double sum = 0.0;
      for (size_t i = 0; i < influences; ++i) {
        const double w = weight_sets[i / 4][v * 4 + i % 4];
        const double j = joint_sets[i / 4][v * 4 + i % 4];
        if (!std::isfinite(w)) fail(where + ": vertex " + std::to_string(v) + " has a weight that is not finite");
        if (w < 0.0) fail(where + ": vertex " + std::to_string(v) + " has a negative weight " + num(w));
        if (w > 0.0 && !(j >= 0 && j < double(remap.size()) && j == std::floor(j)))
          fail(where + ": vertex " + std::to_string(v) + " has joint " + num(j) + ", the skin has " +
               std::to_string(remap.size()) + " joints");
        if (w > 0.0) inf.push_back({w, uint16_t(remap[size_t(j)])}), sum += w;
      }
      if (!(sum > 0.0)) {
        ++unweighted;
        inf.assign(1, {1.0, uint16_t(remap[0])});
        sum = 1.0;
      }
      more_than_4 += inf.size() > 4;
      for (const auto& [w, j] : inf) mesh.influences.push_back({j, float(w / sum)});
      mesh.influence_first.push_back(uint32_t(mesh.influences.size()));
      std::stable_sort(inf.begin(), inf.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      inf.resize(std::min<size_t>(inf.size(), 4));
      double kept = 0.0;
      for (const auto& i : inf) kept += i.first;
      std::array<uint16_t, 4> js{};
      std::array<float, 4> ws{};
      for (size_t i = 0; i < inf.size(); ++i) js[i] = inf[i].second, ws[i] = float(inf[i].first / kept);
      mesh.joints.push_back(js);
      mesh.weights.push_back(ws);
    }
    if (unweighted)
      note(where + ": " + std::to_string(unweighted) + " vertices without weights are bound to the skin's first joint");
    if (more_than_4) {
      note(where + ": " + std::to_string(more_than_4) + " vertices have more than 4 joint influences (" +
           std::to_string(joint_sets.size()) +
           " JOINTS_n/WEIGHTS_n sets): the error metric uses all of them, the mesh's 4 the largest");
      mesh_has_more_than_4_ = true;
    }

    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      const std::vector<double> raw = g_.read(prim.indices, TINYGLTF_TYPE_SCALAR, where + " indices");
      const int ct = m_.accessors[size_t(prim.indices)].componentType;
      if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(where + " indices: component type " + std::to_string(ct) + " is not an unsigned integer");
      idx.reserve(raw.size());
      for (double i : raw) {
        if (!(i < double(count)))
          fail(where + ": index " + num(i) + " is past the " + std::to_string(count) + " vertices");
        idx.push_back(uint32_t(i));
      }
    } else {
      for (size_t i = 0; i < count; ++i) idx.push_back(uint32_t(i));
    }
    std::vector<uint32_t> tris;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (idx.size() % 3)
        fail(where + ": " + std::to_string(idx.size()) + " indices is not a whole number of triangles");
      tris = std::move(idx);
    } else {
      for (size_t i = 2; i < idx.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
          tris.insert(tris.end(), {idx[0], idx[i - 1], idx[i]});
        else if (i % 2 == 0)
          tris.insert(tris.end(), {idx[i - 2], idx[i - 1], idx[i]});
        else
          tris.insert(tris.end(), {idx[i - 1], idx[i - 2], idx[i]});
      }
    }

    std::vector<glm::dvec3> n(count, glm::dvec3(0.0));
    if (!normals.empty()) {
      const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(w)));
      for (size_t v = 0; v < count; ++v)
        n[v] = normal_matrix * glm::dvec3(normals[v * 3], normals[v * 3 + 1], normals[v * 3 + 2]);
    } else {
      // Area-weighted face normals: the cross product's length is twice the triangle's area.
      for (size_t t = 0; t + 2 < tris.size(); t += 3) {
        auto at = [&](size_t k) {
          const size_t v = size_t(tris[t + k]) * 3;
          return glm::dvec3(p[v], p[v + 1], p[v + 2]);
        };
        const glm::dvec3 a = at(0), b = at(1), c = at(2);
        const glm::dvec3 face = glm::cross(b - a, c - a);
        for (size_t k = 0; k < 3; ++k) n[tris[t + k]] += face;
      }
      note(where + ": no NORMAL: computed from the triangles");
    }
    for (const glm::dvec3& v : n) {
      const double len = glm::length(v);
      mesh.normals.push_back(len > 0.0 ? Vec3{float(v.x / len), float(v.y / len), float(v.z / len)} : Vec3{0, 0, 1});
    }
    for (uint32_t i : tris) mesh.indices.push_back(base + i);
  }

  std::string path_;
  const tinygltf::Model& m_;
  Gltf g_;
  const ImportOptions& options_;
  Import out_;
  std::vector<int> parent_;
  std::vector<int32_t> joint_of_node_;
  std::vector<int> node_of_joint_;
  Skeleton skeleton_;
  std::vector<Trs> rest_;
  std::vector<std::optional<Trs>> trs_;
  std::map<int, std::vector<double>> times_;
  std::vector<std::pair<double, uint16_t>> influence_scratch_;  // one vertex's influences (add_primitive)
  bool mesh_has_more_than_4_ = false;
};

// Keeps the encoded bytes of an image stored under a uri, for a writer to embed (gltf::Loaded::image_bytes).
bool keep_image(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                const unsigned char* bytes, int size, void* self) {
  if (image->bufferView < 0 && size > 0)
    (*static_cast<std::map<int, std::vector<unsigned char>>*>(self))[index].assign(bytes, bytes + size);
  return true;
}

// Runs body, turning what tinygltf or the standard library throws into Error "path: glTF: ...".
template <typename F>
auto guarded(const std::string& path, F&& body) {
  try {
    return body();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path + ": glTF: " + one_line(e.what()));
  }
}

}  // namespace

namespace gltf {

std::vector<std::string> morph_track_names(const tinygltf::Model& m, int node) {
  if (node < 0 || size_t(node) >= m.nodes.size()) return {};
  const int mesh = m.nodes[size_t(node)].mesh;
  if (mesh < 0 || size_t(mesh) >= m.meshes.size() || m.meshes[size_t(mesh)].primitives.empty()) return {};
  const tinygltf::Mesh& me = m.meshes[size_t(mesh)];
  const tinygltf::Value& names = me.extras.Has("targetNames") ? me.extras.Get("targetNames") : tinygltf::Value();
  const std::string& given = m.nodes[size_t(node)].name;
  const std::string prefix = given.empty() ? "node_" + std::to_string(node) : given;
  std::vector<std::string> out(me.primitives[0].targets.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const bool named = names.IsArray() && i < names.ArrayLen() && names.Get(int(i)).IsString();
    out[i] = prefix + "/" + (named ? names.Get(int(i)).Get<std::string>() : std::to_string(i));
  }
  return out;
}

Loaded load(const std::string& path, const ImportOptions& options, bool keep_images) {
  // Read by the one bounded reader (a regular file, at most 2 GiB: tinygltf takes an unsigned int length).
  const std::string text = read_text_file(path);
  const bool binary = text.size() >= 4 && std::memcmp(text.data(), "glTF", 4) == 0;
  ExternalFiles files(path, options.resource_folders);
  Loaded out;
  tinygltf::TinyGLTF loader;
  if (keep_images)
    loader.SetImageLoader(keep_image, &out.image_bytes);
  else
    loader.SetImageLoader(skip_image, nullptr);
  loader.SetFsCallbacks({&ExternalFiles::exists, &ExternalFiles::expand, &ExternalFiles::read,
                         &ExternalFiles::write, &files});
  return guarded(path, [&] {
    std::string err, warn;
    const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
    const bool ok = binary ? loader.LoadBinaryFromMemory(&out.model, &err, &warn, bytes, unsigned(text.size()),
                                                         files.base())
                           : loader.LoadASCIIFromString(&out.model, &err, &warn, text.data(), unsigned(text.size()),
                                                        files.base());
    if (!ok) {
      if (!files.refused().empty()) throw Error(path + ": " + files.refused());
      throw Error(path + ": not a valid glTF file: " +
                  (err.empty() ? std::string("the loader gives no reason") : one_line(err)));
    }
    std::istringstream lines(warn);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) out.notes.push_back(path + ": glTF loader: " + one_line(line));
    if (!files.refused().empty()) out.notes.push_back(path + ": " + files.refused());
    return std::move(out);
  });
}

Import import_model(const std::string& path, const Loaded& loaded, const ImportOptions& options) {
  return guarded(path, [&] {
    Import out = Importer(path, loaded.model, options).run();
    out.notes.insert(out.notes.end(), loaded.notes.begin(), loaded.notes.end());
    return out;
  });
}

}  // namespace gltf

Import import_gltf(const std::string& path, const ImportOptions& options) {
  return gltf::import_model(path, gltf::load(path, options, false), options);
}

}  // namespace animz::offline
