// Writes a source glTF asset again with some of its animations replaced by decoded clips (to_gltf_into): the
// artist's file, as a player would show it after compression.
#include <animz/compression/export.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include "gltf_model.h"

namespace animz::offline {
namespace {

// The media type of an encoded image, from its first bytes (glTF names PNG and JPEG; extensions add WebP and
// KTX2), else from the file name's extension; "" when neither says.
std::string image_mime(const std::vector<unsigned char>& b, const std::string& uri) {
  auto starts = [&](std::initializer_list<unsigned char> magic, size_t at = 0) {
    return b.size() >= at + magic.size() && std::equal(magic.begin(), magic.end(), b.begin() + std::ptrdiff_t(at));
  };
  if (starts({0x89, 'P', 'N', 'G'})) return "image/png";
  if (starts({0xFF, 0xD8, 0xFF})) return "image/jpeg";
  if (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) return "image/webp";
  if (starts({0xAB, 'K', 'T', 'X', ' ', '2', '0'})) return "image/ktx2";
  std::string ext = uri.substr(uri.rfind('.') == std::string::npos ? uri.size() : uri.rfind('.'));
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  return "";
}

// How many times each accessor is used by the parts of glTF this file knows (meshes, skins, animations).
std::vector<int> accessor_uses(const tinygltf::Model& m) {
  std::vector<int> uses(m.accessors.size(), 0);
  auto use = [&](int a) {
    if (a >= 0 && size_t(a) < uses.size()) ++uses[size_t(a)];
  };
  for (const tinygltf::Mesh& mesh : m.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      use(p.indices);
      for (const auto& [name, a] : p.attributes) use(a);
      for (const auto& target : p.targets)
        for (const auto& [name, a] : target) use(a);
    }
  for (const tinygltf::Skin& s : m.skins) use(s.inverseBindMatrices);
  for (const tinygltf::Animation& anim : m.animations)
    for (const tinygltf::AnimationSampler& s : anim.samplers) use(s.input), use(s.output);
  return uses;
}

// The clip's scalar tracks for the morph targets of a node, by the importer's names, or none unless the clip has
// a 1-component track for every target.
std::vector<const ScalarTrack*> morph_tracks_of(const tinygltf::Model& m, int node, const Clip& clip) {
  std::vector<const ScalarTrack*> out;
  for (const std::string& name : gltf::morph_track_names(m, node)) {
    const auto it = std::find_if(clip.scalars.begin(), clip.scalars.end(),
                                 [&](const ScalarTrack& t) { return t.name == name && t.components == 1; });
    if (it == clip.scalars.end()) return {};
    out.push_back(&*it);
  }
  return out;
}

// Replaces animation `anim` by `clip`: every channel that moves a joint of the clip's skeleton, and every morph
// weights channel whose targets are the clip's scalar tracks, gets a sampler keyed at each of the clip's frames
// (LINEAR, or STEP where the source stepped); other channels (nodes outside the skeleton, weights of a clip
// compressed without them) keep their samplers. The animation keeps its name, extras and channel order.
void replace_animation(tinygltf::Model& m, tinygltf::Animation& anim, const Clip& clip,
                       const std::vector<int32_t>& joint_of_node, int staging) {
  const int input = gltf::add_accessor(m, staging, gltf::key_times(clip), TINYGLTF_TYPE_SCALAR, clip.frame_count, true);
  std::vector<tinygltf::AnimationSampler> samplers;
  std::vector<int> kept(anim.samplers.size(), -1);  // old sampler -> new index, for channels that keep theirs
  std::map<std::pair<int32_t, int>, int> written;   // (joint, path) -> new sampler: one set of keys each
  std::map<int, int> written_weights;               // node -> new sampler
  for (tinygltf::AnimationChannel& ch : anim.channels) {
    const bool known = ch.sampler >= 0 && size_t(ch.sampler) < anim.samplers.size();
    if (known && ch.target_path == "weights") {
      const std::vector<const ScalarTrack*> tracks = morph_tracks_of(m, ch.target_node, clip);
      if (!tracks.empty()) {
        auto [it, fresh] = written_weights.emplace(ch.target_node, int(samplers.size()));
        if (fresh) {
          tinygltf::AnimationSampler s;
          s.input = input;
          s.output = gltf::add_accessor(m, staging, gltf::weight_values(tracks, clip.frame_count), TINYGLTF_TYPE_SCALAR,
                                        size_t(clip.frame_count) * tracks.size());
          s.interpolation = anim.samplers[size_t(ch.sampler)].interpolation == "STEP" ? "STEP" : "LINEAR";
          samplers.push_back(s);
        }
        ch.sampler = it->second;
        continue;
      }
    }
    const int32_t joint =
        ch.target_node >= 0 && size_t(ch.target_node) < joint_of_node.size() ? joint_of_node[size_t(ch.target_node)] : -1;
    const int path = ch.target_path == "translation" ? 0 : ch.target_path == "rotation" ? 1 : ch.target_path == "scale" ? 2 : -1;
    if (joint < 0 || path < 0 || !known) {
      if (known) {
        if (kept[size_t(ch.sampler)] < 0) {
          kept[size_t(ch.sampler)] = int(samplers.size());
          samplers.push_back(anim.samplers[size_t(ch.sampler)]);
        }
        ch.sampler = kept[size_t(ch.sampler)];
      }
      continue;
    }
    auto [it, fresh] = written.emplace(std::make_pair(joint, path), int(samplers.size()));
    if (fresh) {
      const gltf::Path which = path == 0 ? gltf::Path::Translation : path == 1 ? gltf::Path::Rotation : gltf::Path::Scale;
      tinygltf::AnimationSampler s;
      s.input = input;
      s.output = gltf::add_accessor(m, staging, gltf::key_values(clip, uint32_t(joint), which),
                                    path == 1 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, clip.frame_count);
      s.interpolation = anim.samplers[size_t(ch.sampler)].interpolation == "STEP" ? "STEP" : "LINEAR";
      samplers.push_back(s);
    }
    ch.sampler = it->second;
  }
  anim.samplers = std::move(samplers);
}

// Drops the accessors that only replaced samplers used (and the buffer views only they used), then copies every
// buffer view that is left into one buffer (a GLB holds one), each at its old offset modulo 16 so that every
// accessor keeps its alignment. Accessors and views this file does not know a user of are kept.
void repack(tinygltf::Model& m, const std::vector<int>& uses_before, const std::string& source) {
  const std::vector<int> uses = accessor_uses(m);
  std::vector<int> accessor_index(m.accessors.size(), -1);
  std::vector<tinygltf::Accessor> accessors;
  for (size_t a = 0; a < m.accessors.size(); ++a) {
    const bool dropped = a < uses_before.size() && uses_before[a] > 0 && uses[a] == 0;
    if (dropped) continue;
    accessor_index[a] = int(accessors.size());
    accessors.push_back(m.accessors[a]);
  }
  // A view is dropped when every user it had was a dropped accessor.
  std::vector<int> view_users(m.bufferViews.size(), 0), view_kept_users(m.bufferViews.size(), 0);
  auto count = [&](int v, bool kept) {
    if (v < 0 || size_t(v) >= m.bufferViews.size()) return;
    ++view_users[size_t(v)];
    view_kept_users[size_t(v)] += kept;
  };
  for (size_t a = 0; a < m.accessors.size(); ++a) {
    const tinygltf::Accessor& acc = m.accessors[a];
    const bool kept = accessor_index[a] >= 0;
    count(acc.bufferView, kept);
    if (acc.sparse.isSparse) count(acc.sparse.indices.bufferView, kept), count(acc.sparse.values.bufferView, kept);
  }
  for (const tinygltf::Image& image : m.images) count(image.bufferView, true);

  std::vector<int> view_index(m.bufferViews.size(), -1);
  std::vector<tinygltf::BufferView> views;
  tinygltf::Buffer merged;
  for (size_t v = 0; v < m.bufferViews.size(); ++v) {
    if (view_users[v] > 0 && view_kept_users[v] == 0) continue;
    tinygltf::BufferView view = m.bufferViews[v];
    if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size())
      throw Error(source + ": bufferView " + std::to_string(v) + ": buffer " + std::to_string(view.buffer) +
                  " does not exist");
    const std::vector<unsigned char>& data = m.buffers[size_t(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
      throw Error(source + ": bufferView " + std::to_string(v) + " (bytes " + std::to_string(view.byteOffset) + " to " +
                  std::to_string(view.byteOffset + view.byteLength) + ") is outside buffer " +
                  std::to_string(view.buffer) + " (" + std::to_string(data.size()) + " bytes)");
    std::vector<unsigned char>& out = merged.data;
    while (out.size() % 16 != view.byteOffset % 16) out.push_back(0);
    const size_t at = out.size();
    out.insert(out.end(), data.begin() + std::ptrdiff_t(view.byteOffset),
               data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength));
    view.buffer = 0;
    view.byteOffset = at;
    view_index[v] = int(views.size());
    views.push_back(view);
  }
  while (merged.data.size() % 4) merged.data.push_back(0);  // GLB chunks are 4-byte aligned

  auto remap_view = [&](int& v) {
    if (v >= 0) v = size_t(v) < view_index.size() ? view_index[size_t(v)] : -1;
  };
  for (tinygltf::Accessor& acc : accessors) {
    remap_view(acc.bufferView);
    if (acc.sparse.isSparse) remap_view(acc.sparse.indices.bufferView), remap_view(acc.sparse.values.bufferView);
  }
  for (tinygltf::Image& image : m.images) remap_view(image.bufferView);
  auto remap_accessor = [&](int& a) {
    if (a >= 0) a = size_t(a) < accessor_index.size() ? accessor_index[size_t(a)] : -1;
  };
  for (tinygltf::Mesh& mesh : m.meshes)
    for (tinygltf::Primitive& p : mesh.primitives) {
      remap_accessor(p.indices);
      for (auto& [name, a] : p.attributes) remap_accessor(a);
      for (auto& target : p.targets)
        for (auto& [name, a] : target) remap_accessor(a);
    }
  for (tinygltf::Skin& s : m.skins) remap_accessor(s.inverseBindMatrices);
  for (tinygltf::Animation& anim : m.animations)
    for (tinygltf::AnimationSampler& s : anim.samplers) remap_accessor(s.input), remap_accessor(s.output);
  m.accessors = std::move(accessors);
  m.bufferViews = std::move(views);
  m.buffers.clear();
  if (!merged.data.empty()) m.buffers.push_back(std::move(merged));  // glTF refuses a buffer of 0 bytes
}

}  // namespace

std::vector<std::byte> to_gltf_into(const std::string& source, const std::vector<Clip>& clips, bool binary,
                                    const ImportOptions& options) {
  gltf::Loaded loaded = gltf::load(source, options, true);
  const Import imported = gltf::import_model(source, loaded, options);
  tinygltf::Model& m = loaded.model;
  const std::vector<int> uses_before = accessor_uses(m);

  std::vector<int32_t> joint_of_node(m.nodes.size(), -1);
  for (size_t j = 0; j < imported.joint_nodes.size(); ++j) joint_of_node[size_t(imported.joint_nodes[j])] = int32_t(j);

  // A staging buffer for the new keys and the embedded images; repack merges it with the others.
  const int staging = int(m.buffers.size());
  m.buffers.emplace_back();
  std::set<size_t> replaced;
  for (const Clip& clip : clips) {
    validate(clip, clip.name.empty() ? source : clip.name);
    // The importer names each clip after its animation (one clip per animation, in order).
    size_t a = 0;
    while (a < imported.clips.size() && imported.clips[a].name != clip.name) ++a;
    if (a == imported.clips.size()) {
      std::string names;
      for (const Clip& c : imported.clips) names += (names.empty() ? "'" : ", '") + c.name + "'";
      throw Error(source + ": has no animation named '" + clip.name + "'" +
                  (names.empty() ? std::string(" (it has none)") : " (it has " + names + ")"));
    }
    if (!replaced.insert(a).second) throw Error(source + ": animation '" + clip.name + "' is given twice");
    const Skeleton& s = imported.clips[a].skeleton;
    if (clip.skeleton.names != s.names || clip.skeleton.parents != s.parents)
      throw Error(source + ": animation '" + clip.name + "': the clip's skeleton (" +
                  std::to_string(clip.joint_count()) + " joints) is not the file's (" + std::to_string(s.joint_count()) +
                  " joints, or other names or parents)");
    replace_animation(m, m.animations[a], clip, joint_of_node, staging);
  }

  // Images stored under a uri go into the buffer too, so that the output stands alone wherever it is written.
  for (size_t i = 0; i < m.images.size(); ++i) {
    tinygltf::Image& image = m.images[i];
    if (image.bufferView >= 0) continue;
    const auto found = loaded.image_bytes.find(int(i));
    if (found == loaded.image_bytes.end())
      throw Error(source + ": image " + std::to_string(i) + " ('" + image.uri.substr(0, 200) +
                  "') could not be read, so the output would lose it");
    const std::string mime = image_mime(found->second, image.uri);
    if (mime.empty())
      throw Error(source + ": image " + std::to_string(i) + " ('" + image.uri.substr(0, 200) +
                  "') is neither PNG, JPEG, WebP nor KTX2");
    std::vector<unsigned char>& data = m.buffers[size_t(staging)].data;
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = staging;
    view.byteOffset = data.size();
    view.byteLength = found->second.size();
    data.insert(data.end(), found->second.begin(), found->second.end());
    m.bufferViews.push_back(view);
    image.bufferView = int(m.bufferViews.size() - 1);
    image.mimeType = mime;
    image.uri.clear();
  }
  repack(m, uses_before, source);
  m.asset.generator = m.asset.generator.empty() ? "animz" : "animz, from " + m.asset.generator;

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, stream, !binary, binary))
    throw Error(source + ": tinygltf could not write the glTF");
  const std::string text = stream.str();
  std::vector<std::byte> out(text.size());
  std::memcpy(out.data(), text.data(), text.size());
  return out;
}

}  // namespace animz::offline
