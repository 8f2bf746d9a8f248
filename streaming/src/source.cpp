#include <animz/streaming/source.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <thread>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

namespace animz::streaming {

const char* describe(Status s) {
  switch (s) {
    case Status::NotReady: return "block not resident yet";
    case Status::IoError: return "read error";
    case Status::OverBudget: return "over the memory budget";
    default: return uint8_t(s) < kStatusCount ? animz::describe(animz::Status(uint8_t(s))) : "unknown status";
  }
}

Status StreamError::set(Status s, const char* format, ...) {
  status = s;
  va_list args;
  va_start(args, format);
  std::vsnprintf(message, sizeof message, format, args);
  va_end(args);
  return s;
}

namespace {

// The range [offset, offset + size) checked against a size without overflow.
bool fits(uint64_t offset, uint64_t size, uint64_t total) { return offset <= total && size <= total - offset; }

class MemorySource final : public Source {
 public:
  explicit MemorySource(std::span<const std::byte> bytes) : bytes_(bytes) {}
  explicit MemorySource(std::vector<std::byte> owned) : owned_(std::move(owned)), bytes_(owned_) {}

  Status size(uint64_t& out, StreamError&) override {
    out = bytes_.size();
    return Status::Ok;
  }
  Status read(uint64_t offset, std::span<std::byte> out, StreamError& error) override {
    if (!fits(offset, out.size(), bytes_.size()))
      return error.set(Status::Truncated, "<memory>: bytes [%llu, %llu) are past its end (%zu bytes)",
                       (unsigned long long)offset, (unsigned long long)(offset + out.size()), bytes_.size());
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + offset, out.size());  // a 0-byte block may have no data()
    return Status::Ok;
  }
  std::span<const std::byte> direct(uint64_t offset, uint64_t size) const override {
    if (!fits(offset, size, bytes_.size())) return {};
    return bytes_.subspan(size_t(offset), size_t(size));
  }
  const char* kind() const override { return "memory"; }
  const char* name() const override { return "<memory>"; }

 private:
  std::vector<std::byte> owned_;
  std::span<const std::byte> bytes_;
};

// Shared by the two file sources: the descriptor, the path and a size check by fstat.
class FileBase : public Source {
 public:
  ~FileBase() override {
    if (fd_ >= 0) ::close(fd_);
  }
  const char* name() const override { return path_.c_str(); }

  Status size(uint64_t& out, StreamError& error) override {
    struct stat st;
    if (::fstat(fd_, &st) != 0) return error.set(Status::IoError, "%s: fstat failed: %s", name(), std::strerror(errno));
    out = uint64_t(st.st_size);
    return Status::Ok;
  }

 protected:
  Status open_fd(const std::string& path, StreamError& error) {
    path_ = path;
    // Non-blocking, so that a FIFO is refused at once instead of waiting for a writer.
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd_ < 0) return error.set(Status::IoError, "%s: cannot open: %s", path.c_str(), std::strerror(errno));
    struct stat st;
    if (::fstat(fd_, &st) != 0) return error.set(Status::IoError, "%s: fstat failed: %s", name(), std::strerror(errno));
    if (!S_ISREG(st.st_mode))
      return error.set(Status::IoError, "%s: is %s, not a regular file", name(),
                       S_ISDIR(st.st_mode) ? "a folder" : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                                                        : S_ISCHR(st.st_mode)  ? "a character device"
                                                                               : "not a regular file");
    return Status::Ok;
  }

  // Truncated with both sizes when [offset, offset + size) is no longer inside the file.
  Status check_range(uint64_t offset, uint64_t size, StreamError& error) {
    uint64_t now = 0;
    if (Status s = this->size(now, error); s != Status::Ok) return s;
    if (!fits(offset, size, now))
      return error.set(Status::Truncated, "%s: bytes [%llu, %llu) are past the end of the file, which is now %llu bytes",
                       name(), (unsigned long long)offset, (unsigned long long)(offset + size), (unsigned long long)now);
    return Status::Ok;
  }

  // pread until done; a short read means the file ended.
  Status pread_all(uint64_t offset, std::span<std::byte> out, StreamError& error) {
    if (out.empty()) return check_range(offset, 0, error);
    size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::pread(fd_, out.data() + done, out.size() - done, off_t(offset + done));
      if (n < 0) {
        if (errno == EINTR) continue;
        return error.set(Status::IoError, "%s: read of bytes [%llu, %llu) failed: %s", name(),
                         (unsigned long long)offset, (unsigned long long)(offset + out.size()), std::strerror(errno));
      }
      if (n == 0) {
        uint64_t now = 0;
        StreamError ignored;
        size(now, ignored);
        return error.set(Status::Truncated, "%s: bytes [%llu, %llu) are past the end of the file, which is now %llu bytes",
                         name(), (unsigned long long)offset, (unsigned long long)(offset + out.size()),
                         (unsigned long long)now);
      }
      done += size_t(n);
    }
    return Status::Ok;
  }

  int fd_ = -1;
  std::string path_;
};

class StreamedFileSource final : public FileBase {
 public:
  Status open(const std::string& path, StreamError& error) {
    if (Status s = open_fd(path, error); s != Status::Ok) return s;
    // No kernel read-ahead beyond what the streamer advises: blocks are read where the players are, not in order.
    ::posix_fadvise(fd_, 0, 0, POSIX_FADV_RANDOM);
    return Status::Ok;
  }
  Status read(uint64_t offset, std::span<std::byte> out, StreamError& error) override {
    return pread_all(offset, out, error);
  }
  void advise(uint64_t offset, uint64_t size, Access access) override {
    if (access == Access::Sequential) ::posix_fadvise(fd_, off_t(offset), off_t(size), POSIX_FADV_SEQUENTIAL);
    // WILLNEED starts the read in the kernel and returns: the I/O thread's later pread finds the pages there.
    ::posix_fadvise(fd_, off_t(offset), off_t(size), POSIX_FADV_WILLNEED);
  }
  const char* kind() const override { return "file"; }
};

// The mapping is never read by the CPU: a page of a file cut under its mapping raises SIGBUS when touched, at any
// moment (the file can be cut between any check and the copy). The kernel copies instead, and reports a page the
// file no longer covers as an error: one block with pread (cheaper than the alternative for one range), a batch
// of blocks with one process_vm_readv on our own process (read_many), which walks the mapping like a debugger
// would and fails with EFAULT, or stops short, at a missing page. Where process_vm_readv is refused (a seccomp
// filter, a kernel without CONFIG_CROSS_MEMORY_ATTACH) batches go through pread one by one, found once at open.
class MappedFileSource final : public FileBase {
 public:
  ~MappedFileSource() override {
    if (map_) ::munmap(map_, map_size_);
  }
  Status open(const std::string& path, StreamError& error) {
    if (Status s = open_fd(path, error); s != Status::Ok) return s;
    uint64_t n = 0;
    if (Status s = size(n, error); s != Status::Ok) return s;
    map_size_ = size_t(n);
    if (map_size_ == 0) return Status::Ok;  // nothing to map; every read reports Truncated
    void* p = ::mmap(nullptr, map_size_, PROT_READ, MAP_SHARED, fd_, 0);
    if (p == MAP_FAILED) {
      map_size_ = 0;
      return error.set(Status::IoError, "%s: mmap failed: %s", path.c_str(), std::strerror(errno));
    }
    map_ = static_cast<std::byte*>(p);
    ::madvise(map_, map_size_, MADV_RANDOM);
    // Probe the copy on the first byte (which may itself be cut by now: then pread is as good a way to fail).
    pid_ = ::getpid();
    std::byte probe;
    iovec local{&probe, 1}, remote{map_, 1};
    use_pread_ = ::process_vm_readv(pid_, &local, 1, &remote, 1, 0) != 1;
    return Status::Ok;
  }

  Status read(uint64_t offset, std::span<std::byte> out, StreamError& error) override {
    return pread_all(offset, out, error);
  }

  // One range is cheaper through read(); ranges past the mapping (the file grew since open) stop the batch.
  size_t read_many(std::span<const ReadRange> ranges) override {
    return use_pread_ || ranges.size() < 2 ? 0 : copy(ranges);
  }

  void advise(uint64_t offset, uint64_t size, Access access) override {
    if (!map_ || !fits(offset, size, map_size_) || size == 0) return;
    // madvise wants a page-aligned start.
    const uint64_t page = uint64_t(::sysconf(_SC_PAGESIZE));
    const uint64_t begin = offset / page * page;
    void* at = map_ + begin;
    const size_t length = size_t(offset + size - begin);
    if (access == Access::Sequential) ::madvise(at, length, MADV_SEQUENTIAL);
    ::madvise(at, length, MADV_WILLNEED);
  }
  const char* kind() const override { return "mmap"; }

 private:
  // Copies the leading ranges that lie inside the mapping, up to kBatch per system call; returns how many
  // were copied whole. A page the file no longer covers stops the copy there.
  size_t copy(std::span<const ReadRange> ranges) {
    constexpr size_t kBatch = 64;  // well under IOV_MAX (1024)
    size_t done = 0;
    while (done < ranges.size()) {
      iovec local[kBatch], remote[kBatch];
      size_t n = 0, want = 0;
      for (; n < kBatch && done + n < ranges.size(); ++n) {
        const ReadRange& r = ranges[done + n];
        if (!fits(r.offset, r.out.size(), map_size_)) break;
        local[n] = {r.out.data(), r.out.size()};
        remote[n] = {map_ + r.offset, r.out.size()};
        want += r.out.size();
      }
      if (n == 0) break;
      ssize_t got;
      do got = ::process_vm_readv(pid_, local, n, remote, n, 0);
      while (got < 0 && errno == EINTR);
      if (got == ssize_t(want)) {
        done += n;
        continue;
      }
      for (size_t i = 0; i < n && got >= ssize_t(local[i].iov_len); ++i, ++done) got -= ssize_t(local[i].iov_len);
      break;
    }
    return done;
  }

  std::byte* map_ = nullptr;
  size_t map_size_ = 0;
  pid_t pid_ = 0;
  bool use_pread_ = false;
};

}  // namespace

std::unique_ptr<Source> memory_source(std::span<const std::byte> bytes) { return std::make_unique<MemorySource>(bytes); }
std::unique_ptr<Source> memory_source(std::vector<std::byte> bytes) {
  return std::make_unique<MemorySource>(std::move(bytes));
}

Status open_mapped_file(const std::string& path, std::unique_ptr<Source>& out, StreamError* error) {
  StreamError local;
  StreamError& e = error ? *error : local;
  auto s = std::make_unique<MappedFileSource>();
  if (Status st = s->open(path, e); st != Status::Ok) return st;
  out = std::move(s);
  return Status::Ok;
}

Status open_streamed_file(const std::string& path, std::unique_ptr<Source>& out, StreamError* error) {
  StreamError local;
  StreamError& e = error ? *error : local;
  auto s = std::make_unique<StreamedFileSource>();
  if (Status st = s->open(path, e); st != Status::Ok) return st;
  out = std::move(s);
  return Status::Ok;
}

FaultySource::FaultySource(std::unique_ptr<Source> inner, const FaultPlan& plan) : inner_(std::move(inner)), plan_(plan) {}

void FaultySource::set_plan(const FaultPlan& plan) {
  std::lock_guard lock(mutex_);
  plan_ = plan;
  count_ = 0;
}

uint64_t FaultySource::reads() const {
  std::lock_guard lock(mutex_);
  return reads_;
}
uint64_t FaultySource::injected_failures() const {
  std::lock_guard lock(mutex_);
  return failures_;
}
uint64_t FaultySource::injected_corruptions() const {
  std::lock_guard lock(mutex_);
  return corruptions_;
}

Status FaultySource::size(uint64_t& out, StreamError& error) {
  if (Status s = inner_->size(out, error); s != Status::Ok) return s;
  std::lock_guard lock(mutex_);
  out = std::min(out, plan_.shrink_to);
  return Status::Ok;
}

Status FaultySource::read(uint64_t offset, std::span<std::byte> out, StreamError& error) {
  FaultPlan plan;
  bool fail = false, corrupt = false;
  {
    std::lock_guard lock(mutex_);
    plan = plan_;
    const uint64_t n = ++count_;
    ++reads_;
    fail = (plan.fail_every && n % plan.fail_every == 0) || plan_.fail_next > 0 ||
           (offset < plan.fail_end && offset + out.size() > plan.fail_begin);
    if (plan_.fail_next > 0) --plan_.fail_next;
    corrupt = !fail && plan.corrupt_every && n % plan.corrupt_every == 0;
    failures_ += fail;
    corruptions_ += corrupt;
  }
  if (plan.delay_us) std::this_thread::sleep_for(std::chrono::microseconds(plan.delay_us));
  if (fail)
    return error.set(Status::IoError, "%s: injected read error at bytes [%llu, %llu)", name(),
                     (unsigned long long)offset, (unsigned long long)(offset + out.size()));
  if (offset + out.size() > plan.shrink_to)
    return error.set(Status::Truncated, "%s: bytes [%llu, %llu) are past the end of the file, which is now %llu bytes",
                     name(), (unsigned long long)offset, (unsigned long long)(offset + out.size()),
                     (unsigned long long)plan.shrink_to);
  if (Status s = inner_->read(offset, out, error); s != Status::Ok) return s;
  if (corrupt && !out.empty()) out[out.size() / 2] ^= std::byte{0x10};
  return Status::Ok;
}

}  // namespace animz::streaming
