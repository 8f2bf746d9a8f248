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
  const Run r = run(p, {"a.bvh", "--threshold", "0.5", "-j=3", "--fast", "b.gltf", "-o", "out.animz",
                        "--high-accuracy", "hand_r,,weapon", "--high-accuracy=camera", "--", "--odd-name.bvh"});
  REQUIRE_FALSE(r.code);
  CHECK(o.files == std::vector<std::string>{"a.bvh", "b.gltf", "--odd-name.bvh"});
  CHECK(o.threshold == 0.5f);
  CHECK(o.jobs == 3);
  CHECK(o.fast);
  CHECK(o.out == "out.animz");
  CHECK(o.names == std::vector<std::string>{"hand_r", "weapon", "camera"});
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
  const Run r = run(p, {"--bogus", "--help"});
  // --bogus comes first and is an error: the line is read in order.
  CHECK(r.code == animz::cli::kExitUsage);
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
