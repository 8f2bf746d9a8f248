// `animz decompress --into SOURCE.gltf`: the artist's asset written again with decoded clips, checked by animz's
// own importer and by two clients from the glTF ecosystem run under node: the Khronos validator (npm
// gltf-validator) and three.js's GLTFLoader + AnimationMixer (npm three), whose pose must equal the runtime's.
// Also morph weights (scalar tracks) back to glTF: AnimatedMorphCube and a glTF the test writes itself.
// scripts/setup.sh installs the npm packages outside the source tree; without node or them, those cases skip.
#include <animz/compression/import.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/clip_view.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "test_data.h"

using namespace animz::test;

namespace {

const std::string& knight() { return animz::test::kKnight; }

// The node client: node itself and the folder holding the npm packages (three, gltf-validator).
struct NodeClient {
  std::string node = ANIMZ_NODE, modules = ANIMZ_NODE_MODULES, scripts = ANIMZ_GLTF_CLIENT_DIR;
  std::string missing() const {
    if (node.empty()) return "node is not installed (apt-get install nodejs npm)";
    for (const char* package : {"three", "gltf-validator"})
      if (!fs::exists(fs::path(modules) / package / "package.json"))
        return std::string("npm package ") + package + " is not in " + modules + " (scripts/setup.sh installs it)";
    return "";
  }
  // Runs `node SCRIPT ARGS...`; the JSON it prints, or a failed check.
  nlohmann::json run(const Scratch& s, const std::string& script, const std::vector<std::string>& args) const {
    std::string cmd = "ANIMZ_NODE_MODULES=" + quote(modules) + " " + quote(node) + " " + quote(scripts + "/" + script);
    for (const std::string& a : args) cmd += " " + quote(a);
    const std::string out = s / ".node_out", err = s / ".node_err";
    const int status = std::system(("(" + cmd + ") >" + quote(out) + " 2>" + quote(err)).c_str());
    const std::string text = read_text(out);
    INFO(script << " stderr:\n" << read_text(err));
    REQUIRE(WIFEXITED(status));
    REQUIRE(WEXITSTATUS(status) == 0);
    return nlohmann::json::parse(text);
  }
};

#define ANIMZ_REQUIRE_NODE(client)                                           \
  do {                                                                       \
    if (const std::string why = (client).missing(); !why.empty()) {          \
      std::cout << "animz-skip: " << why << std::endl;                       \
      return;                                                                \
    }                                                                        \
  } while (0)

// The knight compressed into s/clips (one file per clip, named knight_<clip>.animz).
void compress_knight(const Scratch& s) {
  require_file(knight());
  const Run r = run_animz(s, {"compress", knight(), "-o", s / "clips", "--quiet"});
  INFO("animz stderr:\n" << r.err);
  REQUIRE(r.code == 0);
}

// One .animz file opened with the runtime alone, sampled as a player would.
struct RuntimeClip {
  std::vector<std::byte> bytes;
  animz::ClipView view;
  animz::ClipSampler sampler;
  explicit RuntimeClip(const std::string& path) {
    const std::string text = read_text(path);
    bytes.resize(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    REQUIRE(animz::ClipView::open(bytes, view) == animz::Status::Ok);
    REQUIRE(view.has_skeleton());
    std::vector<animz::Transform> rest;
    for (uint32_t j = 0; j < view.joint_count(); ++j) rest.push_back(view.rest(j));
    REQUIRE(sampler.init(view, {}, rest) == animz::Status::Ok);
  }
  // The local pose at t seconds from the clip's first frame.
  std::vector<animz::Transform> pose(double t) {
    std::vector<animz::Transform> out(view.joint_count());
    REQUIRE(sampler.sample(t, animz::Looping::Clamp, animz::Rounding::None, out) == animz::Status::Ok);
    return out;
  }
  int joint(const std::string& name) const {
    for (uint32_t j = 0; j < view.joint_count(); ++j)
      if (view.joint_name(j) == name) return int(j);
    return -1;
  }
};

bool same_samples(const animz::offline::Clip& a, const animz::offline::Clip& b) {
  if (a.samples.size() != b.samples.size()) return false;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const animz::Transform &x = a.samples[i], &y = b.samples[i];
    if (x.rotation.x != y.rotation.x || x.rotation.y != y.rotation.y || x.rotation.z != y.rotation.z ||
        x.rotation.w != y.rotation.w || x.translation.x != y.translation.x || x.translation.y != y.translation.y ||
        x.translation.z != y.translation.z || x.scale.x != y.scale.x || x.scale.y != y.scale.y || x.scale.z != y.scale.z)
      return false;
  }
  return true;
}

}  // namespace

TEST_CASE("decompress --into: the knight again whole, with Walk and Idle decoded in place of its own") {
  Scratch s("into");
  compress_knight(s);
  const std::string out = s / "knight_decoded.glb";
  Run r = run_animz(s, {"decompress", s / "clips/knight_Walk.animz", s / "clips/knight_Idle.animz", "--into", knight(),
                        "-o", out});
  INFO("animz stdout:\n" << r.out << "\nstderr:\n" << r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "2 of its 5 animation(s) decoded"));

  const animz::offline::Import source = animz::offline::import_file(knight());
  const animz::offline::Import back = animz::offline::import_file(out);
  REQUIRE(back.clips.size() == source.clips.size());
  REQUIRE(back.mesh.has_value());
  REQUIRE(source.mesh.has_value());
  CHECK(back.mesh->positions.size() == source.mesh->positions.size());
  CHECK(back.mesh->indices == source.mesh->indices);
  for (size_t i = 0; i < source.clips.size(); ++i) {
    const animz::offline::Clip &a = source.clips[i], &b = back.clips[i];
    INFO("clip " << a.name);
    CHECK(b.name == a.name);  // names and order kept
    CHECK(b.skeleton.names == a.skeleton.names);
    CHECK(b.start_time == doctest::Approx(a.start_time).epsilon(1e-6));  // the source's timeline
    CHECK(b.frame_count == a.frame_count);
    const bool decoded = a.name == "Walk" || a.name == "Idle";
    // The other animations are the source's own keys; the decoded ones are not (lossy), but within the bound.
    CHECK(same_samples(a, b) == !decoded);
    if (!decoded) continue;
    RuntimeClip file(s / ("clips/knight_" + a.name + ".animz"));
    double worst = 0.0;
    for (uint32_t f = 0; f < b.frame_count; ++f) {
      const std::vector<animz::Transform> pose = file.pose(double(f) / file.view.sample_rate());
      for (uint32_t j = 0; j < b.joint_count(); ++j) {
        const animz::Transform &x = b.at(f, j), &y = pose[j];
        const double dot = double(x.rotation.x) * y.rotation.x + double(x.rotation.y) * y.rotation.y +
                           double(x.rotation.z) * y.rotation.z + double(x.rotation.w) * y.rotation.w;
        worst = std::max({worst, 1.0 - std::fabs(dot), double(std::fabs(x.translation.x - y.translation.x)),
                          double(std::fabs(x.translation.y - y.translation.y)), double(std::fabs(x.translation.z - y.translation.z))});
      }
    }
    CHECK(worst < 1e-6);  // the importer reads back exactly the decoded keys
  }
}

TEST_CASE("decompress --into: wrong outputs exit 2, a clip of another asset exits 1 and writes nothing") {
  Scratch s("into_errors");
  compress_knight(s);
  const std::string walk = s / "clips/knight_Walk.animz";
  Run r = run_animz(s, {"decompress", walk, "--into", knight(), "-o", s / "walk.acl.sjson"});
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--into writes glTF"));
  r = run_animz(s, {"decompress", walk, "--into", knight(), "-o", s / "folder"});
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--into writes one file"));

  const std::string bvh = std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh";
  REQUIRE(run_animz(s, {"compress", bvh, "-o", s / "bvh.animz", "--quiet"}).code == 0);
  r = run_animz(s, {"decompress", walk, s / "bvh.animz", "--into", knight(), "-o", s / "mixed.glb"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "bvh.animz"));
  CHECK(contains(r.err, "has no animation named"));
  CHECK(!fs::exists(s.dir / "mixed.glb"));

  // --clip chooses among the FILEs by their clip's name; a pattern that matches none is an error.
  std::vector<std::string> all{"decompress"};
  for (const auto& e : fs::directory_iterator(s.dir / "clips")) all.push_back(e.path().string());
  std::vector<std::string> args = all;
  args.insert(args.end(), {"--into", knight(), "--clip", "W*", "-o", s / "walk_only.gltf"});
  r = run_animz(s, args);
  CHECK(r.code == 0);
  CHECK(contains(r.out, "1 of its 5 animation(s) decoded (Walk)"));
  args = all;
  args.insert(args.end(), {"--clip", "Run", "-o", s / "out"});
  r = run_animz(s, args);
  CHECK(r.code == 1);
  CHECK(contains(r.err, "--clip Run matches the clip of no FILE"));
  args = all;
  args.insert(args.end(), {"--clip", "Idle", "-o", s / "out"});
  CHECK(run_animz(s, args).code == 0);
  CHECK(fs::exists(s.dir / "out/knight_Idle.glb"));
  CHECK(!fs::exists(s.dir / "out/knight_Walk.glb"));
}

TEST_CASE("decompress --into: the Khronos glTF validator reports no errors, the GLB and the .gltf standing alone") {
  const NodeClient client;
  ANIMZ_REQUIRE_NODE(client);
  Scratch s("into_validator");
  compress_knight(s);
  std::vector<std::string> args{"decompress"};
  for (const auto& e : fs::directory_iterator(s.dir / "clips")) args.push_back(e.path().string());
  args.insert(args.end(), {"--into", knight(), "-o"});
  for (const char* name : {"all.glb", "all.gltf"}) {
    std::vector<std::string> a = args;
    a.push_back(s / name);
    REQUIRE(run_animz(s, a).code == 0);
    const nlohmann::json report = client.run(s, "validate.mjs", {s / name});
    INFO(name << ": " << report.dump());
    CHECK(report["errors"] == 0);
    CHECK(report["warnings"] == 0);
  }
  // The check can fail: the source itself refers to knight.bin and knight.png, which standing alone is an error.
  const nlohmann::json source = client.run(s, "validate.mjs", {knight()});
  CHECK(source["errors"].get<int>() > 0);
}

TEST_CASE("decompress --into: three.js's GLTFLoader plays Walk with the runtime's pose to 1e-5") {
  const NodeClient client;
  ANIMZ_REQUIRE_NODE(client);
  Scratch s("into_three");
  compress_knight(s);
  const std::string out = s / "walk.glb";
  REQUIRE(run_animz(s, {"decompress", s / "clips/knight_Walk.animz", "--into", knight(), "-o", out}).code == 0);
  RuntimeClip file(s / "clips/knight_Walk.animz");
  const double rate = file.view.sample_rate(), start = file.view.start_time();
  const uint32_t last = file.view.frame_count() - 1;
  REQUIRE(start > 0.0);  // the knight's clips start one frame in: the offset must be kept
  // Keyframes (three's times are float32 keys on the source's timeline) and points between them.
  std::vector<double> local;
  for (double f : {0.0, 1.0, 13.0, double(last), 0.5, 7.25, double(last) - 0.5}) local.push_back(f / rate);
  std::vector<std::string> args{out, "Walk"};
  for (double t : local) {
    const double key = std::fmod(t * rate, 1.0) == 0.0 ? double(float(start + t)) : start + t;
    args.push_back(nlohmann::json(key).dump());
  }
  const nlohmann::json three = client.run(s, "pose.mjs", args);
  CHECK(three["animations"].size() == 5);
  REQUIRE(three["images"].size() == 1);  // knight.png, embedded
  CHECK(three["images"][0]["width"] == 512);
  REQUIRE(three["poses"].size() == local.size());
  size_t compared = 0;
  for (size_t i = 0; i < local.size(); ++i) {
    const std::vector<animz::Transform> pose = file.pose(local[i]);
    for (const auto& [node, v] : three["poses"][i]["nodes"].items()) {
      const std::string name = three["names"][node];
      const int j = file.joint(name);
      INFO("t = " << local[i] << " s, node " << node << " '" << name << "'");
      REQUIRE(j >= 0);
      const animz::Transform& x = pose[size_t(j)];
      // q and -q are one rotation.
      const double sign = v[0].get<double>() * x.rotation.x + v[1].get<double>() * x.rotation.y +
                                  v[2].get<double>() * x.rotation.z + v[3].get<double>() * x.rotation.w < 0.0
                              ? -1.0
                              : 1.0;
      const double ours[10] = {sign * x.rotation.x, sign * x.rotation.y, sign * x.rotation.z, sign * x.rotation.w,
                               x.translation.x,     x.translation.y,     x.translation.z,     x.scale.x,
                               x.scale.y,           x.scale.z};
      for (int c = 0; c < 10; ++c) {
        INFO("component " << c << ": three " << v[c].get<double>() << ", animz " << ours[c]);
        CHECK(std::fabs(v[c].get<double>() - ours[c]) <= 1e-5);
      }
      ++compared;
    }
  }
  CHECK(compared >= 7 * 40);  // the Walk moves most of the knight's 51 joints
}

TEST_CASE("verify --timeline: the largest error at every frame and midpoint, whose maximum is max_error_mm") {
  Scratch s("timeline");
  require_file(knight());
  REQUIRE(run_animz(s, {"compress", knight(), "--clip", "Walk", "-o", s / "walk.animz", "--quiet"}).code == 0);
  const Run r = run_animz(s, {"verify", knight(), s / "walk.animz", "--json", "-", "--timeline"});
  REQUIRE(r.code == 0);
  const nlohmann::json f = nlohmann::json::parse(r.out)["files"][0];
  const std::vector<double> steps = f["timeline"]["max_error_mm"].get<std::vector<double>>();
  CHECK(steps.size() == 2 * f["frames"].get<size_t>() - 1);
  CHECK(f["timeline"]["step_s"].get<double>() == doctest::Approx(0.5 / f["sample_rate_hz"].get<double>()));
  CHECK(*std::max_element(steps.begin(), steps.end()) == doctest::Approx(f["max_error_mm"].get<double>()));
  CHECK(*std::min_element(steps.begin(), steps.end()) >= 0.0);
  // Without the flag the JSON stays small.
  const Run plain = run_animz(s, {"verify", knight(), s / "walk.animz", "--json", "-"});
  CHECK(!nlohmann::json::parse(plain.out)["files"][0].contains("timeline"));
}

namespace {

const std::string kMorphCube =
    "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";

// A small glTF of morph weights only, made here (tests/cli_gltf_test.cpp, so that these cases need no package):
// a triangle node "Face" with 3 named targets (smile, frown, open) and a node "Blink" with 1 unnamed target,
// one animation "Talk" of 21 LINEAR keys at 10 Hz: smooth curves and a blink that jumps 0 -> 1 -> 0 in a key.
// `poison` puts a NaN into Face's weights at key 5. The buffer is morph.bin beside it.
std::string write_morph_gltf(const Scratch& s, const std::string& name, bool poison = false) {
  std::vector<float> bin;
  auto block = [&](const std::vector<float>& v) {
    const size_t at = bin.size() * 4;
    bin.insert(bin.end(), v.begin(), v.end());
    return at;
  };
  const size_t keys = 21;
  std::vector<float> times, face, blink;
  for (size_t k = 0; k < keys; ++k) {
    const double t = double(k) / 10.0;
    times.push_back(float(t));
    face.insert(face.end(), {float(0.5 + 0.5 * std::sin(3.0 * t)), float(t / 2.0), float(k % 7 < 3 ? 0.0 : 0.8)});
    blink.push_back(k == 9 || k == 10 ? 1.0f : 0.0f);
  }
  if (poison) face[5 * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
  nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array();
  auto accessor = [&](const std::vector<float>& v, const char* type, size_t count, bool bounds) {
    const size_t at = block(v);
    views.push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", v.size() * 4}});
    nlohmann::json a = {{"bufferView", views.size() - 1}, {"componentType", 5126}, {"count", count}, {"type", type}};
    if (bounds) {
      const size_t n = v.size() / count;
      std::vector<float> lo(n, 1e30f), hi(n, -1e30f);
      for (size_t i = 0; i < v.size(); ++i) lo[i % n] = std::min(lo[i % n], v[i]), hi[i % n] = std::max(hi[i % n], v[i]);
      a["min"] = lo, a["max"] = hi;
    }
    accessors.push_back(a);
    return accessors.size() - 1;
  };
  const size_t pos = accessor({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3, true);
  std::vector<size_t> targets;
  for (int t = 0; t < 4; ++t) {
    std::vector<float> d(9, 0.0f);
    d[size_t(t % 3) * 3 + 2] = 0.1f * float(t + 1);  // target t lifts one corner
    targets.push_back(accessor(d, "VEC3", 3, true));
  }
  const size_t input = accessor(times, "SCALAR", keys, true);
  const size_t face_out = accessor(face, "SCALAR", face.size(), false);
  const size_t blink_out = accessor(blink, "SCALAR", blink.size(), false);
  auto prim = [&](std::vector<size_t> t) {
    nlohmann::json p = {{"attributes", {{"POSITION", pos}}}, {"targets", nlohmann::json::array()}};
    for (size_t a : t) p["targets"].push_back({{"POSITION", a}});
    return p;
  };
  const nlohmann::json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "animz cli_gltf_test"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"nodes", {{{"name", "Face"}, {"mesh", 0}}, {{"name", "Blink"}, {"mesh", 1}, {"translation", {2, 0, 0}}}}},
      {"meshes",
       {{{"primitives", {prim({targets[0], targets[1], targets[2]})}},
         {"weights", {0, 0, 0}},
         {"extras", {{"targetNames", {"smile", "frown", "open"}}}}},
        {{"primitives", {prim({targets[3]})}}, {"weights", {0}}}}},
      {"animations",
       {{{"name", "Talk"},
         {"samplers", {{{"input", input}, {"output", face_out}, {"interpolation", "LINEAR"}},
                       {{"input", input}, {"output", blink_out}, {"interpolation", "LINEAR"}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}},
                       {{"sampler", 1}, {"target", {{"node", 1}, {"path", "weights"}}}}}}}}},
      {"buffers", {{{"uri", name + ".bin"}, {"byteLength", bin.size() * 4}}}},
      {"bufferViews", views},
      {"accessors", accessors}};
  std::ofstream(s / (name + ".bin"), std::ios::binary).write(reinterpret_cast<const char*>(bin.data()),
                                                             std::streamsize(bin.size() * 4));
  std::ofstream(s / (name + ".gltf")) << doc.dump(1);
  return s / (name + ".gltf");
}

// The JSON part of a .gltf or .glb.
nlohmann::json gltf_json(const std::string& path) {
  const std::string bytes = read_text(path);
  if (bytes.rfind("glTF", 0) != 0) return nlohmann::json::parse(bytes);
  uint32_t length = 0;
  REQUIRE(bytes.size() >= 20);
  std::memcpy(&length, bytes.data() + 12, 4);
  REQUIRE(bytes.size() >= 20 + size_t(length));
  return nlohmann::json::parse(bytes.substr(20, length));
}

// The morph weights of `file` at every frame and midpoint of `rate` (the importer resampling the glTF at twice
// the rate: its own glTF interpolation, independent of the runtime), by track name.
std::map<std::string, std::vector<float>> weights_at_half_frames(const std::string& file, float rate) {
  animz::offline::ImportOptions o;
  o.sample_rate = 2.0 * rate;
  const animz::offline::Import imported = animz::offline::import_file(file, o);
  REQUIRE(imported.clips.size() == 1);
  std::map<std::string, std::vector<float>> out;
  for (const animz::offline::ScalarTrack& t : imported.clips[0].scalars) {
    REQUIRE(t.components == 1);
    out[t.name] = t.values;
  }
  return out;
}

// The weights channels of a glTF's first animation: node name -> (interpolation, output count / input count,
// the node's morph targets).
struct WeightsChannel {
  std::string interpolation;
  size_t values_per_key = 0, targets = 0;
};
std::map<std::string, WeightsChannel> weights_channels(const nlohmann::json& g) {
  std::map<std::string, WeightsChannel> out;
  const nlohmann::json& anim = g["animations"][0];
  for (const nlohmann::json& c : anim["channels"]) {
    if (c["target"]["path"] != "weights") continue;
    const nlohmann::json& node = g["nodes"][c["target"]["node"].get<size_t>()];
    const nlohmann::json& sampler = anim["samplers"][c["sampler"].get<size_t>()];
    WeightsChannel w;
    w.interpolation = sampler.value("interpolation", "LINEAR");
    w.values_per_key = g["accessors"][sampler["output"].get<size_t>()]["count"].get<size_t>() /
                       g["accessors"][sampler["input"].get<size_t>()]["count"].get<size_t>();
    w.targets = g["meshes"][node["mesh"].get<size_t>()]["primitives"][0]["targets"].size();
    out[node["name"]] = w;
  }
  return out;
}

// Compresses a glTF of morph weights only, decompresses it alone (.gltf) and --into the source (.glb), and checks
// both outputs against the source at every frame and midpoint (within the precision), their weights channels
// (LINEAR, keys x targets values) and, with node, the Khronos validator (0 errors) and three.js's
// morphTargetInfluences against the source's. Returns the worst error of the importer's reading of both outputs.
double morph_round_trip(const Scratch& s, const std::string& source, double precision, size_t expected_tracks) {
  const std::string packed = s / "morph.animz", alone = s / "alone.gltf", into = s / "into.glb";
  Run r = run_animz(s, {"compress", source, "-o", packed, "--quiet"});
  INFO("compress stderr:\n" << r.err);
  REQUIRE(r.code == 0);
  r = run_animz(s, {"decompress", packed, "-o", alone});
  INFO("decompress stdout:\n" << r.out << "\nstderr:\n" << r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, std::to_string(expected_tracks) + " scalar track(s)"));
  REQUIRE(run_animz(s, {"decompress", packed, "--into", source, "-o", into}).code == 0);

  const animz::offline::Import imported = animz::offline::import_file(source);
  REQUIRE(imported.clips.size() == 1);
  const animz::offline::Clip& clip = imported.clips[0];
  const float rate = clip.sample_rate;
  const auto want = weights_at_half_frames(source, rate);
  REQUIRE(want.size() == expected_tracks);
  double worst = 0.0, worst_frame = 0.0, worst_midpoint = 0.0;
  for (const std::string& out : {alone, into}) {
    INFO(out);
    const auto got = weights_at_half_frames(out, rate);
    REQUIRE(got.size() == want.size());
    for (const auto& [name, values] : want) {
      INFO("track " << name);
      REQUIRE(got.count(name) == 1);
      REQUIRE(got.at(name).size() == values.size());
      REQUIRE(values.size() == 2 * size_t(clip.frame_count) - 1);  // every frame and midpoint
      for (size_t i = 0; i < values.size(); ++i) {
        const double e = std::fabs(got.at(name)[i] - values[i]);
        worst = std::max(worst, e);
        (i % 2 ? worst_midpoint : worst_frame) = std::max(i % 2 ? worst_midpoint : worst_frame, e);
      }
    }
    // glTF's weights channels: LINEAR, one value per target per key, on the node with the targets.
    const auto channels = weights_channels(gltf_json(out)), source_channels = weights_channels(gltf_json(source));
    CHECK(channels.size() == source_channels.size());
    for (const auto& [node, w] : source_channels) {
      INFO("node " << node);
      REQUIRE(channels.count(node) == 1);
      CHECK(channels.at(node).interpolation == "LINEAR");
      CHECK(channels.at(node).targets == w.targets);
      CHECK(channels.at(node).values_per_key == w.targets);
    }
  }
  CHECK(worst <= precision * (1.0 + 1e-4));
  MESSAGE(source << " after compress and decompress (read back by the importer): worst weight error " << worst_frame
                 << " at frames, " << worst_midpoint << " at midpoints");

  const NodeClient client;
  if (const std::string why = client.missing(); !why.empty()) {
    std::cout << "animz-skip (the validator and three.js part): " << why << std::endl;
    return worst;
  }
  for (const std::string& out : {alone, into}) {
    const nlohmann::json report = client.run(s, "validate.mjs", {out});
    INFO(out << ": " << report.dump());
    CHECK(report["errors"] == 0);
  }
  // three.js plays the source and both outputs: the same morphTargetInfluences within the precision.
  std::vector<std::string> times;
  for (uint32_t step = 0; step < 2 * clip.frame_count - 1; ++step)
    times.push_back(nlohmann::json(clip.start_time + step * 0.5 / rate).dump());
  auto play = [&](const std::string& file) {
    std::vector<std::string> args{file, clip.name};
    args.insert(args.end(), times.begin(), times.end());
    const nlohmann::json three = client.run(s, "pose.mjs", args);
    std::map<std::string, std::vector<std::vector<double>>> by_name;  // node name -> weights at each time
    for (const nlohmann::json& pose : three["poses"])
      for (const auto& [node, w] : pose["weights"].items()) by_name[three["names"][node]].push_back(w.get<std::vector<double>>());
    return by_name;
  };
  const auto reference = play(source);
  REQUIRE(reference.size() == weights_channels(gltf_json(source)).size());
  for (const std::string& out : {alone, into}) {
    const auto played = play(out);
    double three_worst = 0.0;
    for (const auto& [node, steps] : reference) {
      INFO(out << " node " << node);
      REQUIRE(played.count(node) == 1);
      REQUIRE(played.at(node).size() == steps.size());
      for (size_t i = 0; i < steps.size(); ++i) {
        REQUIRE(played.at(node)[i].size() == steps[i].size());
        for (size_t k = 0; k < steps[i].size(); ++k)
          three_worst = std::max(three_worst, std::fabs(played.at(node)[i][k] - steps[i][k]));
      }
    }
    MESSAGE(out << ": three.js's worst morph weight difference from the source's " << three_worst);
    CHECK(three_worst <= precision * (1.0 + 1e-4));
  }
  return worst;
}

}  // namespace

TEST_CASE("decompress: AnimatedMorphCube's morph weights back to glTF within 0.001 at every frame and midpoint") {
  require_file(kMorphCube);
  Scratch s("morph_cube");
  const double worst = morph_round_trip(s, kMorphCube, 0.001, 2);
  MESSAGE("AnimatedMorphCube after compress and decompress: worst weight error " << worst);
  // The artist's mesh is kept by --into: the cube's 24 vertices and its 2 targets.
  const nlohmann::json g = gltf_json(s / "into.glb");
  CHECK(g["meshes"][0]["primitives"][0]["targets"].size() == 2);
  CHECK(g["accessors"][g["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["count"] == 24);
}

TEST_CASE("decompress: a generated glTF of morph weights (named and unnamed targets, two nodes) round trips") {
  Scratch s("morph_generated");
  const std::string source = write_morph_gltf(s, "morph");
  const animz::offline::Import imported = animz::offline::import_file(source);
  REQUIRE(imported.clips.size() == 1);
  std::vector<std::string> names;
  for (const auto& t : imported.clips[0].scalars) names.push_back(t.name);
  CHECK(names == std::vector<std::string>{"Face/smile", "Face/frown", "Face/open", "Blink/0"});
  const double worst = morph_round_trip(s, source, 0.001, 4);
  MESSAGE("generated morph glTF after compress and decompress: worst weight error " << worst);
  // Alone, each node's targets are a placeholder mesh named like the node, its target names kept.
  const nlohmann::json g = gltf_json(s / "alone.gltf");
  CHECK(g["meshes"][0]["extras"]["targetNames"] == nlohmann::json({"smile", "frown", "open"}));
  CHECK(!g.contains("skins"));  // no joint, no skin
}

TEST_CASE("compress: a NaN in a glTF weights channel is one line naming the file, the animation and the channel") {
  Scratch s("morph_nan");
  const std::string source = write_morph_gltf(s, "morph_nan", true);
  const Run r = run_animz(s, {"compress", source, "-o", s / "nan.animz"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "morph_nan.gltf"));
  CHECK(contains(r.err, "animation 'Talk' channel 0 output"));
  CHECK(contains(r.err, "NaN"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(!fs::exists(s.dir / "nan.animz"));
}
