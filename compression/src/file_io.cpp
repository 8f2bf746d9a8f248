#include <animz/compression/file_io.h>

#include <animz/compression/clip.h>
#include <animz/runtime/clip_view.h>

#include "file_io.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace animz::offline {

namespace {

std::string why(int e) { return std::strerror(e); }

// What a stat mode is, for "path: is a FIFO, not a regular file".
const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a folder";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// Closes on scope exit.
struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Opens a regular file for reading and gives its size. Non-blocking, so that opening a FIFO returns at once
// (to be refused) instead of waiting for a writer; reads of a regular file ignore the flag.
int open_regular(const std::string& path, uint64_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw Error(path + ": cannot open: " + why(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw Error(path + ": cannot open: " + why(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw Error(path + ": is " + std::string(kind_of(st.st_mode)) + ", not a regular file");
  }
  size = uint64_t(st.st_size);
  return fd;
}

// Exactly n bytes at offset; a file that ends early shrank after fstat.
void read_exact(int fd, const std::string& path, uint64_t offset, void* out, size_t n) {
  size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, static_cast<char*>(out) + done, n - done, off_t(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(path + ": read error: " + why(errno));
    if (r == 0)
      throw Error(path + ": the file ended at byte " + std::to_string(offset + done) + " while being read (it shrank)");
    done += size_t(r);
  }
}

std::string size_limit_text(uint64_t bytes) {
  if (bytes % (uint64_t(1) << 30) == 0) return std::to_string(bytes >> 30) + " GiB";
  if (bytes % (uint64_t(1) << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

template <typename Buffer>
Buffer read_regular(const std::string& path, uint64_t max_bytes) {
  uint64_t size = 0;
  const Fd f(open_regular(path, size));
  if (size > max_bytes)
    throw Error(path + ": " + std::to_string(size) + " bytes is more than the " + size_limit_text(max_bytes) + " limit");
  Buffer out(size_t(size), typename Buffer::value_type{});
  read_exact(f.fd, path, 0, out.data(), out.size());
  return out;
}

}  // namespace

std::vector<std::byte> read_file(const std::string& path, uint64_t max_bytes) {
  return read_regular<std::vector<std::byte>>(path, max_bytes);
}

std::string read_text_file(const std::string& path) { return read_regular<std::string>(path, uint64_t(1) << 31); }

std::vector<std::byte> read_animz_file(const std::string& path) {
  uint64_t size = 0;
  const Fd f(open_regular(path, size));
  std::byte header[format::kPeekBytes];
  const size_t head = size_t(std::min<uint64_t>(size, format::kPeekBytes));
  read_exact(f.fd, path, 0, header, head);
  uint32_t metadata_size = 0;
  uint64_t file_size = 0;
  if (const Status s = ClipView::peek_sizes(std::span(header, head), metadata_size, file_size); s != Status::Ok) {
    if (s == Status::Truncated)
      throw Error(path + ": " + describe(s) + " (" + std::to_string(size) + " bytes, shorter than the header)");
    throw Error(path + ": " + describe(s) + (s == Status::BadMagic ? "" : " (in the header)"));
  }
  if (size < file_size)
    throw Error(path + ": " + describe(Status::Truncated) + " (" + std::to_string(size) + " of " +
                std::to_string(file_size) + " bytes)");
  if (size > file_size)
    throw Error(path + ": " + std::to_string(size - file_size) + " bytes after the end of the clip (the header says " +
                std::to_string(file_size) + " bytes, the file has " + std::to_string(size) + ")");
  std::vector<std::byte> out(static_cast<size_t>(file_size));
  std::memcpy(out.data(), header, head);
  read_exact(f.fd, path, head, out.data() + head, out.size() - head);
  return out;
}

// ---- writing ----

namespace {

constexpr int kMaxSymlinkHops = 40;                   // as the kernel's ELOOP limit
constexpr std::chrono::seconds kStaleAfter{10};       // a temporary file unchanged this long, unlocked, is stale

std::string folder_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string name_of(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The file a chain of symlinks ends at (which may not exist yet: a dangling link is written through).
std::string resolve_links(const std::string& path) {
  std::string at = path;
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    struct stat st;
    if (::lstat(at.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return at;
    std::string target(size_t(st.st_size > 0 ? st.st_size : 4096) + 1, '\0');
    const ssize_t n = ::readlink(at.c_str(), target.data(), target.size());
    if (n < 0) throw Error(path + ": cannot read the symlink " + at + ": " + why(errno));
    target.resize(size_t(n));
    at = !target.empty() && target[0] == '/' ? target : folder_of(at) + "/" + target;
  }
  throw Error(path + ": more than " + std::to_string(kMaxSymlinkHops) + " symlinks in a row (a loop?)");
}

void write_all(int fd, const std::string& path, const std::vector<std::byte>& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw Error(path + ": write failed: " + why(w < 0 ? errno : EIO));
    done += size_t(w);
  }
}

// A FIFO, a device or standard output: written as it is, never replaced.
void write_direct(int fd, const std::string& path, const std::vector<std::byte>& bytes) {
  write_all(fd, path, bytes);
}

// A file with several hard links: overwritten in place so every name keeps seeing it. Space is reserved
// first, so that a full disk or RLIMIT_FSIZE fails before the old bytes change.
void write_in_place(const std::string& path, const std::string& target, const std::vector<std::byte>& bytes) {
  const Fd f(::open(target.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY));
  if (f.fd < 0) throw Error(path + ": cannot open for writing: " + why(errno));
  if (!bytes.empty()) {
    const int e = ::posix_fallocate(f.fd, 0, off_t(bytes.size()));
    if (e != 0 && e != EOPNOTSUPP && e != EINVAL) throw Error(path + ": cannot reserve " + std::to_string(bytes.size()) +
                                                              " bytes: " + why(e));
  }
  write_all(f.fd, path, bytes);
  if (::ftruncate(f.fd, off_t(bytes.size())) != 0 || ::fsync(f.fd) != 0)
    throw Error(path + ": write failed: " + why(errno));
}

// Removes temporary files a killed run left for this name: the prefix and 6 more characters, a regular file
// owned by us, not changed for kStaleAfter, and not locked (a live writer holds its lock until the rename).
// The lock is taken before the unlink, so a writer cannot be between its lock and its rename meanwhile.
void remove_stale_temps(const std::string& dir, const std::string& prefix) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  const time_t now = ::time(nullptr);
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string p = dir + "/" + name;
    const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) continue;
    struct stat st, again;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == ::geteuid() &&
        now - st.st_mtime >= kStaleAfter.count() && ::flock(fd, LOCK_EX | LOCK_NB) == 0 &&
        ::lstat(p.c_str(), &again) == 0 && again.st_ino == st.st_ino && again.st_dev == st.st_dev)
      ::unlink(p.c_str());
    ::close(fd);
  }
  ::closedir(d);
}

// A new, exclusive temporary file dir/prefixXXXXXX created with mode (the umask applies, as for any new file).
int create_temp(const std::string& path, const std::string& dir, const std::string& prefix, mode_t mode,
                std::string& tmp) {
  static std::atomic<uint64_t> counter{0};
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  for (int attempt = 0; attempt < 100; ++attempt) {
    uint64_t x = uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()) ^
                 (uint64_t(::getpid()) << 32) ^ (counter.fetch_add(1) * 0x9e3779b97f4a7c15ull);
    x ^= x >> 31;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 29;
    std::string suffix(6, 'a');
    for (char& c : suffix) {
      c = kChars[x % 62];
      x /= 62;
    }
    tmp = dir + "/" + prefix + suffix;
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode);
    if (fd >= 0) {
      ::flock(fd, LOCK_EX);  // held until close: marks the file as live for remove_stale_temps
      return fd;
    }
    if (errno != EEXIST) break;
  }
  throw Error(path + ": cannot create a temporary file in " + dir + ": " + why(errno));
}

}  // namespace

std::string temp_file_prefix(const std::string& name) { return "." + name + ".animz-tmp."; }

void write_file_atomic(const std::string& path, const std::vector<std::byte>& bytes) {
  if (path.empty()) throw Error("an empty output file name");
  if (path == "-") return write_direct(STDOUT_FILENO, "<standard output>", bytes);

  struct stat st;
  const bool exists = ::stat(path.c_str(), &st) == 0;  // through any symlinks
  if (!exists && errno != ENOENT) throw Error(path + ": cannot write: " + why(errno));
  if (exists && S_ISDIR(st.st_mode)) throw Error(path + ": is a folder, not a file");
  if (exists && !S_ISREG(st.st_mode)) {
    // Opened by its own name, so the kernel resolves links such as /dev/stdout -> /proc/self/fd/1 -> pipe.
    // A FIFO blocks here until a reader opens it, as any writer to a FIFO does.
    const Fd f(::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY));
    if (f.fd < 0) throw Error(path + ": cannot open " + std::string(kind_of(st.st_mode)) + " for writing: " + why(errno));
    return write_direct(f.fd, path, bytes);
  }
  // A regular file or a new name: the rename must happen where the last symlink points, not over the link.
  const std::string target = resolve_links(path);
  if (exists && st.st_nlink > 1) return write_in_place(path, target, bytes);

  const std::string dir = folder_of(target), prefix = temp_file_prefix(name_of(target));
  remove_stale_temps(dir, prefix);
  const mode_t mode = exists ? (st.st_mode & 0777) : 0666;
  std::string tmp;
  const int fd = create_temp(path, dir, prefix, mode, tmp);
  try {
    write_all(fd, path, bytes);
    if (exists) {
      // Best effort: only root (or a member of the group) may give the file its old owner back.
      if (st.st_uid != ::geteuid() || st.st_gid != ::getegid()) (void)::fchown(fd, st.st_uid, st.st_gid);
      if (::fchmod(fd, mode) != 0) throw Error(path + ": cannot keep its permissions: " + why(errno));
    }
    // The data must be on disk before the rename makes it visible under the real name.
    if (::fsync(fd) != 0) throw Error(path + ": write failed: " + why(errno));
    if (::rename(tmp.c_str(), target.c_str()) != 0)
      throw Error(path + ": cannot rename the temporary file into place: " + why(errno));
  } catch (...) {
    ::unlink(tmp.c_str());
    ::close(fd);
    throw;
  }
  if (::close(fd) != 0) throw Error(path + ": write failed: " + why(errno));
}

}  // namespace animz::offline
