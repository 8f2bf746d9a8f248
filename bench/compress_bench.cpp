// animz_bench_compress: compression time per clip (default settings) on one thread and on every core, beside
// ACL 2.1's acl_compress_s for the same motion (../shared/reference/acl_ozz_reference*.csv). Each figure is the
// median of --runs compressions (wall clock, import excluded; the 1-thread runs also report their process CPU
// time, which a loaded machine inflates less than wall time). Asserts nothing; not part of ctest.
//
// Usage: animz_bench_compress [clip files...] [--filter TEXT] [--runs N] [--gltf-rate HZ] [--shared DIR]

#include "bench_common.h"

#include <animz/compression/compress.h>

#include <cinttypes>
#include <ctime>

using namespace animz;
using namespace animz::offline;
using namespace animz::bench;

namespace {

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string times(double v) { return std::isfinite(v) ? fmt(v, 2) + "x" : "-"; }

// CPU time of the whole process (every thread), seconds.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

struct Run {
  double seconds = NAN;
  double cpu = NAN;  // process CPU seconds: on a loaded machine, the work done apart from waiting for a core
  size_t bytes = 0;
  CompressStats stats;
};

Run time_compress(const Clip& clip, uint32_t threads, int runs) {
  CompressSettings settings;
  settings.threads = threads;
  std::vector<double> seconds, cpu;
  Run r;
  for (int i = 0; i < runs; ++i) {
    const double t0 = now_ns(), c0 = cpu_seconds();
    const std::vector<std::byte> bytes = compress(clip, settings, &r.stats);
    seconds.push_back((now_ns() - t0) * 1e-9);
    cpu.push_back(cpu_seconds() - c0);
    if (i > 0 && bytes.size() != r.bytes)
      std::fprintf(stderr, "warning: %s: output size changed between runs\n", clip.name.c_str());
    r.bytes = bytes.size();
  }
  r.seconds = median(seconds);
  r.cpu = median(cpu);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CommonArgs args;
  int runs = 3;
  animz::cli::Parser p("animz_bench_compress", "[CLIP...] [options]",
                       "Compresses each clip on 1 thread and on every core and prints size, error and time.");
  args.add_to(p, false);
  p.number("--runs", "N", "a whole number", "runs per figure, the median is printed (default 3)", &runs,
           animz::cli::Positive);
  if (auto code = p.parse(argc, argv)) return *code;
  print_machine("animz_bench_compress");
  const uint32_t cores = std::max(1u, std::thread::hardware_concurrency());
  std::printf("median of %d runs per figure; all threads = %u\n\n", runs, cores);
  const auto refs = read_references(args.shared_dir + "/reference");
  const std::vector<std::string> paths = args.paths.empty() ? default_clip_paths(args.shared_dir) : args.paths;
  const std::vector<BenchClip> clips = load_clips(paths, refs, args.filter, args.gltf_rate);
  if (clips.empty()) {
    std::fprintf(stderr, "no clips\n");
    return 1;
  }
  std::printf("| clip | joints | frames | animz bytes | ACL bytes | size animz/ACL | max error mm | 1 thread s | "
              "1 thread CPU s | %u threads s | %u threads CPU s | speed-up | ACL s | 1 thread / ACL | "
              "1 thread CPU / ACL | %u threads / ACL |\n",
              cores, cores, cores);
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  double total1 = 0, totaln = 0, cpu1 = 0, ref1 = 0, refn = 0, ref_cpu1 = 0, ref_acl = 0;
  for (const BenchClip& c : clips) {
    Run one, all;
    try {
      one = time_compress(c.clip, 1, runs);
      all = time_compress(c.clip, 0, runs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", c.label.c_str(), e.what());
      continue;
    }
    if (one.bytes != all.bytes)
      std::fprintf(stderr, "warning: %s: 1-thread and all-thread sizes differ\n", c.label.c_str());
    const double acl_s = c.ref ? c.ref->get("acl_compress_s") : NAN;
    const double acl_bytes = c.ref ? c.ref->get("acl_bytes") : NAN;
    total1 += one.seconds;
    totaln += all.seconds;
    cpu1 += one.cpu;
    if (std::isfinite(acl_s)) ref1 += one.seconds, refn += all.seconds, ref_cpu1 += one.cpu, ref_acl += acl_s;
    std::printf("| %s | %u | %u | %zu | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                c.label.c_str(), c.clip.joint_count(), c.clip.frame_count, one.bytes, fmt(acl_bytes, 0).c_str(),
                fmt(double(one.bytes) / acl_bytes, 3).c_str(), fmt(one.stats.max_error * 1000.0, 4).c_str(),
                fmt(one.seconds, 4).c_str(), fmt(one.cpu, 4).c_str(), fmt(all.seconds, 4).c_str(),
                fmt(all.cpu, 4).c_str(), times(one.seconds / all.seconds).c_str(), fmt(acl_s, 4).c_str(),
                times(one.seconds / acl_s).c_str(), times(one.cpu / acl_s).c_str(), times(all.seconds / acl_s).c_str());
    std::fflush(stdout);
  }
  std::printf("\ntotal: 1 thread %.3f s (CPU %.3f s), %u threads %.3f s; over the clips with an ACL figure: "
              "1 thread %.3f s (CPU %.3f s), %u threads %.3f s, ACL %.3f s (1 thread %.2fx, CPU %.2fx, %u threads "
              "%.2fx ACL's time)\n",
              total1, cpu1, cores, totaln, ref1, ref_cpu1, cores, refn, ref_acl, ref1 / ref_acl, ref_cpu1 / ref_acl,
              cores, refn / ref_acl);
  std::printf("load average at the end: %s\n", load_average().c_str());
  return 0;
}
