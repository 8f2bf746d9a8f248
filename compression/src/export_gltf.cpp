// Writes a clip as glTF 2.0 through tinygltf: a node hierarchy in the rest pose, a skin and one animation.
#include <animz/compression/export.h>

#include <tiny_gltf.h>

#include "gltf_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

namespace animz::offline {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores matrices

// glTF's node matrix: T * R * S.
Mat4 trs_matrix(const Transform& x) {
  const double qx = x.rotation.x, qy = x.rotation.y, qz = x.rotation.z, qw = x.rotation.w;
  const double r[9] = {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw),     2 * (qx * qz - qy * qw),
                       2 * (qx * qy - qz * qw),     1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qx * qw),
                       2 * (qx * qz + qy * qw),     2 * (qy * qz - qx * qw),     1 - 2 * (qx * qx + qy * qy)};
  const double s[3] = {x.scale.x, x.scale.y, x.scale.z};
  Mat4 m{};
  for (int c = 0; c < 3; ++c)
    for (int row = 0; row < 3; ++row) m[size_t(c * 4 + row)] = r[c * 3 + row] * s[c];
  m[12] = x.translation.x;
  m[13] = x.translation.y;
  m[14] = x.translation.z;
  m[15] = 1.0;
  return m;
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 m{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      double v = 0.0;
      for (int k = 0; k < 4; ++k) v += a[size_t(k * 4 + row)] * b[size_t(c * 4 + k)];
      m[size_t(c * 4 + row)] = v;
    }
  return m;
}

// Inverse of an affine matrix (last row 0 0 0 1); a singular one (zero scale) gives identity, which glTF
// readers accept and which only matters for skinning a mesh this file does not have.
Mat4 affine_inverse(const Mat4& m) {
  const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  Mat4 r{};
  r[0] = r[5] = r[10] = r[15] = 1.0;
  if (!(std::abs(det) > 1e-30)) return r;
  const double inv[9] = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
                         (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
                         (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
  // inv is row-major here; store column-major.
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r[size_t(col * 4 + row)] = inv[row * 3 + col];
  for (int row = 0; row < 3; ++row)
    r[size_t(12 + row)] = -(inv[row * 3 + 0] * m[12] + inv[row * 3 + 1] * m[13] + inv[row * 3 + 2] * m[14]);
  return r;
}

// The 1-component scalar tracks as morph target weights (the importer's reading backwards): the tracks named
// "<node>/<target>" become the targets of a placeholder mesh on that node (the joint of that name, else a new
// root node), whose weights channel the animation keys at every frame. The mesh is one triangle whose targets
// do not move it: the clip does not hold the real mesh (decompress --into SOURCE writes the artist's own).
void morph_weights(const Clip& clip, tinygltf::Model& m, tinygltf::Scene& scene, tinygltf::Animation& anim, int input) {
  std::vector<std::pair<std::string, std::vector<const ScalarTrack*>>> nodes;  // in the order of first appearance
  for (const ScalarTrack& t : clip.scalars) {
    if (t.components != 1) continue;  // no glTF form (export.h)
    const size_t slash = t.name.find('/');
    const std::string node = slash == std::string::npos ? "scalars" : t.name.substr(0, slash);
    auto it = std::find_if(nodes.begin(), nodes.end(), [&](const auto& n) { return n.first == node; });
    if (it == nodes.end()) it = nodes.insert(nodes.end(), {node, {}});
    it->second.push_back(&t);
  }
  if (nodes.empty()) return;
  const int positions = gltf::add_accessor(m, 0, {0, 0, 0, 1, 0, 0, 0, 1, 0}, TINYGLTF_TYPE_VEC3, 3, false);
  m.accessors[size_t(positions)].minValues = {0, 0, 0};
  m.accessors[size_t(positions)].maxValues = {1, 1, 0};
  const int still = gltf::add_accessor(m, 0, std::vector<float>(9, 0.0f), TINYGLTF_TYPE_VEC3, 3, false);
  m.accessors[size_t(still)].minValues = {0, 0, 0};
  m.accessors[size_t(still)].maxValues = {0, 0, 0};
  for (int a : {positions, still}) m.bufferViews[size_t(m.accessors[size_t(a)].bufferView)].target = TINYGLTF_TARGET_ARRAY_BUFFER;
  for (const auto& [name, tracks] : nodes) {
    tinygltf::Mesh mesh;
    mesh.name = name;
    tinygltf::Primitive p;
    p.attributes["POSITION"] = positions;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    std::vector<tinygltf::Value> target_names;
    for (const ScalarTrack* t : tracks) {
      p.targets.push_back({{"POSITION", still}});
      const size_t slash = t->name.find('/');
      target_names.emplace_back(slash == std::string::npos ? t->name : t->name.substr(slash + 1));
    }
    mesh.primitives.push_back(p);
    mesh.weights.assign(tracks.size(), 0.0);
    mesh.extras = tinygltf::Value(tinygltf::Value::Object{{"targetNames", tinygltf::Value(target_names)}});
    m.meshes.push_back(mesh);
    int node = clip.skeleton.find(name);
    if (node < 0) {
      tinygltf::Node added;
      added.name = name;
      m.nodes.push_back(added);
      node = int(m.nodes.size() - 1);
      scene.nodes.push_back(node);
    }
    m.nodes[size_t(node)].mesh = int(m.meshes.size() - 1);

    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = gltf::add_accessor(m, 0, gltf::weight_values(tracks, clip.frame_count), TINYGLTF_TYPE_SCALAR,
                                        size_t(clip.frame_count) * tracks.size());
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel c;
    c.sampler = int(anim.samplers.size() - 1);
    c.target_node = node;
    c.target_path = "weights";
    anim.channels.push_back(c);
  }
}

}  // namespace

namespace gltf {

std::vector<float> key_times(const Clip& clip) {
  std::vector<float> times(clip.frame_count);
  // On the source's timeline: a clip that started at 2 s in its file starts there again.
  for (uint32_t f = 0; f < clip.frame_count; ++f) times[f] = float(clip.start_time + double(f) / clip.sample_rate);
  return times;
}

std::vector<float> key_values(const Clip& clip, uint32_t joint, Path path) {
  std::vector<float> out;
  out.reserve(size_t(clip.frame_count) * (path == Path::Rotation ? 4 : 3));
  Quat prev = clip.frame_count ? clip.at(0, joint).rotation : Quat{};
  for (uint32_t f = 0; f < clip.frame_count; ++f) {
    const Transform& x = clip.at(f, joint);
    if (path == Path::Rotation) {
      Quat q = x.rotation;
      // glTF's slerp need not take the short way: keep consecutive keys in one hemisphere.
      if (double(prev.x) * q.x + double(prev.y) * q.y + double(prev.z) * q.z + double(prev.w) * q.w < 0.0)
        q = {-q.x, -q.y, -q.z, -q.w};
      out.insert(out.end(), {q.x, q.y, q.z, q.w});
      prev = q;
    } else {
      const Vec3& v = path == Path::Translation ? x.translation : x.scale;
      out.insert(out.end(), {v.x, v.y, v.z});
    }
  }
  return out;
}

std::vector<float> weight_values(const std::vector<const ScalarTrack*>& tracks, uint32_t frame_count) {
  std::vector<float> out;
  out.reserve(size_t(frame_count) * tracks.size());
  for (uint32_t f = 0; f < frame_count; ++f)
    for (const ScalarTrack* t : tracks) out.push_back(t->values[f]);
  return out;
}

int add_accessor(tinygltf::Model& model, int buffer, const std::vector<float>& values, int type, size_t count,
                 bool min_max) {
  std::vector<unsigned char>& data = model.buffers[size_t(buffer)].data;
  data.resize((data.size() + 3) & ~size_t(3), 0);
  tinygltf::BufferView view;
  view.buffer = buffer;
  view.byteOffset = data.size();
  view.byteLength = values.size() * sizeof(float);
  data.resize(data.size() + view.byteLength);
  if (view.byteLength) std::memcpy(data.data() + view.byteOffset, values.data(), view.byteLength);
  model.bufferViews.push_back(view);

  tinygltf::Accessor a;
  a.bufferView = int(model.bufferViews.size() - 1);
  a.byteOffset = 0;
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = count;
  if (min_max && !values.empty()) {  // glTF requires min and max on animation inputs
    a.minValues = {*std::min_element(values.begin(), values.end())};
    a.maxValues = {*std::max_element(values.begin(), values.end())};
  }
  model.accessors.push_back(a);
  return int(model.accessors.size() - 1);
}

}  // namespace gltf

std::vector<std::byte> to_gltf(const Clip& clip, bool binary) {
  validate(clip, clip.name.empty() ? "clip" : clip.name);
  const Skeleton& s = clip.skeleton;
  const uint32_t n = clip.joint_count();
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "animz";
  m.buffers.emplace_back();

  // Node j is joint j, so parents precede children and the node order is the joint order.
  m.nodes.resize(n);
  tinygltf::Scene scene;
  std::vector<Mat4> object(n);
  for (uint32_t j = 0; j < n; ++j) {
    tinygltf::Node& node = m.nodes[j];
    const Transform& r = s.rest[j];
    node.name = s.names[j];
    node.rotation = {r.rotation.x, r.rotation.y, r.rotation.z, r.rotation.w};
    node.translation = {r.translation.x, r.translation.y, r.translation.z};
    node.scale = {r.scale.x, r.scale.y, r.scale.z};
    const Mat4 local = trs_matrix(r);
    if (s.parents[j] < 0) {
      scene.nodes.push_back(int(j));
      object[j] = local;
    } else {
      m.nodes[size_t(s.parents[j])].children.push_back(int(j));
      object[j] = multiply(object[size_t(s.parents[j])], local);
    }
  }
  m.scenes.push_back(scene);  // again below, with the morph weights' nodes
  m.defaultScene = 0;

  if (n > 0) {  // glTF has no skin of no joint: a clip of scalar tracks only has none
    std::vector<float> inverse_bind;
    inverse_bind.reserve(size_t(n) * 16);
    for (uint32_t j = 0; j < n; ++j)
      for (double v : affine_inverse(object[j])) inverse_bind.push_back(float(v));
    tinygltf::Skin skin;
    skin.name = "skeleton";
    skin.inverseBindMatrices = gltf::add_accessor(m, 0, inverse_bind, TINYGLTF_TYPE_MAT4, n);
    skin.skeleton = scene.nodes.size() == 1 ? scene.nodes[0] : -1;
    for (uint32_t j = 0; j < n; ++j) skin.joints.push_back(int(j));
    m.skins.push_back(skin);
  }

  const int input = gltf::add_accessor(m, 0, gltf::key_times(clip), TINYGLTF_TYPE_SCALAR, clip.frame_count, true);

  tinygltf::Animation anim;
  anim.name = clip.name;
  auto channel = [&](uint32_t joint, const char* path, gltf::Path which, int type) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = gltf::add_accessor(m, 0, gltf::key_values(clip, joint, which), type, clip.frame_count);
    sampler.interpolation = "LINEAR";
    anim.samplers.push_back(sampler);
    tinygltf::AnimationChannel c;
    c.sampler = int(anim.samplers.size() - 1);
    c.target_node = int(joint);
    c.target_path = path;
    anim.channels.push_back(c);
  };
  for (uint32_t j = 0; j < n; ++j) {
    channel(j, "rotation", gltf::Path::Rotation, TINYGLTF_TYPE_VEC4);
    channel(j, "translation", gltf::Path::Translation, TINYGLTF_TYPE_VEC3);
    channel(j, "scale", gltf::Path::Scale, TINYGLTF_TYPE_VEC3);
  }
  morph_weights(clip, m, scene, anim, input);
  m.scenes[0] = scene;
  m.animations.push_back(anim);

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, stream, !binary, binary))
    throw Error((clip.name.empty() ? std::string("clip") : clip.name) + ": tinygltf could not write the glTF");
  const std::string text = stream.str();
  std::vector<std::byte> out(text.size());
  std::memcpy(out.data(), text.data(), text.size());
  return out;
}

}  // namespace animz::offline
