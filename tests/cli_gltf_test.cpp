// `animz decompress --into SOURCE.gltf`: the artist's asset written again with decoded clips, checked by animz's
// own importer and by two clients from the glTF ecosystem run under node: the Khronos validator (npm
// gltf-validator) and three.js's GLTFLoader + AnimationMixer (npm three), whose pose must equal the runtime's.
// scripts/setup.sh installs the npm packages outside the source tree; without node or them, those cases skip.
#include <animz/compression/import.h>
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/clip_view.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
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
