// The animz command-line tool, run as a subprocess: compress -> info -> verify -> decompress round trips on real
// clips, exit codes and messages for wrong arguments and damaged files, and atomic output.
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/runtime/checksum.h>
#include <animz/runtime/detail/header_layout.h>
#include <animz/runtime/clip_view.h>
#include <animz/runtime/format.h>
#include <animz/runtime/inspect.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "gltf_builder.h"
#include "skinning.h"
#include "test_data.h"

using namespace animz::test;

namespace animz {
// The file-name rule of tools/naming.h, written out again so the test does not share the code it checks.
std::string cli_test_sanitize(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_' ? c : '_';
  return out;
}
}  // namespace animz

namespace {

const std::string kWalk = std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh";
const std::string kCmu = animz::test::kBvhDir + "/01_01.bvh";

// The whole chain on one source clip.
void round_trip(const std::string& source, const std::string& tag) {
  Scratch s("round_trip_" + tag);
  const std::string file = s / (tag + ".animz");
  Run r = run_animz(s, {"compress", source, "-o", file});
  INFO("animz stdout:\n" << r.out << "\nstderr:\n" << r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "max error (mm)"));
  CHECK(contains(r.out, "1 clip(s) from 1 file(s)"));
  REQUIRE(fs::exists(file));

  r = run_animz(s, {"info", file});
  CHECK(r.code == 0);
  const animz::offline::Import imported = animz::offline::import_file(source);
  const animz::offline::Clip& raw = imported.clips.at(0);
  CHECK(contains(r.out, std::to_string(raw.joint_count()) + " (skeleton embedded)"));
  CHECK(contains(r.out, std::to_string(raw.frame_count) + " at"));
  CHECK(contains(r.out, "bit rates"));
  CHECK(contains(r.out, raw.skeleton.names[0]));

  r = run_animz(s, {"verify", source, file});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "bound held"));
  CHECK(contains(r.out, "100.000%"));

  // Each decoded export reads back as the decoded clip itself: verifying the file against it is exact to
  // float rounding, far under a 1 micrometre bound.
  for (const char* ext : {".acl.sjson", ".gltf", ".glb"}) {
    CAPTURE(ext);
    const std::string decoded = s / (tag + "_decoded" + ext);
    r = run_animz(s, {"decompress", file, "-o", decoded});
    INFO("animz stdout:\n" << r.out << "\nstderr:\n" << r.err);
    REQUIRE(r.code == 0);
    const animz::offline::Import back = animz::offline::import_file(decoded);
    REQUIRE(back.clips.size() == 1);
    CHECK(back.clips[0].frame_count == raw.frame_count);
    CHECK(back.clips[0].joint_count() == raw.joint_count());
    CHECK(back.clips[0].skeleton.names == raw.skeleton.names);
    r = run_animz(s, {"verify", decoded, file, "--threshold", "0.001"});
    CHECK(r.code == 0);
  }
}

}  // namespace

TEST_CASE("round trip on CMU 01_01 (BVH)") {
  animz::test::require_file(kCmu);
  round_trip(kCmu, "cmu");
}

TEST_CASE("round trip on the procedural walk") {
  if (!fs::exists(kWalk)) {
    std::cout << "animz-skip: " << kWalk << " is absent" << std::endl;
    return;
  }
  round_trip(kWalk, "walk");
}

TEST_CASE("a multi-clip glTF goes to a folder, one file per clip, and verify picks a clip by name") {
  animz::test::require_file(animz::test::kKnight);
  Scratch s("gltf");
  const std::string out = s / "knight";
  Run r = run_animz(s, {"compress", animz::test::kKnight, "-o", out, "-j", "2"});
  INFO("animz stdout:\n" << r.out << "\nstderr:\n" << r.err);
  REQUIRE(r.code == 0);
  const animz::offline::Import imported = animz::offline::import_file(animz::test::kKnight);
  REQUIRE(imported.clips.size() > 1);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    CHECK(e.path().filename().string().rfind("knight_", 0) == 0);
    CHECK(e.path().extension() == ".animz");
    ++files;
  }
  CHECK(files == imported.clips.size());
  const animz::offline::Clip& clip = imported.clips[1];
  std::string name;
  for (char c : clip.name) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
  const std::string file = out + "/knight_" + name + ".animz";
  REQUIRE(fs::exists(file));
  r = run_animz(s, {"verify", animz::test::kKnight, file, "--clip", clip.name});
  CHECK(r.code == 0);
}

TEST_CASE("wrong arguments: exit 2 and a message") {
  animz::test::require_file(kCmu);
  Scratch s("usage");
  struct Case {
    std::vector<std::string> args;
    const char* message;
  };
  const std::string out = s / "x.animz";
  const Case cases[] = {
      {{"compress"}, "expected at least one IN"},
      {{"compress", kCmu}, "-o OUT is required"},
      {{"compress", kCmu, "-o", out, "--threshold", "abc"}, "--threshold expects"},
      {{"compress", kCmu, "-o", out, "--threshold", "-1"}, "greater than 0"},
      {{"compress", kCmu, "-o", out, "--rotation-format", "euler"}, "--rotation-format expects"},
      {{"compress", kCmu, "-o", out, "--frobnicate"}, "unknown option '--frobnicate'"},
      {{"compress", kCmu, "-o"}, "-o needs a value"},
      {{"info"}, "expected at least one FILE"},
      {{"verify", kCmu}, "expected at least 2"},
      {{"decompress", out}, "-o OUT is required"},
      {{"decompress", out, "-o", s / "x.txt"}, "OUT must end in"},
      {{"nosuchcommand"}, "unknown command"},
  };
  for (const Case& c : cases) {
    std::string line;
    for (const std::string& a : c.args) line += a + " ";
    CAPTURE(line);
    const Run r = run_animz(s, c.args);
    CHECK(r.code == 2);
    CHECK(contains(r.err, c.message));
  }
  for (const char* cmd : {"compress", "info", "verify", "decompress"}) {
    const Run r = run_animz(s, {cmd, "--help"});
    CHECK(r.code == 0);
    CHECK(contains(r.out, std::string("usage: animz ") + cmd));
  }
}

TEST_CASE("bad input files: exit 1 and a message naming the file") {
  animz::test::require_file(kCmu);
  Scratch s("bad_files");
  const std::string good = s / "good.animz";
  REQUIRE(run_animz(s, {"compress", kCmu, "-o", good}).code == 0);
  const std::string bytes = read_text(good);

  const std::string truncated = s / "truncated.animz";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string header_only = s / "header_only.animz";
  std::ofstream(header_only, std::ios::binary) << bytes.substr(0, 40);
  const std::string garbage = s / "garbage.animz";
  std::ofstream(garbage, std::ios::binary) << "this is not an animz file at all, just some text\n";
  std::string flipped_bytes = bytes;
  flipped_bytes[flipped_bytes.size() - 100] = char(flipped_bytes[flipped_bytes.size() - 100] ^ 0x5a);
  const std::string flipped = s / "flipped.animz";
  std::ofstream(flipped, std::ios::binary) << flipped_bytes;

  for (const std::string& f : {truncated, header_only, garbage, flipped}) {
    CAPTURE(f);
    Run r = run_animz(s, {"info", f});
    CHECK(r.code == 1);
    CHECK(contains(r.err, f + ": "));
    r = run_animz(s, {"decompress", f, "-o", s / "out.acl.sjson"});
    CHECK(r.code == 1);
    CHECK(contains(r.err, f + ": "));
    CHECK(!fs::exists(s / "out.acl.sjson"));
    r = run_animz(s, {"verify", kCmu, f});
    CHECK(r.code == 1);
    CHECK(contains(r.err, f + ": "));
  }
  CHECK(contains(run_animz(s, {"info", truncated}).err, "truncated"));
  CHECK(contains(run_animz(s, {"info", garbage}).err, "not an animz clip"));
  CHECK(contains(run_animz(s, {"info", flipped}).err, "checksum"));

  // Bad source clips.
  const std::string bad_bvh = s / "bad.bvh";
  std::ofstream(bad_bvh) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  Run r = run_animz(s, {"compress", bad_bvh, "-o", s / "bad.animz"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, bad_bvh));
  CHECK(!fs::exists(s / "bad.animz"));
  r = run_animz(s, {"compress", s / "missing.bvh", "-o", s / "missing.animz"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, s / "missing.bvh"));
  r = run_animz(s, {"compress", kCmu, "-o", s / "hi.animz", "--high-accuracy", "NoSuchJoint"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "NoSuchJoint"));
}

TEST_CASE("non-regular, sparse, short and overlong inputs: one line naming the file, at once") {
  Scratch s("hostile_inputs");
  const std::string good = s / "walk.animz";
  REQUIRE(run_animz(s, {"compress", kWalk, "-o", good}).code == 0);
  const std::string bytes = read_text(good);
  const std::string fifo = s / "fifo.animz";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  const std::string trailing = s / "trailing.animz";
  std::ofstream(trailing, std::ios::binary) << bytes << "appended";
  const std::string sparse = s / "sparse.animz";  // 6 GB of zeros behind a good header
  std::ofstream(sparse, std::ios::binary) << bytes.substr(0, 64);
  fs::resize_file(sparse, uint64_t(6) << 30);

  struct Case {
    std::string file, message;
  };
  const std::vector<Case> cases = {
      {"/dev/zero", "/dev/zero: is a character device, not a regular file"},
      {fifo, fifo + ": is a FIFO (named pipe), not a regular file"},
      {s.dir.string(), s.dir.string() + ": is a folder"},
      {trailing, trailing + ": 8 bytes after the end of the clip (the header says " + std::to_string(bytes.size()) +
                     " bytes, the file has " + std::to_string(bytes.size() + 8) + ")"},
      {sparse, sparse + ": " + std::to_string((uint64_t(6) << 30) - bytes.size()) + " bytes after the end of the clip"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.file);
    // Under a timeout: a FIFO used to block forever, /dev/zero to grow without bound, the sparse file to be read
    // for 55 s before bad_alloc.
    const std::vector<std::vector<std::string>> commands = {{"info", c.file},
                                                            {"verify", kWalk, c.file},
                                                            {"decompress", c.file, "-o", s / "out.acl.sjson"},
                                                            {"play", c.file, "--seconds", "0.1"},
                                                            {"play", c.file, "--stream", "--seconds", "0.1"},
                                                            {"play", c.file, "--mmap", "--seconds", "0.1"}};
    for (const auto& args : commands) {
      CAPTURE(args[0]);
      CAPTURE(args.back());
      const Run r = run_animz(s, args, "", "timeout 20");
      CHECK(r.code == 1);
      CHECK(contains(r.err, c.message));
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
  }
  CHECK(!fs::exists(s / "out.acl.sjson"));
}

TEST_CASE("-o through a symlink writes its target; devices and '-' are written directly") {
  Scratch s("outputs");
  fs::create_directories(s.dir / "store");
  const std::string target = s / "store/walk.animz";
  std::ofstream(target) << "old";
  fs::permissions(target, fs::perms(0600));
  const std::string link = s / "walk.animz";
  fs::create_symlink("store/walk.animz", link);
  Run r = run_animz(s, {"compress", kWalk, "-o", link, "--csv", "/dev/null"});
  REQUIRE(r.code == 0);
  CHECK(fs::is_symlink(link));
  CHECK(read_text(target).substr(0, 4) == "ANMZ");
  CHECK((fs::status(target).permissions() & fs::perms::all) == fs::perms(0600));
  CHECK(fs::is_character_file("/dev/null"));

  // '-' is standard output: the bytes of the file, never a file named '-'.
  r = run_animz(s, {"compress", kWalk, "-o", s / "copy.animz", "--csv", "-"});
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "input,clip,output,joints"));
  CHECK(!fs::exists(s / "-"));
}

namespace {

// Where the sections of a file start (docs/FORMAT.md), for the tampering below.
struct Layout {
  uint32_t joints = 0, flags = 0, constants = 0, ranges = 0, skeleton = 0;
  std::vector<uint32_t> kinds;  // per sub-track
};

template <typename T>
T load_at(const std::string& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

Layout layout_of(const std::string& b) {
  animz::ClipView v;
  REQUIRE(animz::ClipView::open(std::span(reinterpret_cast<const std::byte*>(b.data()), b.size()), v) ==
          animz::Status::Ok);
  Layout l;
  l.flags = v.flags();
  l.joints = v.joint_count();
  for (uint32_t j = 0; j < l.joints; ++j)
    for (uint32_t s = 0; s < 3; ++s) l.kinds.push_back(v.kind(j, s));
  const animz::inspect::SectionSizes sz = animz::inspect::section_sizes(v);
  l.ranges = sz.header + sz.records + sz.kinds + sz.constants;  // the constants' floats end where ranges start
  l.constants = l.ranges - v.constant_count() * 12;
  l.skeleton = v.has_skeleton() ? l.ranges + sz.clip_ranges + sz.block_index : 0;
  return l;
}

// The file with a float replaced and the metadata checksum recomputed: damage the checksum cannot see.
std::string tampered(std::string b, size_t at, float value) {
  std::memcpy(b.data() + at, &value, 4);
  const uint32_t metadata_size = load_at<uint32_t>(b, animz::format::v2::kMetadataSizeOffset);
  const uint32_t sum = animz::metadata_checksum(b.data(), metadata_size);
  std::memcpy(b.data() + animz::format::v2::kMetadataChecksumOffset, &sum, 4);
  return b;
}

}  // namespace

TEST_CASE("tampered rotations (metadata checksum recomputed): the reader decides, and every command agrees") {
  Scratch s("tampered");
  // A small BVH whose second joint holds one rotation off its rest pose (a constant sub-track) while the root
  // moves (animated rotation ranges).
  const std::string source = s / "constant.bvh";
  {
    std::ofstream f(source);
    f << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
         "Yrotation\n  JOINT Arm\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    JOINT Hand\n    {\n      OFFSET 0 10 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "      End Site\n      {\n        OFFSET 0 5 0\n      }\n    }\n  }\n}\nMOTION\nFrames: 40\n"
         "Frame Time: 0.033333\n";
    for (int i = 0; i < 40; ++i)
      f << i * 0.5 << " 90 0 " << 20.0 * std::sin(i * 0.2) << " " << 10.0 * std::cos(i * 0.3) << " " << i * 2.0
        << " 30 40 50 " << 15.0 * std::sin(i * 0.4) << " 5 " << 12.0 * std::cos(i * 0.1) << "\n";
  }
  int refused = 0;
  auto tamper_all = [&](const std::string& source) {
    const std::string good = s / "good.animz";
    REQUIRE(run_animz(s, {"compress", source, "-o", good}).code == 0);
    const std::string bytes = read_text(good);
    const Layout l = layout_of(bytes);
    REQUIRE(l.skeleton != 0);

    struct Tamper {
      std::string name;
      size_t at;
      float value;
      bool rotation;  // a rotation no unit quaternion makes: refused by the reader
    };
    std::vector<Tamper> tampers;
    uint32_t c = 0, r = 0, const_rotations = 0, ranged_rotations = 0;
    for (uint32_t sub = 0; sub < l.joints * 3; ++sub) {
      const bool rotation = sub % 3 == 0;
      if (l.kinds[sub] == animz::format::kConstant) {
        if (rotation && const_rotations++ < 5)  // a kept component of 1.2: no dropped component can make it unit
          for (uint32_t i = 0; i < 3; ++i) tampers.push_back({"const_rot", l.constants + c * 12 + i * 4, 1.2f, true});
        if (!rotation && const_rotations < 8) tampers.push_back({"const_other", l.constants + c * 12, 7.0f, false});
        ++c;
      } else if (l.kinds[sub] == animz::format::kAnimated) {
        const uint32_t n = rotation && (l.flags & animz::format::kFlagDropLargest) ? 4 : 3;
        // Version 2 rotation ranges: a u16 min code and extent code per component (FORMAT.md), here written
        // as one float whose halves add past 65535, a range reaching beyond [-1, 1].
        if (rotation && ranged_rotations++ < 4)
          for (uint32_t i = 0; i < 2; ++i)  // its first two components
            tampers.push_back({"range_codes", l.ranges + (r + i) * 4, std::bit_cast<float>(0x4000ffffu), true});
        if (rotation) r += n;
      }
    }
    for (uint32_t j = 0; j < 3 && j < l.joints; ++j)
      tampers.push_back({"rest_rot", l.skeleton + l.joints * 4 + j * 40, 0.9f, true});  // x = 0.9 beside w
    tampers.push_back({"rest_translation", l.skeleton + l.joints * 4 + 4 * 4, 0.25f, false});

    for (size_t i = 0; i < tampers.size(); ++i) {
      const Tamper& t = tampers[i];
      CAPTURE(t.name);
      CAPTURE(t.at);
      const std::string file = s / (fs::path(source).stem().string() + std::to_string(i) + "_" + t.name + ".animz");
      const std::string text = tampered(bytes, t.at, t.value);
      REQUIRE(text != bytes);
      std::ofstream(file, std::ios::binary) << text;
      const Run info = run_animz(s, {"info", file});
      const Run dec = run_animz(s, {"decompress", file, "-o", s / "out.acl.sjson"});
      const Run play = run_animz(s, {"play", file, "--seconds", "0.05"});
      const Run ver = run_animz(s, {"verify", source, file});
      // One verdict: what info accepts, decompress and play accept too (it used to be refused by decompress
      // alone: "rotation is not a unit quaternion"); verify may then find the bound broken (exit 2).
      CHECK(info.code == (t.rotation ? 1 : 0));
      CHECK(dec.code == info.code);
      CHECK(play.code == info.code);
      CHECK(ver.code == (t.rotation ? 1 : ver.code == 2 ? 2 : 0));
      if (t.rotation) {
        ++refused;
        for (const Run* run : {&info, &dec, &play, &ver}) CHECK(contains(run->err, "corrupt"));
      }
    }
  };
  tamper_all(source);
  tamper_all(kWalk);
  CHECK(refused >= 20);
}

TEST_CASE("compress never leaves a half-written output") {
  animz::test::require_file(kCmu);
  Scratch s("atomic");
  const std::string file = s / "clip.animz";
  const std::string old_bytes = "an older file that must survive a failed compress\n";
  std::ofstream(file, std::ios::binary) << old_bytes;
  auto only_the_old_file = [&] {
    CHECK(read_text(file) == old_bytes);
    for (const auto& e : fs::directory_iterator(s.dir)) CHECK(e.path().filename() == "clip.animz");
  };

  // A write that fails midway (the file size limit, which holds for root too): a clean error, the temporary
  // file removed, the old file untouched.
  Run r = run_animz(s, {"compress", kCmu, "-o", file}, "trap '' XFSZ; ulimit -f 16;");
  CHECK(r.code == 1);
  CHECK(contains(r.err, file));
  only_the_old_file();

  // A folder the tool cannot write to (root ignores permissions, so only for other users).
  if (geteuid() != 0) {
    fs::permissions(s.dir, fs::perms::owner_read | fs::perms::owner_exec);
    r = run_animz(s, {"compress", kCmu, "-o", file});
    fs::permissions(s.dir, fs::perms::owner_all);
    CHECK(r.code == 1);
    CHECK(contains(r.err, file));
    only_the_old_file();
  }

  // Killed in the middle of the write (SIGXFSZ's default action): the old file is still whole under its name.
  r = run_animz(s, {"compress", kCmu, "-o", file}, "ulimit -f 16;");
  CHECK(r.code != 0);
  CHECK(read_text(file) == old_bytes);
  // The killed run's temporary file is named for what it was, and the next write to clip.animz removes it once
  // it is stale (unlocked and unchanged for 10 s: backdated here).
  for (const auto& e : fs::directory_iterator(s.dir))
    if (e.path().filename() != "clip.animz") {
      CHECK(e.path().filename().string().rfind(".clip.animz.animz-tmp.", 0) == 0);
      fs::last_write_time(e.path(), fs::file_time_type::clock::now() - std::chrono::hours(1));
    }

  // And a successful run replaces it whole, leaving nothing else.
  r = run_animz(s, {"compress", kCmu, "-o", file});
  CHECK(r.code == 0);
  CHECK(read_text(file).substr(0, 4) == "ANMZ");
  for (const auto& e : fs::directory_iterator(s.dir)) CHECK(e.path().filename() == "clip.animz");
}

TEST_CASE("verify exits 3 when the bound is broken") {
  animz::test::require_file(kCmu);
  Scratch s("broken");
  const std::string file = s / "coarse.animz";
  Run r = run_animz(s, {"compress", kCmu, "-o", file, "--threshold", "50"});
  REQUIRE(r.code == 0);
  r = run_animz(s, {"verify", kCmu, file, "--threshold", "0.1"});
  CHECK(r.code == 3);
  CHECK(contains(r.out, "BOUND BROKEN"));
  r = run_animz(s, {"verify", kCmu, file, "--threshold", "50"});
  CHECK(r.code == 0);
}

TEST_CASE("play: options past their limits exit 2 at once; a clip of 0-byte blocks plays from every source") {
  Scratch s("play_limits");
  const std::string regression =
      std::string(ANIMZ_SOURCE_DIR) + "/tests/regressions/ubsan-block-rates-null-memcpy-no-animated-tracks.animz";
  const struct {
    std::vector<std::string> args;
    const char* message;
  } cases[] = {
      {{"--players", "100000"}, "--players 100000 is outside 1 to 16384"},
      {{"--threads", "100000"}, "--threads 100000 is outside 1 to 64"},
      {{"--ring", "1"}, "--ring 1 is outside 2 to 32"},
      {{"--rate", "0.001"}, "--rate 0.001 is outside 1 to 1000"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {"play", regression, "--seconds", "60"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    CAPTURE(c.message);
    const Run r = run_animz(s, args);
    CHECK(r.code == 2);
    CHECK(contains(r.err, c.message));
  }
  // Every track constant or at rest: blocks of 0 bytes (a null pointer into memcpy, caught by UBSan, before).
  for (const char* source : {"", "--mmap", "--stream"}) {
    CAPTURE(source);
    std::vector<std::string> args = {"play", regression, "--seconds", "0.2", "--speed", "-1", "--loop"};
    if (*source) args.push_back(source);
    const Run r = run_animz(s, args);
    CHECK(r.code == 0);
    CHECK(contains(r.out, " 0 failures"));
  }
}

TEST_CASE("play: the CGE soldier's standing clip (every track constant) plays from every source") {
  ANIMZ_REQUIRE_SHARED();
  const std::string clip = animz::test::shared_dir() + "/data/acl-cge/cge_soldier1_stand_30hz.acl.sjson";
  animz::test::require_file(clip);
  Scratch s("play_soldier");
  REQUIRE(run_animz(s, {"compress", clip, "-o", s / "s.animz"}).code == 0);
  for (const char* source : {"", "--mmap", "--stream"}) {
    CAPTURE(source);
    std::vector<std::string> args = {"play", s / "s.animz", "--seconds", "0.2"};
    if (*source) args.push_back(source);
    const Run r = run_animz(s, args);
    CHECK(r.code == 0);
    CHECK(contains(r.out, " 0 failures"));
  }
}

// Whole libraries: folders, globs, --clip, output names, the same bytes for any -j, and --json.
#include <nlohmann/json.hpp>

TEST_CASE("a library in one command: folder and glob inputs, --clip, -j 1 and -j 2 byte-identical, JSON") {
  animz::test::require_file(animz::test::kKnight);
  animz::test::require_file(kCmu);
  Scratch s("library");
  fs::create_directories(s.dir / "lib/mocap");
  fs::copy_file(kCmu, s.dir / "lib/mocap/01_01.bvh");
  fs::copy_file(animz::test::kKnight, s.dir / "lib/knight.gltf");
  for (const auto& e : fs::directory_iterator(fs::path(animz::test::kKnight).parent_path()))
    if (e.path().extension() == ".bin") fs::copy_file(e.path(), s.dir / "lib" / e.path().filename());
  const animz::offline::Import knight = animz::offline::import_file(animz::test::kKnight);
  const size_t clips = knight.clips.size() + 1;

  Run r1 = run_animz(s, {"compress", s / "lib", "-o", s / "j1", "-j", "1", "--json", s / "j1.json"});
  INFO("animz stdout:\n" << r1.out << "\nstderr:\n" << r1.err);
  REQUIRE(r1.code == 0);
  CHECK(contains(r1.out, std::to_string(clips) + " clip(s) from 2 file(s)"));
  Run r2 = run_animz(s, {"compress", s / "lib/*.gltf", s / "lib/mocap", "-o", s / "j2", "-j", "2"});
  REQUIRE(r2.code == 0);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(s.dir / "j1")) {
    ++files;
    CHECK(read_text(e.path()) == read_text(s.dir / "j2" / e.path().filename()));
  }
  CHECK(files == clips);
  CHECK(fs::exists(s.dir / "j1/01_01.animz"));  // a clip named like its file: {stem} alone

  const nlohmann::json doc = nlohmann::json::parse(read_text(s.dir / "j1.json"));
  CHECK(doc["command"] == "compress");
  REQUIRE(doc["clips"].size() == clips);
  for (const auto& c : doc["clips"]) {
    CHECK(c["ok"] == true);
    CHECK(c["max_error_mm"].get<double>() <= 0.1);
    CHECK(c["bytes"].get<uint64_t>() == fs::file_size(c["output"].get<std::string>()));
  }
  CHECK(doc["summary"]["clips"] == clips);
  CHECK(doc["summary"]["threads"] == 1);

  // verify finds each knight file's clip with no --clip, over several files at once.
  std::vector<std::string> args{"verify", s / "lib/knight.gltf"};
  for (const animz::offline::Clip& c : knight.clips) args.push_back(s / ("j1/knight_" + animz::cli_test_sanitize(c.name) + ".animz"));
  args.insert(args.end(), {"--json", "-"});
  Run v = run_animz(s, args);
  REQUIRE(v.code == 0);
  const nlohmann::json vd = nlohmann::json::parse(v.out);
  REQUIRE(vd["files"].size() == knight.clips.size());
  for (size_t i = 0; i < knight.clips.size(); ++i) {
    CHECK(vd["files"][i]["clip"] == knight.clips[i].name);
    CHECK(vd["files"][i]["bound_held"] == true);
  }

  // The file knows its clip (format v2): renamed, it is still verified against that clip, and decompressed to
  // glTF it keeps the clip's name and its place on the source's timeline.
  const animz::offline::Clip& last = knight.clips.back();
  fs::copy_file(args[2 + knight.clips.size() - 1], s.dir / "renamed.animz");
  Run renamed = run_animz(s, {"verify", s / "lib/knight.gltf", s / "renamed.animz", "--json", "-"});
  REQUIRE(renamed.code == 0);
  CHECK(nlohmann::json::parse(renamed.out)["files"][0]["clip"] == last.name);
  REQUIRE(run_animz(s, {"decompress", s / "renamed.animz", "-o", s / "renamed.gltf"}).code == 0);
  const animz::offline::Import back = animz::offline::import_file(s / "renamed.gltf");
  REQUIRE(back.clips.size() == 1);
  CHECK(back.clips[0].name == last.name);
  CHECK(back.clips[0].start_time == doctest::Approx(last.start_time).epsilon(1e-6));
  CHECK(back.clips[0].source == "renamed.gltf");

  // info on several files, as JSON.
  Run info = run_animz(s, {"info", s / "j1/01_01.animz", args[2], "--json", "-"});
  REQUIRE(info.code == 0);
  const nlohmann::json id = nlohmann::json::parse(info.out);
  REQUIRE(id["files"].size() == 2);
  CHECK(id["files"][0]["frames"].get<uint32_t>() == animz::offline::import_file(kCmu).clips[0].frame_count);
  CHECK(id["files"][1]["block_bytes"].size() == id["files"][1]["blocks"].get<size_t>());

  // --clip picks by name or glob; one .animz for several clips is a usage error, never a folder.
  Run one = run_animz(s, {"compress", s / "lib/knight.gltf", "--clip", knight.clips[1].name, "-o", s / "one.animz"});
  CHECK(one.code == 0);
  CHECK(fs::is_regular_file(s.dir / "one.animz"));
  Run many = run_animz(s, {"compress", s / "lib/knight.gltf", "-o", s / "many.animz"});
  CHECK(many.code == 2);
  CHECK(contains(many.err, "clips are selected"));
  CHECK(!fs::exists(s.dir / "many.animz"));
  Run none = run_animz(s, {"compress", s / "lib/knight.gltf", "--clip", "NoSuchClip*", "-o", s / "none"});
  CHECK(none.code == 1);
  CHECK(contains(none.err, "--clip NoSuchClip*"));
  Run tmpl = run_animz(s, {"compress", s / "lib", "--clip", "W*", "--clip", "01_01", "-o", s / "t/{stem}-{clip}.animz",
                           "--quiet"});
  CHECK(tmpl.code == 0);
  CHECK(tmpl.out.empty());
  CHECK(fs::exists(s.dir / "t/01_01-01_01.animz"));
  // -o - writes the one clip to stdout: the same bytes as the file.
  Run out = run_animz(s, {"compress", kCmu, "-o", "-", "-j", "1"});
  CHECK(out.code == 0);
  CHECK(out.out == read_text(s.dir / "j1/01_01.animz"));
}

TEST_CASE("--version and the exit codes") {
  Scratch s("version");
  Run r = run_animz(s, {"--version"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "animz 0."));
  CHECK(run_animz(s, {"info", s / "missing.animz"}).code == 1);
  CHECK(run_animz(s, {"info", "--bogus"}).code == 2);
}

TEST_CASE("--mesh: an sjson clip with no mesh of its own is compressed and verified on a glTF's skinned mesh") {
  animz::test::require_file(animz::test::kKnight);
  Scratch s("mesh_option");
  // The knight's Walk, through the CLI into ACL's format: the same skeleton and motion, but no mesh in the file.
  REQUIRE(run_animz(s, {"compress", animz::test::kKnight, "--clip", "Walk", "-o", s / "w.animz", "--quiet"}).code == 0);
  REQUIRE(run_animz(s, {"decompress", s / "w.animz", "-o", s / "w.acl.sjson"}).code == 0);
  REQUIRE(run_animz(s, {"compress", s / "w.acl.sjson", "-o", s / "plain.animz", "--quiet"}).code == 0);
  REQUIRE(run_animz(s, {"compress", s / "w.acl.sjson", "--mesh", animz::test::kKnight, "-o", s / "mesh.animz",
                        "--quiet"}).code == 0);
  // Measured on the mesh, the file made with it holds the bound and the one made without it breaks it (the
  // helmet sits far from the skull joint).
  Run r = run_animz(s, {"verify", s / "w.acl.sjson", s / "mesh.animz", "--mesh", animz::test::kKnight});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "metric         mesh"));
  r = run_animz(s, {"verify", s / "w.acl.sjson", s / "plain.animz", "--mesh", animz::test::kKnight});
  CHECK(r.code == 3);
  CHECK(contains(r.out, "BOUND BROKEN"));
  // A mesh file whose skeleton is another one is refused with a message naming it.
  const std::string soldier = animz::test::kCgeDir + "/creature_behaviors/data/enemy/soldier1.gltf";
  animz::test::require_file(soldier);
  r = run_animz(s, {"compress", s / "w.acl.sjson", "--mesh", soldier, "-o", s / "x.animz"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "soldier1.gltf"));
  CHECK(contains(r.err, "has no joint of that name"));
  CHECK_FALSE(fs::exists(s / "x.animz"));
}

TEST_CASE("--mesh: a BVH compressed on a GLB character of the same skeleton holds the bound on its vertices") {
  // The project's walk, and a character for it written here: a node per BVH joint (same names, hierarchy and
  // rest pose), one skin over them, and per joint a quad of 4 vertices from the joint to 0.6 m beyond it
  // (a limb, or a staff in the hand), the far two shared half and half with the parent.
  Scratch s("bvh_mesh");
  const animz::offline::Import bvh = animz::offline::import_file(kWalk);
  REQUIRE(bvh.clips.size() == 1);
  const animz::offline::Clip& clip = bvh.clips[0];
  const animz::offline::Skeleton& sk = clip.skeleton;
  const size_t n = sk.joint_count();
  std::vector<animz::Mat4> world(n);
  REQUIRE(animz::local_to_object(sk.rest, sk.parents, world) == animz::Status::Ok);
  Skin skin;
  skin.inverse_bind.resize(n);
  std::vector<float> positions, weights, ibm;
  std::vector<uint8_t> joints;
  std::vector<uint16_t> indices;
  std::string nodes;
  for (size_t j = 0; j < n; ++j) {
    const animz::Transform& r = sk.rest[j];
    REQUIRE(r.rotation.w == 1.0f);  // BVH rests are offsets only: the inverse bind is a translation
    const float* o = world[j].m + 12;
    skin.inverse_bind[j] = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -o[0], -o[1], -o[2], 1}};
    for (float x : skin.inverse_bind[j].m) ibm.push_back(x);
    std::string children;
    for (size_t c = 0; c < n; ++c)
      if (sk.parents[c] == int32_t(j)) children += (children.empty() ? "" : ",") + std::to_string(c);
    nodes += (j ? "," : "") + std::string("{\"name\":\"") + sk.names[j] + "\",\"translation\":[" +
             std::to_string(r.translation.x) + "," + std::to_string(r.translation.y) + "," +
             std::to_string(r.translation.z) + "]" + (children.empty() ? "" : ",\"children\":[" + children + "]") + "}";
    const int32_t p = sk.parents[j] < 0 ? int32_t(j) : sk.parents[j];
    const uint16_t first = uint16_t(positions.size() / 3);
    for (int k = 0; k < 4; ++k) {
      const animz::Vec3 v{o[0] + (k & 1 ? 0.05f : -0.05f), o[1] + (k & 2 ? 0.6f : 0.0f), o[2] + 0.02f * float(k)};
      for (float c : {v.x, v.y, v.z}) positions.push_back(c);
      skin.positions.push_back(v);
      if (k & 2) {
        for (uint8_t c : {uint8_t(j), uint8_t(p), uint8_t(0), uint8_t(0)}) joints.push_back(c);
        for (float c : {0.5f, 0.5f, 0.0f, 0.0f}) weights.push_back(c);
        skin.influences.push_back({{int32_t(j), 0.5}, {p, 0.5}});
      } else {
        for (uint8_t c : {uint8_t(j), uint8_t(0), uint8_t(0), uint8_t(0)}) joints.push_back(c);
        for (float c : {1.0f, 0.0f, 0.0f, 0.0f}) weights.push_back(c);
        skin.influences.push_back({{int32_t(j), 1.0}});
      }
    }
    for (int k : {0, 1, 2, 1, 3, 2}) indices.push_back(uint16_t(first + k));
  }
  REQUIRE(n < 256);
  Builder b;
  const int a_pos = b.floats(positions, "VEC3", 3), a_j = b.ubytes(joints, "VEC4", 4);
  const int a_w = b.floats(weights, "VEC4", 4), a_ibm = b.floats(ibm, "MAT4", 16), a_i = b.ushorts(indices);
  std::string skin_joints;
  for (size_t j = 0; j < n; ++j) skin_joints += (j ? "," : "") + std::to_string(j);
  const std::string body = "\"scene\":0,\"scenes\":[{\"nodes\":[0," + std::to_string(n) + "]}],\"nodes\":[" + nodes +
                           ",{\"name\":\"character\",\"mesh\":0,\"skin\":0}],\"skins\":[{\"joints\":[" + skin_joints +
                           "],\"inverseBindMatrices\":" + std::to_string(a_ibm) +
                           "}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":" + std::to_string(a_pos) +
                           ",\"JOINTS_0\":" + std::to_string(a_j) + ",\"WEIGHTS_0\":" + std::to_string(a_w) +
                           "},\"indices\":" + std::to_string(a_i) + "}]}]";
  const std::string character = s / "character.glb";
  std::ofstream(character, std::ios::binary) << glb(b.json(body, ""), b.bin);

  Run r = run_animz(s, {"compress", kWalk, "--mesh", character, "-o", s / "walk.animz", "--json", s / "walk.json"});
  REQUIRE(r.code == 0);
  const nlohmann::json doc = nlohmann::json::parse(read_text(s / "walk.json"));
  CHECK(doc["clips"][0]["metric"] == "mesh");
  const double mesh_mm = doc["clips"][0]["mesh_max_mm"].get<double>();
  CHECK(mesh_mm <= 0.1);
  // The file says it was made with the mesh metric (record 5), with the figure.
  r = run_animz(s, {"info", s / "walk.animz"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "metric           mesh: largest vertex displacement"));
  r = run_animz(s, {"verify", kWalk, s / "walk.animz", "--mesh", character});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "metric         mesh"));
  // Skinned here, independently of the importer and the metric: within the bound, and the figure the CLI gave.
  const std::vector<std::byte> bytes = animz::offline::read_file(s / "walk.animz");
  const double truth = max_displacement(clip, skin, bytes);
  CHECK(truth <= 1e-4 * 1.0001);
  CHECK(truth * 1000.0 == doctest::Approx(mesh_mm).epsilon(0.01));
  // Without the mesh (the joint metric's 3 cm shells), the vertices 0.6 m out move by more than the bound.
  REQUIRE(run_animz(s, {"compress", kWalk, "-o", s / "plain.animz", "--quiet"}).code == 0);
  const double plain = max_displacement(clip, skin, animz::offline::read_file(s / "plain.animz"));
  CHECK(plain > 1e-4);
  r = run_animz(s, {"verify", kWalk, s / "plain.animz", "--mesh", character});
  CHECK(r.code == 3);
}

TEST_CASE("--additive-base: the knight's Attack over Idle's first frame; bad bases are one clear line") {
  animz::test::require_file(animz::test::kKnight);
  Scratch s("additive_base");
  const std::string k = animz::test::kKnight;
  Run r = run_animz(s, {"compress", k, "--clip", "Attack", "--additive-base", k + ":Idle@0", "-o", s / "a.animz",
                        "--json", s / "a.json"});
  REQUIRE(r.code == 0);
  const nlohmann::json doc = nlohmann::json::parse(read_text(s / "a.json"));
  CHECK(doc["clips"][0]["max_error_mm"].get<double>() <= 0.1);  // measured over the base, as applied
  r = run_animz(s, {"info", s / "a.animz"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "additive"));
  CHECK(contains(r.out, "default (identity)"));
  // Bad bases: another skeleton, an unknown clip, a file of several clips with none named, a time past the end, a
  // time that is not a number. Each is one line naming the base, and nothing is written.
  const std::string bvh = animz::test::kBvhDir + "/01_01.bvh";
  struct Bad { std::string spec, message; int code; };
  for (const Bad& b : {Bad{bvh, "the base has 31 joints, the clip 51", 1},
                       Bad{k + ":Jump", "no clip named 'Jump'", 1},
                       Bad{k, "name one as FILE:CLIP", 1},
                       Bad{k + ":Idle@9", "outside the clip 'Idle'", 1},
                       Bad{k + ":Idle@soon", "'soon' after '@' is not a time in seconds", 2}}) {
    CAPTURE(b.spec);
    r = run_animz(s, {"compress", k, "--clip", "Attack", "--additive-base", b.spec, "-o", s / "bad.animz"});
    CHECK(r.code == b.code);
    CHECK(contains(r.err, b.message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') <= (b.code == 2 ? 2 : 1));
    CHECK_FALSE(fs::exists(s / "bad.animz"));
  }

  // verify --additive-base: the base with the file applied against the base with the raw additive, as compress
  // measured it; without the base an additive file is refused (its deltas are no pose to compare).
  r = run_animz(s, {"verify", k, s / "a.animz", "--clip", "Attack", "--additive-base", k + ":Idle@0", "--json", "-"});
  INFO(r.err);
  CHECK(r.code == 0);
  const nlohmann::json v = nlohmann::json::parse(r.out)["files"][0];
  CHECK(v["additive_base"] == k + ":Idle@0");
  CHECK(v["max_error_mm"].get<double>() <= 0.1);
  CHECK(v["max_error_mm"].get<double>() == doctest::Approx(doc["clips"][0]["max_error_mm"].get<double>()).epsilon(0.01));
  r = run_animz(s, {"verify", k, s / "a.animz", "--clip", "Attack"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "an additive clip: give --additive-base"));
  // Over a base it was not made from the result is not the clip: the bound breaks (exit 3), it is not hidden.
  r = run_animz(s, {"verify", k, s / "a.animz", "--clip", "Attack", "--additive-base", k + ":Walk@0"});
  CHECK(r.code == 3);
  CHECK(contains(r.out, "additive       over " + k + ":Walk@0"));
  REQUIRE(run_animz(s, {"compress", k, "--clip", "Attack", "-o", s / "plain.animz", "--quiet"}).code == 0);
  r = run_animz(s, {"verify", k, s / "plain.animz", "--clip", "Attack", "--additive-base", k + ":Idle@0"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "but the clip is not additive"));
  r = run_animz(s, {"verify", k, s / "a.animz", "--clip", "Attack", "--additive-base", bvh});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "the base has 31 joints, the clip 51"));
  r = run_animz(s, {"verify", k, s / "a.animz", "--additive-base", k + ":Idle@soon"});
  CHECK(r.code == 2);
}

TEST_CASE("the metric record: info names the metric and its figures, compress and verify report both figures") {
  animz::test::require_file(animz::test::kKnight);
  Scratch s("metric_record");
  Run r = run_animz(s, {"compress", animz::test::kKnight, "--clip", "Walk", "-o", s / "k.animz", "--json", s / "k.json"});
  INFO("animz stdout:\n" << r.out << "\nstderr:\n" << r.err);
  REQUIRE(r.code == 0);
  const auto c = nlohmann::json::parse(read_text(s / "k.json"))["clips"][0];
  CHECK(c["metric"] == "mesh");
  const double mesh_mm = c["mesh_max_mm"].get<double>(), joint_mm = c["joint_metric_max_mm"].get<double>();
  const uint32_t vertex = c["mesh_worst_vertex"].get<uint32_t>();
  CHECK(mesh_mm > 0.0);
  CHECK(mesh_mm <= 0.1);
  CHECK(joint_mm > 0.0);
  CHECK(c["mesh_worst_joint"].get<std::string>() != "");

  // info reads the record: the metric, the largest vertex displacement (f32) and that vertex.
  r = run_animz(s, {"info", s / "k.animz", "--json", "-"});
  REQUIRE(r.code == 0);
  const auto m = nlohmann::json::parse(r.out)["files"][0]["metric"];
  CHECK(m["kind"] == "mesh");
  CHECK(m["recorded"] == true);
  CHECK(std::fabs(m["mesh_max_mm"].get<double>() - mesh_mm) < 1e-6);
  CHECK(m["vertex"].get<uint32_t>() == vertex);
  CHECK(m["joint_name"] == c["mesh_worst_joint"]);
  r = run_animz(s, {"info", s / "k.animz"});
  CHECK(contains(r.out, "metric           mesh: largest vertex displacement"));
  CHECK(contains(r.out, "at vertex " + std::to_string(vertex) + " (joint '" + c["mesh_worst_joint"].get<std::string>() + "')"));

  // verify measures both figures again from the source: the same joint-metric error and vertex.
  r = run_animz(s, {"verify", animz::test::kKnight, s / "k.animz", "--json", "-"});
  REQUIRE(r.code == 0);
  const auto v = nlohmann::json::parse(r.out)["files"][0];
  CHECK(std::fabs(v["joint_metric_max_mm"].get<double>() - joint_mm) < 1e-9);
  CHECK(v["joint_metric_worst_joint"] == c["joint_metric_worst_joint"]);
  CHECK(std::fabs(v["mesh_max_mm"].get<double>() - mesh_mm) < 1e-9);
  CHECK(v["mesh_worst_vertex"].get<uint32_t>() == vertex);

  // Without the skeleton the record keeps the kind alone (3 bytes, not 13); with the joint metric there is none,
  // and the file is the same bytes as one made before the record existed (no mesh: nothing changed).
  REQUIRE(run_animz(s, {"compress", animz::test::kKnight, "--clip", "Walk", "-o", s / "lean.animz", "--no-skeleton",
                        "--quiet"}).code == 0);
  r = run_animz(s, {"info", s / "lean.animz"});
  CHECK(contains(r.out, "metric           mesh (figures not recorded: no skeleton)"));
  REQUIRE(run_animz(s, {"compress", animz::test::kKnight, "--clip", "Walk", "-o", s / "j.animz", "--metric", "joint",
                        "--quiet"}).code == 0);
  r = run_animz(s, {"info", s / "j.animz", "--json", "-"});
  const auto jm = nlohmann::json::parse(r.out)["files"][0];
  CHECK(jm["metric"]["kind"] == "joint");
  CHECK(jm["metric"]["recorded"] == false);
  CHECK(jm["sections"]["records"].get<uint32_t>() + 13 ==
        nlohmann::json::parse(run_animz(s, {"info", s / "k.animz", "--json", "-"}).out)["files"][0]["sections"]["records"].get<uint32_t>());
  r = run_animz(s, {"verify", animz::test::kKnight, s / "j.animz", "--metric", "joint"});
  CHECK(contains(r.out, "metric         joint"));
}

TEST_CASE("scalar tracks: AnimatedMorphCube's morph weights compress, show in info and verify per track") {
  const std::string cube =
      "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
  animz::test::require_file(cube);
  Scratch s("scalar_tracks");
  REQUIRE(run_animz(s, {"compress", cube, "-o", s / "cube.animz", "--quiet"}).code == 0);
  Run r = run_animz(s, {"info", s / "cube.animz"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "scalar tracks (2;"));
  CHECK(contains(r.out, "AnimatedMorphCube/1"));
  r = run_animz(s, {"verify", cube, s / "cube.animz", "--json", s / "v.json"});
  CHECK(r.code == 0);
  CHECK(contains(r.out, "scalar track   'AnimatedMorphCube/0': max "));
  const nlohmann::json doc = nlohmann::json::parse(read_text(s / "v.json"));
  REQUIRE(doc["files"][0]["scalar_tracks"].size() == 2);
  for (const auto& t : doc["files"][0]["scalar_tracks"]) CHECK(t["max_error"].get<double>() <= 0.001);
  // No joint, so no joint block above the tracks.
  CHECK(!contains(r.out, "max error"));
  CHECK(!contains(r.out, "joint metric"));
  CHECK(contains(r.out, "result         bound held"));

  // --scalar-precision: every track, then GLOB=X for those it names (the last match wins), in the file.
  REQUIRE(run_animz(s, {"compress", cube, "-o", s / "p.animz", "--quiet", "--scalar-precision", "0.01",
                        "--scalar-precision", "*/1=0.0001"}).code == 0);
  r = run_animz(s, {"verify", cube, s / "p.animz", "--json", "-"});
  CHECK(r.code == 0);
  const nlohmann::json p = nlohmann::json::parse(r.out)["files"][0]["scalar_tracks"];
  REQUIRE(p.size() == 2);
  CHECK(p[0]["precision"].get<double>() == doctest::Approx(0.01));
  CHECK(p[1]["precision"].get<double>() == doctest::Approx(0.0001));
  CHECK(p[0]["max_error"].get<double>() <= 0.01);
  CHECK(p[1]["max_error"].get<double>() <= 0.0001);
  CHECK(fs::file_size(s / "p.animz") != fs::file_size(s / "cube.animz"));
  // ACL's sjson holds no scalar tracks: a clip of them only is refused, not written empty.
  r = run_animz(s, {"decompress", s / "cube.animz", "-o", s / "cube.acl.sjson"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "a clip of scalar tracks only has nothing for"));
  CHECK(!fs::exists(s / "cube.acl.sjson"));
  r = run_animz(s, {"compress", cube, "-o", s / "typo.animz", "--scalar-precision", "Cube/*=0.01"});
  CHECK(r.code == 1);
  CHECK(contains(r.err, "--scalar-precision Cube/*=...: no scalar track of the clips matches"));
  for (const char* bad : {"0", "-1", "=0.1", "x", "Face/*=nan"}) {
    CAPTURE(bad);
    r = run_animz(s, {"compress", cube, "-o", s / "bad.animz", "--scalar-precision", bad});
    CHECK(r.code == 2);
    CHECK(contains(r.err, "--scalar-precision expects"));
  }
}
