// read_file, read_animz_file and write_file_atomic (compression/file_io.h) on what hostile inputs and careless
// pipelines give them: FIFOs, devices, folders, sparse and short files, trailing bytes; symlinks, hard links,
// devices and modes on output; temporary files left by a killed run. Issue 12, parts 3 and 6.
#include <animz/compression/compress.h>
#include <animz/compression/file_io.h>
#include <animz/compression/import.h>
#include <animz/runtime/clip_view.h>
#include <animz/runtime/detail/header_layout.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "test_data.h"

namespace fs = std::filesystem;
using namespace animz;
using namespace animz::offline;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    static int counter = 0;
    dir = fs::temp_directory_path() / ("animz_file_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

std::vector<std::byte> bytes_of(const std::string& s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The message of the Error fn throws (fails the test if it throws none).
template <typename Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  FAIL("no Error thrown");
  return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A small valid .animz file, from the project's own procedural walk.
std::string animz_bytes() {
  const std::vector<std::byte> b =
      compress(import_file(std::string(ANIMZ_SOURCE_DIR) + "/assets/procedural_walk.bvh").clips.at(0));
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

mode_t mode_of(const std::string& path) {
  struct stat st;
  REQUIRE(::stat(path.c_str(), &st) == 0);
  return st.st_mode & 0777;
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("read_file refuses folders, FIFOs and devices at once, and reads exactly a regular file") {
  Scratch s;
  const std::string fifo = s / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // A FIFO with no writer would block a plain open() forever; these return at once.
  CHECK(contains(error_of([&] { read_file(fifo); }), fifo + ": is a FIFO (named pipe), not a regular file"));
  CHECK(contains(error_of([&] { read_animz_file(fifo); }), "FIFO"));
  CHECK(contains(error_of([&] { read_file("/dev/zero"); }), "/dev/zero: is a character device, not a regular file"));
  CHECK(contains(error_of([&] { read_animz_file("/dev/zero"); }), "character device"));
  CHECK(contains(error_of([&] { read_file(s.dir.string()); }), ": is a folder, not a regular file"));
  CHECK(contains(error_of([&] { read_file(s / "missing"); }), "missing: cannot open: No such file"));

  const std::string text = s / "text";
  spit(text, "hello");
  const std::vector<std::byte> b = read_file(text);
  CHECK(std::string(reinterpret_cast<const char*>(b.data()), b.size()) == "hello");
  CHECK(contains(error_of([&] { read_file(text, 4); }), "5 bytes is more than the 4 bytes limit"));
}

TEST_CASE("read_animz_file reads the header first and then only what it says") {
  Scratch s;
  const std::string good = animz_bytes();
  const std::string path = s / "clip.animz";
  spit(path, good);
  const std::vector<std::byte> b = read_animz_file(path);
  CHECK(b.size() == good.size());
  CHECK(std::memcmp(b.data(), good.data(), good.size()) == 0);

  // A 6 GB sparse file of zeros: refused after its first 64 bytes (it used to be read whole, then bad_alloc).
  const std::string sparse = s / "sparse.animz";
  {
    const int fd = ::open(sparse.c_str(), O_WRONLY | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::ftruncate(fd, off_t(6) << 30) == 0);
    ::close(fd);
  }
  CHECK(contains(error_of([&] { read_animz_file(sparse); }), sparse + ": not an animz clip (bad magic)"));
  // A good header on a 6 GB file: the header's size is believed only as far as the file bears it out.
  {
    const int fd = ::open(sparse.c_str(), O_WRONLY);
    REQUIRE(::pwrite(fd, good.data(), 64, 0) == 64);
    ::close(fd);
  }
  CHECK(contains(error_of([&] { read_animz_file(sparse); }), "bytes after the end of the clip (the header says " +
                                                                  std::to_string(good.size()) + " bytes, the file has 6442450944)"));

  // Trailing bytes are reported, not ignored.
  const std::string trailing = s / "trailing.animz";
  spit(trailing, good + "xyz");
  CHECK(contains(error_of([&] { read_animz_file(trailing); }),
                 trailing + ": 3 bytes after the end of the clip (the header says " + std::to_string(good.size()) +
                     " bytes, the file has " + std::to_string(good.size() + 3) + ")"));
  // Short files, with both sizes.
  const std::string cut = s / "cut.animz";
  spit(cut, good.substr(0, 100));
  CHECK(contains(error_of([&] { read_animz_file(cut); }),
                 cut + ": file is truncated (100 of " + std::to_string(good.size()) + " bytes)"));
  spit(cut, good.substr(0, 10));
  CHECK(contains(error_of([&] { read_animz_file(cut); }), "(10 bytes, shorter than the header)"));
  spit(cut, "");
  CHECK(contains(error_of([&] { read_animz_file(cut); }), "(0 bytes, shorter than the header)"));

  // The header's own checks: a file size below the metadata size is corrupt before any more is read.
  std::string bad = good;
  const uint32_t tiny = 10;
  std::memcpy(bad.data() + format::v2::kFileSizeOffset, &tiny, 4);
  spit(cut, bad);
  CHECK(contains(error_of([&] { read_animz_file(cut); }), "corrupt"));
}

TEST_CASE("peek_sizes: what the header says, with open()'s checks") {
  const std::string good = animz_bytes();
  const auto* p = reinterpret_cast<const std::byte*>(good.data());
  uint32_t metadata = 0;
  uint64_t file = 0;
  REQUIRE(ClipView::peek_sizes(std::span(p, 64), metadata, file) == Status::Ok);
  CHECK(file == good.size());
  ClipView v;
  REQUIRE(ClipView::open(std::span(p, good.size()), v) == Status::Ok);
  CHECK(metadata == v.metadata_size());
  CHECK(ClipView::peek_sizes(std::span(p, format::v2::kHeaderSize - 1), metadata, file) == Status::Truncated);
  std::string bad = good;
  bad[0] = 'X';
  CHECK(ClipView::peek_sizes(std::span(reinterpret_cast<const std::byte*>(bad.data()), 64), metadata, file) ==
        Status::BadMagic);
}

TEST_CASE("write_file_atomic through a symlink writes the target, in the target's folder") {
  Scratch s;
  fs::create_directories(s.dir / "real");
  const std::string target = s / "real/out.animz";
  spit(target, "old");
  const std::string link = s / "link.animz";
  fs::create_symlink("real/out.animz", link);  // relative, resolved against the link's folder
  const std::string chain = s / "chain.animz";
  fs::create_symlink(link, chain);  // a link to a link
  write_file_atomic(chain, bytes_of("new"));
  CHECK(fs::is_symlink(link));
  CHECK(fs::is_symlink(chain));
  CHECK(slurp(target) == "new");
  CHECK(names_in(s.dir / "real") == std::vector<std::string>{"out.animz"});  // no temporary left behind

  // A dangling link: its target is created.
  const std::string dangling = s / "dangling.animz";
  fs::create_symlink("real/created.animz", dangling);
  write_file_atomic(dangling, bytes_of("made"));
  CHECK(fs::is_symlink(dangling));
  CHECK(slurp(s / "real/created.animz") == "made");

  // A loop is one clear error.
  fs::create_symlink(s / "loop_b", s / "loop_a");
  fs::create_symlink(s / "loop_a", s / "loop_b");
  CHECK(contains(error_of([&] { write_file_atomic(s / "loop_a", bytes_of("x")); }), "loop_a: "));
}

TEST_CASE("write_file_atomic keeps hard links: every name sees the new bytes") {
  Scratch s;
  const std::string a = s / "a.animz", b = s / "b.animz";
  spit(a, "an old, longer content");
  fs::create_hard_link(a, b);
  write_file_atomic(a, bytes_of("new"));
  CHECK(fs::hard_link_count(a) == 2);
  CHECK(slurp(a) == "new");
  CHECK(slurp(b) == "new");
  CHECK(names_in(s.dir) == std::vector<std::string>{"a.animz", "b.animz"});
}

TEST_CASE("write_file_atomic writes FIFOs and devices directly, never renaming over them") {
  Scratch s;
  // /dev/null stays a character device (as root, it used to be replaced by a regular file).
  write_file_atomic("/dev/null", bytes_of("discarded"));
  struct stat st;
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));

  const std::string fifo = s / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  write_file_atomic(fifo, bytes_of("through the pipe"));
  reader.join();
  CHECK(got == "through the pipe");
  REQUIRE(::lstat(fifo.c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  CHECK(names_in(s.dir) == std::vector<std::string>{"fifo"});

  CHECK(contains(error_of([&] { write_file_atomic(s.dir.string(), bytes_of("x")); }), ": is a folder, not a file"));
}

TEST_CASE("write_file_atomic keeps an existing file's mode, else honours the umask") {
  Scratch s;
  const std::string secret = s / "secret.animz";
  spit(secret, "old");
  fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write);
  write_file_atomic(secret, bytes_of("new"));
  CHECK(slurp(secret) == "new");
  CHECK(mode_of(secret) == 0600);  // it used to become 0644
  fs::permissions(secret, fs::perms(0640));
  write_file_atomic(secret, bytes_of("newer"));
  CHECK(mode_of(secret) == 0640);

  const mode_t old = ::umask(077);
  write_file_atomic(s / "new_private.animz", bytes_of("x"));
  ::umask(022);
  write_file_atomic(s / "new_shared.animz", bytes_of("x"));
  ::umask(old);
  CHECK(mode_of(s / "new_private.animz") == 0600);
  CHECK(mode_of(s / "new_shared.animz") == 0644);
}

TEST_CASE("write_file_atomic removes stale temporary files of a killed run, and only those") {
  Scratch s;
  const std::string out = s / "clip.animz";
  const std::string prefix = temp_file_prefix("clip.animz");
  CHECK(prefix == ".clip.animz.animz-tmp.");

  // A run killed in the middle of its write (a child process past its file size limit, killed by SIGXFSZ's
  // default action: no handler, no cleanup, as with kill -9).
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const rlimit fsize{16384, 16384}, core{0, 0};
    ::setrlimit(RLIMIT_FSIZE, &fsize);
    ::setrlimit(RLIMIT_CORE, &core);
    std::signal(SIGXFSZ, SIG_DFL);
    try {
      write_file_atomic(out, std::vector<std::byte>(size_t(1) << 20));
    } catch (...) {
    }
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGXFSZ);
  const std::vector<std::string> left = names_in(s.dir);
  REQUIRE(left.size() == 1);
  CHECK(left[0].rfind(prefix, 0) == 0);
  const std::string stale = s / left[0];
  CHECK(left[0].size() == prefix.size() + 6);

  // A fresh temporary file (maybe a live writer that has just created it) is left alone ...
  const std::string fresh = s / (prefix + "Fresh1");
  spit(fresh, "fresh");
  // ... and so is a locked one however old (a live writer holds its lock until the rename).
  const std::string locked = s / (prefix + "Locked");
  spit(locked, "locked");
  const int lock_fd = ::open(locked.c_str(), O_RDONLY);
  REQUIRE(::flock(lock_fd, LOCK_EX) == 0);
  // Other files with similar names are not ours to remove.
  const std::string other = s / (".other.animz" + std::string(".animz-tmp.") + "abcdef");
  const std::string longer = s / (prefix + "toolong1");
  spit(other, "x");
  spit(longer, "x");
  const auto hour_ago = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (const std::string& p : {stale, locked, other, longer}) fs::last_write_time(p, hour_ago);

  write_file_atomic(out, bytes_of("done"));
  CHECK(slurp(out) == "done");
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(fresh));
  CHECK(fs::exists(locked));
  CHECK(fs::exists(other));
  CHECK(fs::exists(longer));
  ::close(lock_fd);
}
