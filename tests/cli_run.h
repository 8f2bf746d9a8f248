// The animz command-line tool run as a subprocess, for the tests that drive it (cli_test.cpp, cli_gltf_test.cpp):
// scratch folders, the run, its exit code and output.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

namespace animz::test {

namespace fs = std::filesystem;

struct Run {
  int code = -1;  // exit code, or 128 + signal
  std::string out, err;
};

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A scratch folder per test case (ctest runs cases in parallel), removed at the end.
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& name)
      : dir(fs::temp_directory_path() / ("animz_cli_test_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir, ec);
  }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

// Runs `animz ARGS...` through the shell; prefix is shell text put before it (e.g. "ulimit -f 8;"), wrapper a
// command that runs it (e.g. "timeout 20").
inline Run run_animz(const Scratch& s, const std::vector<std::string>& args, const std::string& prefix = "",
                     const std::string& wrapper = "") {
  std::string cmd = prefix + " exec " + wrapper + " " + quote(ANIMZ_CLI);
  for (const std::string& a : args) cmd += " " + quote(a);
  const std::string out = s / ".stdout", err = s / ".stderr";
  cmd = "(" + cmd + ") >" + quote(out) + " 2>" + quote(err);
  const int status = std::system(cmd.c_str());
  Run r;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.out = read_text(out);
  r.err = read_text(err);
  fs::remove(out);
  fs::remove(err);
  // In a sanitizer build a report from the tool must fail the test, even where exit 1 is the expected code.
  INFO("animz stderr:\n" << r.err);
  CHECK_FALSE(contains(r.err, "Sanitizer"));
  CHECK_FALSE(contains(r.err, "runtime error:"));
  return r;
}

}  // namespace animz::test
