// Every input kept from fuzzing (tests/regressions/: inputs that once crashed or broke a promise) and every seed
// (tests/fuzz/corpus/) goes through the fuzz harness: it must be rejected with a status or decode cleanly, with
// no crash and no sanitizer report (the sanitizer build runs this too).
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <unistd.h>

#include "fuzz/fuzz_harness.h"
#include "fuzz/fuzz_streaming_harness.h"
#include "test_data.h"

namespace {

std::vector<std::filesystem::path> files_in(const std::string& dir) {
  std::vector<std::filesystem::path> out;
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.' && e.path().extension() != ".md")
        out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::byte> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(c.size());
  std::memcpy(out.data(), c.data(), c.size());
  return out;
}

void run_all(const std::string& dir, bool must_exist) {
  const std::vector<std::filesystem::path> files = files_in(dir);
  if (must_exist) CHECK(!files.empty());
  for (const auto& f : files) {
    CAPTURE(f.string());
    const std::vector<std::byte> bytes = read_bytes(f);
    const animz::fuzz::Outcome out = animz::fuzz::run(bytes);
    INFO("open: " << std::string(animz::describe(out.open)) << ", blocks " << out.blocks_ok << " ok / "
                  << out.blocks_failed << " failed, samples " << out.samples_ok << " ok / " << out.samples_failed
                  << " failed");
    CHECK(out.violation == nullptr);
    if (out.violation) MESSAGE(std::string(out.violation));
  }
  MESSAGE(dir << ": " << files.size() << " inputs");
}

// The same files, and fuzz_streaming's corpus, played through every streaming source (fuzz_streaming_harness.h).
void stream_all(const std::string& dir, bool must_exist) {
  const std::vector<std::filesystem::path> files = files_in(dir);
  if (must_exist) CHECK(!files.empty());
  const std::string scratch = "regression_stream." + std::to_string(::getpid()) + ".animz";
  uint32_t opened = 0, poses = 0;
  for (const auto& f : files) {
    CAPTURE(f.string());
    const animz::fuzz::StreamOutcome out = animz::fuzz::run_streaming(read_bytes(f), scratch);
    INFO("open: " << std::string(animz::streaming::describe(out.open[0])) << ", poses " << out.poses_ok << " ok / "
                  << out.poses_failed << " failed");
    CHECK(out.violation == nullptr);
    if (out.violation) MESSAGE(std::string(out.violation));
    opened += out.open[0] == animz::streaming::Status::Ok;
    poses += out.poses_ok;
  }
  std::filesystem::remove(scratch);
  MESSAGE(dir << ": " << files.size() << " inputs streamed, " << opened << " opened, " << poses << " poses checked");
}

}  // namespace

TEST_CASE("fuzz inputs play through every streaming source: regressions, seeds, fuzz_streaming's corpus") {
  stream_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/regressions", false);
  stream_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/fuzz/corpus", true);
  stream_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/fuzz/corpus_streaming", false);
}

TEST_CASE("fuzz regressions are rejected or decode cleanly") {
  run_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/regressions", false);
}

TEST_CASE("fuzz_clip_view's corpus is rejected or decodes cleanly") {
  run_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/fuzz/corpus_clip_view", true);
}

TEST_CASE("fuzz seeds are rejected or decode cleanly") {
  run_all(std::string(ANIMZ_SOURCE_DIR) + "/tests/fuzz/corpus", true);
}

TEST_CASE("the fuzz harness rejects simple non-clips") {
  const std::vector<std::byte> empty;
  CHECK(animz::fuzz::run(empty).open == animz::Status::Truncated);
  std::vector<std::byte> zeros(200, std::byte{0});
  CHECK(animz::fuzz::run(zeros).open == animz::Status::BadMagic);
}
