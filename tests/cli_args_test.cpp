// tools/cli.h: the argument parser every animz command shares.
#include <doctest/doctest.h>

#include <iostream>
#include <sstream>

#include "cli.h"

using animz::cli::Parser;
using animz::cli::parse_number;

namespace {

// Runs p.parse on args with stdout and stderr captured.
struct Run {
  std::optional<int> code;
  std::string out, err;
};
Run run(Parser& p, std::vector<std::string> args) {
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  Run r;
  r.code = p.parse(args);
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

struct Options {
  std::vector<std::string> files, names;
  float threshold = 0.1f;
  int jobs = 0;
  uint32_t count = 0;
  bool fast = false;
  std::string out;
};

Parser make(Options& o) {
  Parser p("compress", "IN... [options]", "Compresses clips.");
  p.positional("IN", "clip files", &o.files, 1);
  p.number("--threshold", "MM", "a number in mm", "error bound", &o.threshold, animz::cli::Positive);
  p.number("-j", "N", "a whole number", "threads", &o.jobs, animz::cli::NonNegative);
  p.number("--count", "N", "a whole number", "count", &o.count);
  p.flag("--fast", "go fast", &o.fast);
  p.text("-o", "OUT", "output", &o.out);
  p.list("--high-accuracy", "NAMES", "joints", &o.names);
  return p;
}

}  // namespace

TEST_CASE("parse_number takes the whole text or nothing") {
  CHECK(parse_number<double>("1.5") == 1.5);
  CHECK(parse_number<double>("+2") == 2.0);
  CHECK(parse_number<double>("-3e-2") == -0.03);
  CHECK(parse_number<int>("42") == 42);
  CHECK_FALSE(parse_number<double>(""));
  CHECK_FALSE(parse_number<double>("abc"));
  CHECK_FALSE(parse_number<double>("1.5mm"));
  CHECK_FALSE(parse_number<double>(" 1"));
  CHECK_FALSE(parse_number<double>("1,5"));
  CHECK_FALSE(parse_number<double>("nan"));
  CHECK_FALSE(parse_number<double>("inf"));
  CHECK_FALSE(parse_number<int>("1.5"));
  CHECK_FALSE(parse_number<uint32_t>("-1"));
  CHECK_FALSE(parse_number<int>("99999999999"));
}

TEST_CASE("options in both spellings, operands, lists and flags") {
  Options o;
  Parser p = make(o);
  const Run r = run(p, {"a.bvh", "--threshold", "0.5", "-j3", "--fast", "b.gltf", "-o", "out.animz",
                        "--high-accuracy", "hand_r,,weapon", "--high-accuracy=camera", "--", "--odd-name.bvh"});
  INFO(r.err);
  REQUIRE_FALSE(r.code);
  CHECK(o.files == std::vector<std::string>{"a.bvh", "b.gltf", "--odd-name.bvh"});
  CHECK(o.threshold == 0.5f);
  CHECK(o.jobs == 3);
  CHECK(o.fast);
  CHECK(o.out == "out.animz");
  CHECK(o.names == std::vector<std::string>{"hand_r", "weapon", "camera"});
}

TEST_CASE("an option's value is one word: the operands after it stay operands") {
  // "animz compress -j 1 a.bvh" read a.bvh as a second value of -j (CLI11 lets a vector option take more words).
  Options o;
  Parser p = make(o);
  const Run r = run(p, {"-j", "1", "a.bvh", "--threshold", "0.5", "b.gltf", "--high-accuracy", "hand_r", "c.bvh",
                        "--high-accuracy", "weapon", "-o", "out", "d.bvh"});
  INFO(r.err);
  REQUIRE_FALSE(r.code);
  CHECK(o.files == std::vector<std::string>{"a.bvh", "b.gltf", "c.bvh", "d.bvh"});
  CHECK(o.jobs == 1);
  CHECK(o.threshold == 0.5f);
  CHECK(o.names == std::vector<std::string>{"hand_r", "weapon"});
  CHECK(o.out == "out");
}

TEST_CASE("usage errors name the command and the option, and exit 2") {
  auto error_of = [](std::vector<std::string> args) {
    Options o;
    Parser p = make(o);
    const Run r = run(p, std::move(args));
    CHECK(r.code == animz::cli::kExitUsage);
    CHECK(r.out.empty());
    return r.err.substr(0, r.err.find('\n'));
  };
  CHECK(error_of({"a.bvh", "--threshold", "abc"}) == "animz compress: --threshold expects a number in mm, got 'abc'");
  CHECK(error_of({"a.bvh", "--threshold=0"}) ==
        "animz compress: --threshold expects a number in mm greater than 0, got '0'");
  CHECK(error_of({"a.bvh", "-j", "-2"}) == "animz compress: -j expects a whole number of at least 0, got '-2'");
  CHECK(error_of({"a.bvh", "--count", "-2"}) == "animz compress: --count expects a whole number, got '-2'");
  CHECK(error_of({"a.bvh", "--threshold"}) == "animz compress: --threshold needs a value (MM)");
  CHECK(error_of({"a.bvh", "--bogus"}) == "animz compress: unknown option '--bogus'");
  CHECK(error_of({"a.bvh", "--fast=yes"}) == "animz compress: --fast takes no value");
  CHECK(error_of({"--fast"}) == "animz compress: expected at least one IN");
}

TEST_CASE("--help prints the usage to stdout and exits 0, whatever else is on the line") {
  Options o;
  Parser p = make(o);
  // Help wins over an error anywhere on the line, but not after "--" (an operand there).
  const Run r = run(p, {"--bogus", "--help"});
  CHECK(r.code == animz::cli::kExitOk);
  const Run after = run(p, {"--bogus", "--", "--help"});
  CHECK(after.code == animz::cli::kExitUsage);
  const Run h = run(p, {"-h", "--bogus"});
  CHECK(h.code == animz::cli::kExitOk);
  CHECK(h.err.empty());
  CHECK(h.out.find("usage: animz compress IN... [options]") == 0);
  CHECK(h.out.find("--threshold MM") != std::string::npos);
  CHECK(h.out.find("-h, --help") != std::string::npos);
}

TEST_CASE("run_guarded turns an exception into exit code 1 and a message") {
  std::ostringstream err;
  auto* old = std::cerr.rdbuf(err.rdbuf());
  const int code = animz::cli::run_guarded("import", [] () -> int { throw std::runtime_error("walk.bvh:3: bad"); });
  std::cerr.rdbuf(old);
  CHECK(code == animz::cli::kExitFailure);
  CHECK(err.str() == "animz import: walk.bvh:3: bad\n");
}

// tools/naming.h: which files compress reads and which it writes.
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "naming.h"

TEST_CASE("output_paths: one file, stdout, folder and template, never depending on the clip count") {
  using animz::cli::output_paths;
  using R = animz::cli::OutputRequest;
  const std::vector<R> one{{"in/walk.bvh", "walk", 0}};
  const std::vector<R> knight{{"a/knight.gltf", "Walk", 0}, {"a/knight.gltf", "Run/Fast", 1}};
  CHECK(output_paths("x.animz", one, ".animz") == std::vector<std::string>{"x.animz"});
  CHECK(output_paths("-", one, ".animz") == std::vector<std::string>{"-"});
  // A folder: {name}, which is the stem alone for a clip named like its file, whatever the clip count.
  CHECK(output_paths("out", one, ".animz") == std::vector<std::string>{"out/walk.animz"});
  CHECK(output_paths("out/", knight, ".animz") ==
        std::vector<std::string>{"out/knight_Walk.animz", "out/knight_Run_Fast.animz"});
  CHECK(output_paths("out", {knight[0]}, ".animz") == std::vector<std::string>{"out/knight_Walk.animz"});
  CHECK(output_paths("o/{stem}/{index}-{clip}.animz", knight, ".animz") ==
        std::vector<std::string>{"o/knight/0-Walk.animz", "o/knight/1-Run_Fast.animz"});
  // Several clips into one file is an error, not a silent folder.
  CHECK_THROWS_AS(output_paths("x.animz", knight, ".animz"), animz::cli::UsageError);
  CHECK_THROWS_AS(output_paths("-", knight, ".animz"), animz::cli::UsageError);
  CHECK_THROWS_WITH_AS(output_paths("o/{bogus}.animz", one, ".animz"), doctest::Contains("unknown field {bogus}"),
                       std::runtime_error);
  CHECK_THROWS_AS(output_paths("o/{stem.animz", one, ".animz"), std::runtime_error);
  // Two inputs with one stem get _2, in input order.
  const std::vector<R> same{{"a/walk.bvh", "walk", 0}, {"b/walk.bvh", "walk", 0}, {"c/walk.bvh", "walk", 0}};
  CHECK(output_paths("out", same, ".animz") ==
        std::vector<std::string>{"out/walk.animz", "out/walk_2.animz", "out/walk_3.animz"});
  CHECK(animz::cli::file_stem("x/y/clip.acl.sjson") == "clip");
  CHECK(animz::cli::sanitize(".hidden name") == "_.hidden_name");
}

TEST_CASE("clip_selected: exact names and globs, none selects all") {
  using animz::cli::clip_selected;
  CHECK(clip_selected("Walk", {}));
  CHECK(clip_selected("Walk", {"Walk"}));
  CHECK_FALSE(clip_selected("Walk", {"walk"}));
  CHECK(clip_selected("Walk_Fast", {"Run", "Walk*"}));
  CHECK_FALSE(clip_selected("Idle", {"Run", "Walk*"}));
  CHECK(clip_selected("[weird]", {"[weird]"}));  // an exact name wins over its reading as a glob
}

TEST_CASE("expand_inputs: files as given, folders recursively by extension, globs sorted, each file once") {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("animz_expand_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "lib/sub");
  fs::create_directories(d / "lib/.git");
  fs::create_directories(d / "empty");
  for (const char* f : {"lib/b.bvh", "lib/a.GLB", "lib/sub/c.acl.sjson", "lib/notes.txt", "lib/.git/x.bvh", "z.gltf"})
    std::ofstream(d / f) << "x";
  using animz::cli::expand_inputs;
  const std::string lib = (d / "lib").string();
  CHECK(expand_inputs({lib}) == std::vector<std::string>{lib + "/a.GLB", lib + "/b.bvh", lib + "/sub/c.acl.sjson"});
  CHECK(expand_inputs({(d / "lib/*.bvh").string(), lib + "/b.bvh"}) == std::vector<std::string>{lib + "/b.bvh"});
  CHECK(expand_inputs({(d / "*").string()}).size() == 4);  // lib's three and z.gltf; empty/ adds none
  CHECK(expand_inputs({(d / "missing.bvh").string()}) == std::vector<std::string>{(d / "missing.bvh").string()});
  CHECK_THROWS_WITH_AS(expand_inputs({(d / "empty").string()}), doctest::Contains("no clip file"), std::runtime_error);
  CHECK_THROWS_WITH_AS(expand_inputs({(d / "*.fbx").string()}), doctest::Contains("no clip file matches"),
                       std::runtime_error);
  fs::remove_all(d);
}
