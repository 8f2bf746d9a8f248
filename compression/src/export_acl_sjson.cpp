// Writes ACL's raw clip format (.acl.sjson, version 5) and picks a writer by extension (export_file).
#include <animz/compression/export.h>
#include <animz/compression/file_io.h>

#include <cstdio>
#include <cstring>
#include <string_view>

namespace animz::offline {
namespace {

constexpr double kCm = 100.0;  // the format is in centimetres, clips in metres

bool ends_with(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (size_t i = 0; i < suffix.size(); ++i) {
    char c = s[s.size() - suffix.size() + i];
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (c != suffix[i]) return false;
  }
  return true;
}

class Writer {
 public:
  std::string out;

  void raw(std::string_view s) { out.append(s); }

  // 9 significant digits reproduce every float32 exactly when read back as float32.
  void num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    out.append(std::string_view(buf) == "-0" ? "0" : buf);
  }

  // SJSON strings take the JSON escapes; joint names rarely need them, but a quote must not end the string.
  void str(std::string_view s) {
    out.push_back('"');
    for (char c : s) {
      if (c == '"' || c == '\\') out.push_back('\\');
      out.push_back(c);
    }
    out.push_back('"');
  }

  void vec(std::initializer_list<double> v) {
    raw("[ ");
    bool first = true;
    for (double x : v) {
      if (!first) raw(", ");
      first = false;
      num(x);
    }
    raw(" ]");
  }

  void quat(const Quat& q) { vec({q.x, q.y, q.z, q.w}); }
  void cm(const Vec3& t) { vec({t.x * kCm, t.y * kCm, t.z * kCm}); }
  void scale(const Vec3& s) { vec({s.x, s.y, s.z}); }
};

}  // namespace

std::string to_acl_sjson(const Clip& clip) {
  validate(clip, clip.name.empty() ? "clip" : clip.name);
  const Skeleton& s = clip.skeleton;
  const uint32_t n = clip.joint_count();
  Writer w;
  // About 3 lines of ~40 characters per joint per frame.
  w.out.reserve(size_t(clip.frame_count) * n * 130 + size_t(n) * 300 + 256);
  w.raw("version = 5\n\nclip =\n{\n\tname = ");
  w.str(clip.name);
  w.raw("\n\tnum_samples = ");
  w.raw(std::to_string(clip.frame_count));
  w.raw("\n\tsample_rate = ");
  w.num(clip.sample_rate);
  w.raw("\n\tis_binary_exact = false\n}\n\nbones =\n[\n");
  for (uint32_t j = 0; j < n; ++j) {
    w.raw("\t{\n\t\tname = ");
    w.str(s.names[j]);
    w.raw("\n\t\tparent = ");
    w.str(s.parents[j] < 0 ? std::string_view() : std::string_view(s.names[size_t(s.parents[j])]));
    // Multiplied in float so that 0.03 m prints as 3, not 3.00000012.
    w.raw("\n\t\tvertex_distance = ");
    w.num(clip.joint_error[j].shell_distance * 100.0f);
    w.raw("\n\t\tbind_rotation = ");
    w.quat(s.rest[j].rotation);
    w.raw("\n\t\tbind_translation = ");
    w.cm(s.rest[j].translation);
    w.raw("\n\t\tbind_scale = ");
    w.scale(s.rest[j].scale);
    w.raw("\n\t}\n");
  }
  w.raw("]\n\ntracks =\n[\n");
  // Every sub-track keyed at every frame: readers that fall back to identity (ACL) or to the bind pose
  // (other tools) for a missing track then agree.
  for (uint32_t j = 0; j < n; ++j) {
    w.raw("\t{\n\t\tname = ");
    w.str(s.names[j]);
    // One array of samples per sub-track, one sample per line.
    auto samples = [&](const char* head, auto&& put) {
      w.raw(head);
      for (uint32_t f = 0; f < clip.frame_count; ++f) {
        w.raw("\t\t\t");
        put(clip.at(f, j));
        w.raw("\n");
      }
    };
    samples("\n\t\trotations =\n\t\t[\n", [&](const Transform& t) { w.quat(t.rotation); });
    samples("\t\t]\n\t\ttranslations =\n\t\t[\n", [&](const Transform& t) { w.cm(t.translation); });
    samples("\t\t]\n\t\tscales =\n\t\t[\n", [&](const Transform& t) { w.scale(t.scale); });
    w.raw("\t\t]\n\t}\n");
  }
  w.raw("]\n");
  return std::move(w.out);
}

void export_file(const Clip& clip, const std::string& path) {
  std::vector<std::byte> bytes;
  if (ends_with(path, ".sjson")) {
    const std::string text = to_acl_sjson(clip);
    bytes.resize(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
  } else if (ends_with(path, ".gltf") || ends_with(path, ".glb")) {
    bytes = to_gltf(clip, ends_with(path, ".glb"));
  } else {
    throw Error(path + ": unknown output format (use .acl.sjson, .gltf or .glb)");
  }
  write_file_atomic(path, bytes);
}

}  // namespace animz::offline
