// animz-view, run as a subprocess: headless renders of the knight and a CMU clip (size, coverage, motion,
// the error overlay's colours, reference images) and the window build under xvfb-run.
// Set ANIMZ_UPDATE_REFERENCES=1 to rewrite tests/reference_images from this build's renders.
#include "test_data.h"

#include <animz/compression/additive.h>
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>

#include <stb_image.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sys/wait.h>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kViewer = ANIMZ_VIEW_EXE;
const std::string kXvfbRun = ANIMZ_XVFB_RUN;  // empty when CMake did not find it
const std::string kReferenceDir = ANIMZ_REFERENCE_DIR;
const std::string kCmu = animz::test::kBvhDir + "/01_01.bvh";

// The renderer's clear colour (DrawSettings::background), 8-bit.
constexpr int kBackground[3] = {36, 38, 43};

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  const uint8_t* at(int x, int y) const { return &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
};

Image load_png(const std::string& path) {
  Image image;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &image.width, &image.height, &channels, 3);
  INFO("reading " << path);
  REQUIRE(data != nullptr);
  image.rgb.assign(data, data + size_t(image.width) * size_t(image.height) * 3);
  stbi_image_free(data);
  return image;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

// Runs the viewer with args and returns its exit status; its output (in DIR/log.txt) is shown when the status
// is not `expect`.
int run_viewer(const std::string& args, const std::string& dir, const std::string& prefix = "", int expect = 0) {
  fs::create_directories(dir);
  const std::string log = dir + "/log.txt";
  const std::string command = prefix + quote(kViewer) + " " + args + " >" + quote(log) + " 2>&1";
  const int status = std::system(command.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != expect) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    MESSAGE(command << " exited " << code << ":\n" << text.str());
  }
  return code;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  INFO("reading " << path);
  REQUIRE(in.good());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct FrameRecord {
  int frame = 0;
  int bbox[4] = {};
  double max_joint_error_mm = 0, max_vertex_error_mm = 0;
};

// The per-frame records of frames.json (the viewer writes one record per line).
std::vector<FrameRecord> frame_records(const std::string& json) {
  std::vector<FrameRecord> out;
  const std::regex re(R"re(\{"frame": (\d+),.*"max_joint_error_mm": ([0-9.eE+-]+),.*"max_vertex_error_mm": ([0-9.eE+-]+),.*"bbox_px": \[(\d+), (\d+), (\d+), (\d+)\]\})re");
  std::istringstream lines(json);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, re)) continue;
    FrameRecord r;
    r.frame = std::stoi(m[1]);
    r.max_joint_error_mm = std::stod(m[2]);
    r.max_vertex_error_mm = std::stod(m[3]);
    for (int i = 0; i < 4; ++i) r.bbox[i] = std::stoi(m[size_t(4 + i)]);
    out.push_back(r);
  }
  return out;
}

std::string frame_png(const std::string& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%04d.png", frame);
  return dir + name;
}

bool is_background(const uint8_t* p) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(p[c]) - kBackground[c]) > 10) return false;
  return true;
}

// Share of the pixels inside the box that are not background, and share of those outside that are not.
void coverage(const Image& image, const int box[4], double& inside, double& outside) {
  size_t in = 0, in_total = 0, out = 0, out_total = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const bool within = x >= box[0] && x < box[2] && y >= box[1] && y < box[3];
      const bool drawn = !is_background(image.at(x, y));
      (within ? in_total : out_total) += 1;
      if (drawn) (within ? in : out) += 1;
    }
  inside = in_total ? double(in) / double(in_total) : 0.0;
  outside = out_total ? double(out) / double(out_total) : 0.0;
}

size_t differing_pixels(const Image& a, const Image& b, int tolerance) {
  size_t n = 0;
  for (size_t i = 0; i + 2 < a.rgb.size(); i += 3)
    for (size_t c = 0; c < 3; ++c)
      if (std::abs(int(a.rgb[i + c]) - int(b.rgb[i + c])) > tolerance) {
        ++n;
        break;
      }
  return n;
}

// Shares of the character's pixels whose hue is red (the overlay's far end) or green (within the bound). By
// channel ratios, so that shading and antialiasing do not matter.
void hue_shares(const Image& image, double& red, double& green) {
  size_t r = 0, g = 0, drawn = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (is_background(&image.rgb[i])) continue;
    const double R = image.rgb[i], G = image.rgb[i + 1], B = image.rgb[i + 2];
    ++drawn;
    if (R > 1.6 * G && R > 1.6 * B) ++r;
    if (G > 1.3 * R && G > 1.3 * B) ++g;
  }
  red = drawn ? double(r) / double(drawn) : 0.0;
  green = drawn ? double(g) / double(drawn) : 0.0;
}

// Headless frames of one clip, checked for size, coverage and motion. Returns the records.
std::vector<FrameRecord> check_headless(const std::string& source, const std::string& clip_args, const std::string& dir,
                                        int first, int second) {
  const int width = 160, height = 120;
  const std::string frames = std::to_string(first) + ":" + std::to_string(second + 1) + ":" + std::to_string(second - first);
  REQUIRE(run_viewer(quote(source) + " " + clip_args + " --headless --no-floor --size 160x120 --frames " + frames +
                         " --out " + quote(dir),
                     dir) == 0);
  const std::vector<FrameRecord> records = frame_records(read_text(dir + "/frames.json"));
  REQUIRE(records.size() == 2);
  Image images[2];
  for (int i = 0; i < 2; ++i) {
    const FrameRecord& r = records[size_t(i)];
    CHECK(r.frame == (i == 0 ? first : second));
    images[i] = load_png(frame_png(dir, r.frame));
    CHECK(images[i].width == width);
    CHECK(images[i].height == height);
    // The character is framed: a box of plausible size, mostly filled, and nothing drawn outside it.
    const int box_w = r.bbox[2] - r.bbox[0], box_h = r.bbox[3] - r.bbox[1];
    CHECK(box_h >= height / 6);
    CHECK(box_w >= 3);
    double inside = 0, outside = 0;
    coverage(images[i], r.bbox, inside, outside);
    INFO("frame " << r.frame << ": box " << box_w << "x" << box_h << ", covered " << inside << ", outside " << outside);
    CHECK(inside > 0.12);
    CHECK(inside < 0.95);
    CHECK(outside < 0.01);
  }
  // A different pose is a different picture.
  CHECK(differing_pixels(images[0], images[1], 24) > size_t(width * height) / 200);
  return records;
}

// Compares against tests/reference_images/NAME (or rewrites it with ANIMZ_UPDATE_REFERENCES=1). Same software
// renderer everywhere, so the tolerance only absorbs rounding differences between llvmpipe builds.
void check_reference(const std::string& png, const std::string& name) {
  const std::string reference = kReferenceDir + "/" + name;
  if (const char* update = std::getenv("ANIMZ_UPDATE_REFERENCES"); update && std::string(update) == "1") {
    fs::create_directories(kReferenceDir);
    fs::copy_file(png, reference, fs::copy_options::overwrite_existing);
    MESSAGE("updated " << reference);
    return;
  }
  INFO("reference " << reference << " (ANIMZ_UPDATE_REFERENCES=1 rewrites it)");
  REQUIRE(fs::exists(reference));
  const Image a = load_png(png), b = load_png(reference);
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  double total = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) total += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  const double mean = total / double(a.rgb.size());
  const size_t off = differing_pixels(a, b, 48);
  INFO("mean difference " << mean << ", pixels off by more than 48: " << off);
  CHECK(mean < 1.5);
  CHECK(off <= a.rgb.size() / 3 / 100);
}

}  // namespace

TEST_CASE("viewer: knight headless frames are framed, covered and move") {
  animz::test::require_file(animz::test::kKnight);
  const auto records = check_headless(animz::test::kKnight, "--clip Walk", "viewer_out/knight", 0, 8);
  const std::string json = read_text("viewer_out/knight/frames.json");
  CHECK(json.find("\"joints\": 51") != std::string::npos);
  CHECK(json.find("\"generated_body\": false") != std::string::npos);
  CHECK(records[0].max_joint_error_mm == 0.0);  // no lossy clip: raw against itself
}

TEST_CASE("viewer: CMU BVH gets a capsule body, framed, covered and moving") {
  animz::test::require_file(kCmu);
  check_headless(kCmu, "", "viewer_out/cmu", 0, 120);
  const std::string json = read_text("viewer_out/cmu/frames.json");
  CHECK(json.find("\"joints\": 31") != std::string::npos);
  CHECK(json.find("\"generated_body\": true") != std::string::npos);
}

TEST_CASE("viewer: the overlay is green at the default bound and red at a 5 cm bound") {
  animz::test::require_file(animz::test::kKnight);
  const std::string common = quote(animz::test::kKnight) +
                             " --clip Walk --show compressed --overlay --no-floor --headless --size 160x120 --frames 8:9";
  REQUIRE(run_viewer(common + " --compress --out viewer_out/green", "viewer_out/green") == 0);
  REQUIRE(run_viewer(common + " --threshold 50 --out viewer_out/red", "viewer_out/red") == 0);

  const auto green = frame_records(read_text("viewer_out/green/frames.json"));
  const auto red = frame_records(read_text("viewer_out/red/frames.json"));
  REQUIRE(green.size() == 1);
  REQUIRE(red.size() == 1);
  // The knight has a skinned mesh, so the viewer compresses with the mesh metric: the bound holds on its
  // vertices (the overlay), not on rig controls that skin nothing (their joint error is free).
  CHECK(green[0].max_vertex_error_mm > 0.0);
  CHECK(green[0].max_vertex_error_mm <= 0.1001);
  CHECK(red[0].max_vertex_error_mm > 5.0);   // a 5 cm bound lets errors well past 10x the 0.1 mm heat scale
  CHECK(red[0].max_vertex_error_mm <= 50.01);

  double r = 0, g = 0;
  hue_shares(load_png(frame_png("viewer_out/green", 8)), r, g);
  INFO("default bound: red " << r << ", green " << g);
  CHECK(g > 0.75);
  CHECK(r < 0.03);
  hue_shares(load_png(frame_png("viewer_out/red", 8)), r, g);
  INFO("5 cm bound: red " << r << ", green " << g);
  CHECK(r > 0.5);
  CHECK(g < 0.1);
}

TEST_CASE("viewer: a compressed file opens beside its source, stays within its bound, and streams") {
  animz::test::require_file(animz::test::kKnight);
  const animz::offline::Import imported = animz::offline::import_file(animz::test::kKnight);
  const animz::offline::Clip* walk = nullptr;
  for (const animz::offline::Clip& c : imported.clips)
    if (c.name == "Walk") walk = &c;
  REQUIRE(walk != nullptr);
  fs::create_directories("viewer_out/file");
  animz::offline::write_file_atomic("viewer_out/file/walk.animz", animz::offline::compress(*walk));
  // No --clip: the viewer finds the clip the file was made from.
  REQUIRE(run_viewer(quote(animz::test::kKnight) +
                         " --compressed viewer_out/file/walk.animz --headless --size 64x48 --frames 0:33:8 --out viewer_out/file",
                     "viewer_out/file") == 0);
  const std::string json = read_text("viewer_out/file/frames.json");
  CHECK(json.find("\"clip\": \"Walk\"") != std::string::npos);
  CHECK(json.find("\"lossy\": \"walk.animz\"") != std::string::npos);
  const auto records = frame_records(json);
  REQUIRE(records.size() == 5);
  for (const FrameRecord& r : records) CHECK(r.max_joint_error_mm <= 0.1001);

  // Through animz::streaming (the file read with pread by the streamer's I/O thread) the poses are the same
  // bits, so the pictures are the same pixels.
  REQUIRE(run_viewer(quote(animz::test::kKnight) +
                         " --compressed viewer_out/file/walk.animz --stream --headless --size 64x48 --frames 0:33:8"
                         " --out viewer_out/file_streamed",
                     "viewer_out/file_streamed") == 0);
  const std::string streamed = read_text("viewer_out/file_streamed/frames.json");
  CHECK(streamed.find("\"streamed\": true") != std::string::npos);
  for (int f = 0; f < 33; f += 8) {
    INFO("frame " << f);
    const Image direct = load_png(frame_png("viewer_out/file", f)), played = load_png(frame_png("viewer_out/file_streamed", f));
    CHECK(direct.rgb == played.rgb);
  }
}

TEST_CASE("viewer: headless renders match the reference images") {
  animz::test::require_file(animz::test::kKnight);
  animz::test::require_file(kCmu);
  REQUIRE(run_viewer(quote(animz::test::kKnight) + " --clip Walk --headless --size 160x120 --frames 8:9 --out viewer_out/ref_knight",
                     "viewer_out/ref_knight") == 0);
  check_reference(frame_png("viewer_out/ref_knight", 8), "knight_walk_8.png");
  REQUIRE(run_viewer(quote(kCmu) + " --bones --headless --size 160x120 --frames 120:121 --out viewer_out/ref_cmu",
                     "viewer_out/ref_cmu") == 0);
  check_reference(frame_png("viewer_out/ref_cmu", 120), "cmu_01_01_120.png");
}

// Mean channel difference and pixels off by more than 48, the reference images' tolerance (check_reference).
bool within_reference_tolerance(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) return false;
  double total = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) total += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  const double mean = total / double(a.rgb.size());
  const size_t off = differing_pixels(a, b, 48);
  INFO("mean difference " << mean << ", pixels off by more than 48: " << off);
  return mean < 1.5 && off <= a.rgb.size() / 3 / 100;
}

// Values of a flat JSON array field ("name": [a, b, ...]) on one line.
std::vector<double> json_array(const std::string& line, const std::string& name) {
  std::vector<double> out;
  const size_t at = line.find("\"" + name + "\": [");
  if (at == std::string::npos) return out;
  std::istringstream in(line.substr(at + name.size() + 5, line.find(']', at) - (at + name.size() + 5)));
  for (std::string v; std::getline(in, v, ',');) out.push_back(std::stod(v));
  return out;
}

// A number field ("name": value) of a JSON text, the first one; NaN when absent.
double json_field(const std::string& json, const std::string& name) {
  const size_t at = json.find("\"" + name + "\": ");
  return at == std::string::npos ? std::nan("") : std::stod(json.substr(at + name.size() + 4));
}

const std::string kMorphCube =
    "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";

TEST_CASE("viewer: the morph cube is deformed by its decoded weights") {
  animz::test::require_file(kMorphCube);
  const std::string common = quote(kMorphCube) + " --compress --no-overlay --no-floor --headless --size 160x120 --frames 0:121:60";
  REQUIRE(run_viewer(common + " --show compressed --out viewer_out/morph", "viewer_out/morph") == 0);
  REQUIRE(run_viewer(common + " --show raw --out viewer_out/morph_raw", "viewer_out/morph_raw") == 0);
  const std::string json = read_text("viewer_out/morph/frames.json");
  CHECK(json.find("\"joints\": 0") != std::string::npos);
  CHECK(json.find("\"morph_targets\": 2") != std::string::npos);
  CHECK(json.find("\"name\": \"AnimatedMorphCube/0\", \"components\": 1, \"precision\": 0.001") != std::string::npos);

  // Every frame's decoded weights are within the tracks' precision (0.001) of the raw ones, and the weights
  // change over the clip.
  std::vector<std::vector<double>> raw_weights;
  std::istringstream lines(json);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("\"frame\": ") == std::string::npos) continue;
    const std::vector<double> raw = json_array(line, "scalars_raw"), decoded = json_array(line, "scalars_decoded");
    REQUIRE(raw.size() == 2);
    REQUIRE(decoded.size() == 2);
    for (size_t i = 0; i < 2; ++i) CHECK(std::fabs(raw[i] - decoded[i]) <= 0.001);
    raw_weights.push_back(raw);
  }
  REQUIRE(raw_weights.size() == 3);  // frames 0, 60, 120
  CHECK(raw_weights[0][0] == 0.0);
  CHECK(raw_weights[1][0] > 0.5);  // frame 60 morphs towards target 0

  // Where the weights differ the picture differs; the decoded weights draw what the raw ones draw, within the
  // reference tolerance (a weight error of 0.001 moves a vertex by at most 0.1% of the target's 1.9 m).
  const Image frame0 = load_png(frame_png("viewer_out/morph", 0)), frame60 = load_png(frame_png("viewer_out/morph", 60));
  CHECK(differing_pixels(frame0, frame60, 24) > size_t(160 * 120) / 50);
  for (int f : {0, 60, 120}) {
    INFO("frame " << f << ", decoded against raw weights");
    CHECK(within_reference_tolerance(load_png(frame_png("viewer_out/morph", f)), load_png(frame_png("viewer_out/morph_raw", f))));
  }
  check_reference(frame_png("viewer_out/morph_raw", 60), "morph_cube_60.png");

  // The panel with the tracks' curves draws too (headless --ui runs the window's panel code).
  REQUIRE(run_viewer(quote(kMorphCube) + " --compress --ui --headless --size 480x320 --frames 60:61 --out viewer_out/morph_ui",
                     "viewer_out/morph_ui") == 0);
  CHECK(load_png(frame_png("viewer_out/morph_ui", 60)).width == 480);
}

TEST_CASE("viewer: an additive layer over a base clip, with a weight") {
  animz::test::require_file(animz::test::kKnight);
  const std::string base = quote(animz::test::kKnight) + " --clip Idle --no-overlay --no-floor --headless --size 160x120 --frames 0:21:10";
  const std::string layer = base + " --additive Attack --additive-base Idle@0 --show compressed";
  REQUIRE(run_viewer(base + " --out viewer_out/idle", "viewer_out/idle") == 0);
  REQUIRE(run_viewer(layer + " --additive-weight 0 --out viewer_out/additive_0", "viewer_out/additive_0") == 0);
  REQUIRE(run_viewer(layer + " --additive-weight 0.5 --out viewer_out/additive_05", "viewer_out/additive_05") == 0);
  REQUIRE(run_viewer(layer + " --out viewer_out/additive_1", "viewer_out/additive_1") == 0);  // weight 1: the default

  for (int f : {0, 10, 20}) {
    INFO("frame " << f);
    const Image idle = load_png(frame_png("viewer_out/idle", f));
    // Weight 0 leaves the base pose as it is, bit for bit (AdditiveJob), so the decoded layer draws the same pixels.
    CHECK(load_png(frame_png("viewer_out/additive_0", f)).rgb == idle.rgb);
    CHECK(differing_pixels(load_png(frame_png("viewer_out/additive_1", f)), idle, 24) > size_t(160 * 120) / 100);
  }

  // The layer was compressed with the knight's mesh metric over Idle@0: base + decoded layer against base + raw
  // layer stays within 0.1 mm on every vertex at weight 1, about half of that at 0.5, and 0 at weight 0.
  const std::string json1 = read_text("viewer_out/additive_1/frames.json");
  CHECK(json1.find("\"additive\": {\"clip\": \"Attack\", \"base\": \"Idle@0\", \"weight\": 1") != std::string::npos);
  CHECK(json1.find("\"compress_metric\": \"mesh\"") != std::string::npos);
  CHECK(json_field(json1, "compress_mesh_max_mm") <= 0.1);
  // The timeline is the longer of the two: Idle (21 frames) holds its last frame while Attack (31) plays on.
  CHECK(json_field(json1, "timeline_frames") == 31.0);
  const auto at0 = frame_records(read_text("viewer_out/additive_0/frames.json"));
  const auto at05 = frame_records(read_text("viewer_out/additive_05/frames.json"));
  const auto at1 = frame_records(json1);
  REQUIRE(at0.size() == 3);
  REQUIRE(at05.size() == 3);
  REQUIRE(at1.size() == 3);
  for (size_t i = 0; i < 3; ++i) {
    INFO("frame " << at1[i].frame << ": " << at0[i].max_vertex_error_mm << " / " << at05[i].max_vertex_error_mm << " / "
                  << at1[i].max_vertex_error_mm << " mm at weights 0 / 0.5 / 1");
    CHECK(at0[i].max_vertex_error_mm == 0.0);
    CHECK(at1[i].max_vertex_error_mm > 0.0);
    CHECK(at1[i].max_vertex_error_mm <= 0.1);
    CHECK(at1[i].max_joint_error_mm <= 0.1);  // the mesh metric keeps rig controls within a 3 cm shell too
    CHECK(at05[i].max_vertex_error_mm > 0.0);
    CHECK(at05[i].max_vertex_error_mm < at1[i].max_vertex_error_mm);
  }
  REQUIRE(run_viewer(quote(animz::test::kKnight) +
                         " --clip Idle --additive Attack --additive-base Idle@0 --additive-weight 0.5 --ui --headless"
                         " --size 480x320 --frames 25:26 --out viewer_out/additive_ui",
                     "viewer_out/additive_ui") == 0);
}

TEST_CASE("viewer: an additive .animz file plays over the base it is named with") {
  animz::test::require_file(animz::test::kKnight);
  const animz::offline::Import imported = animz::offline::import_file(animz::test::kKnight);
  const animz::offline::Clip *attack = nullptr, *idle = nullptr;
  for (const animz::offline::Clip& c : imported.clips) {
    if (c.name == "Attack") attack = &c;
    if (c.name == "Idle") idle = &c;
  }
  REQUIRE(attack != nullptr);
  REQUIRE(idle != nullptr);
  // As `animz compress knight.gltf --clip Attack --additive-base knight.gltf:Idle@0` makes it, but with the
  // library's default metric (joints; the CLI takes the knight's mesh metric).
  const std::vector<animz::Transform> base = animz::offline::base_pose(*idle, 0.0, "Idle@0");
  animz::offline::CompressSettings settings;
  settings.additive_base = base;
  fs::create_directories("viewer_out/additive_file");
  const std::string file = "viewer_out/additive_file/attack_add.animz";
  animz::offline::write_file_atomic(file, animz::offline::compress(animz::offline::make_additive(*attack, base, "Attack"), settings));

  const std::string common = quote(animz::test::kKnight) +
                             " --clip Idle --no-overlay --no-floor --headless --size 160x120 --frames 0:21:10 --additive " + quote(file);
  REQUIRE(run_viewer(common + " --additive-base Idle@0 --show compressed --out viewer_out/additive_file", "viewer_out/additive_file") == 0);
  const std::string json = read_text("viewer_out/additive_file/frames.json");
  CHECK(json.find("\"additive\": {\"clip\": \"Attack\", \"base\": \"Idle@0\", \"weight\": 1, \"file\": ") != std::string::npos);
  const auto records = frame_records(json);
  REQUIRE(records.size() == 3);
  // At frame 0 Idle is its first frame, the base the file was bounded over: within the bound (joint metric).
  CHECK(records[0].max_joint_error_mm > 0.0);
  CHECK(records[0].max_joint_error_mm <= 0.1001);
  // The file's layer moves the knight as the in-process one does: the same picture within the reference tolerance.
  REQUIRE(run_viewer(quote(animz::test::kKnight) +
                         " --clip Idle --no-overlay --no-floor --headless --size 160x120 --frames 0:21:10"
                         " --additive Attack --additive-base Idle@0 --show compressed --out viewer_out/additive_here",
                     "viewer_out/additive_here") == 0);
  for (int f : {0, 10, 20}) {
    INFO("frame " << f);
    CHECK(within_reference_tolerance(load_png(frame_png("viewer_out/additive_file", f)),
                                     load_png(frame_png("viewer_out/additive_here", f))));
  }
  // The file does not record its base: naming none is a usage error; a file that is not additive is refused.
  CHECK(run_viewer(common, "viewer_out/additive_file_usage", "", 2) == 2);
  const std::string plain = "viewer_out/additive_file/attack.animz";
  animz::offline::write_file_atomic(plain, animz::offline::compress(*attack));
  CHECK(run_viewer(quote(animz::test::kKnight) + " --headless --size 32x32 --frames 1 --additive " + quote(plain) +
                       " --additive-base Idle@0 --out viewer_out/additive_file_plain",
                   "viewer_out/additive_file_plain", "", 1) == 1);
  CHECK(read_text("viewer_out/additive_file_plain/log.txt").find("not an additive clip") != std::string::npos);
}

TEST_CASE("viewer: the window build runs under xvfb-run and takes a screenshot") {
  animz::test::require_file(animz::test::kKnight);
  INFO("xvfb-run is part of the project's setup (package xvfb)");
  REQUIRE(!kXvfbRun.empty());
  const std::string shot = "viewer_out/window/shot.png";
  fs::create_directories("viewer_out/window");
  fs::remove(shot);
  REQUIRE(run_viewer(quote(animz::test::kKnight) + " --compress --size 480x360 --frames 5 --screenshot " + quote(shot),
                     "viewer_out/window", quote(kXvfbRun) + " -a ") == 0);
  const Image image = load_png(shot);
  CHECK(image.width == 480);
  CHECK(image.height == 360);
  // The panel and the character both drew: plenty of pixels that are not the clear colour, in several colours.
  double inside = 0, outside = 0;
  const int whole[4] = {0, 0, image.width, image.height};
  coverage(image, whole, inside, outside);
  CHECK(inside > 0.2);
  double red = 0, green = 0;
  hue_shares(image, red, green);
  CHECK(green > 0.01);  // the overlay is on by default with a compressed clip
}

TEST_CASE("viewer: bad arguments exit 2 and bad files exit 1") {
  CHECK(run_viewer("--frames 3:1 x.gltf --headless", "viewer_out/usage", "", 2) == 2);
  CHECK(run_viewer("--no-such-option x.gltf", "viewer_out/usage", "", 2) == 2);
  CHECK(run_viewer("viewer_out/usage/missing.gltf --headless", "viewer_out/usage", "", 1) == 1);
  CHECK(run_viewer("x.gltf --additive A --additive-weight 2 --headless", "viewer_out/usage", "", 2) == 2);
  CHECK(run_viewer("x.gltf --additive A --additive-weight nan --headless", "viewer_out/usage", "", 2) == 2);
  CHECK(run_viewer("x.gltf --additive-base Idle@0 --headless", "viewer_out/usage", "", 2) == 2);
  if (fs::exists(animz::test::kKnight)) {
    const std::string knight = quote(animz::test::kKnight) + " --headless --size 32x32 --frames 1";
    CHECK(run_viewer(knight + " --additive NoSuchClip", "viewer_out/usage", "", 2) == 2);
    CHECK(run_viewer(knight + " --additive Attack --additive-base Idle@99", "viewer_out/usage", "", 2) == 2);
    CHECK(run_viewer(knight + " --additive Attack --additive-base Idle@x", "viewer_out/usage", "", 2) == 2);
  }
}
