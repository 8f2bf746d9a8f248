// animz info: what is inside an .animz file: the header, where the bytes go, which bit rates the blocks
// chose, and how each joint's sub-tracks are stored. Reading every block also checks every block checksum.
#include <animz/runtime/block_decoder.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include "cli.h"
#include "export.h"

namespace animz::cli {

namespace {

std::string percent(double part, double whole) { return whole > 0 ? fixed(100.0 * part / whole, 1) + "%" : "-"; }

std::string flag_names(uint32_t flags) {
  std::string s;
  auto add = [&](uint32_t bit, const char* name) {
    if (flags & bit) s += (s.empty() ? "" : ", ") + std::string(name);
  };
  add(format::kFlagDropLargest, "drop-largest");
  add(format::kFlagPageAligned, "page-aligned");
  add(format::kFlagSkeleton, "skeleton");
  return s.empty() ? "none" : s;
}

const char* kSubTrackNames[3] = {"rotation", "translation", "scale"};

}  // namespace

int cmd_info(std::span<const std::string> args) {
  Parser p("info", "FILE",
           "Prints what an .animz file holds: joints, frames, rate, flags and rotation format; the bytes of each\n"
           "section; a histogram of the bit rates chosen over every block and animated sub-track (0 bits: constant\n"
           "within the block, 32: raw float); and per joint how its rotation (R), translation (T) and scale (S)\n"
           "are stored: at the rest pose (default), one value for the clip (constant), or animated with the mean\n"
           "bits per component per frame. Every block is read, so a damaged block is reported (exit 1).");
  std::vector<std::string> files;
  p.positional("FILE", "the .animz file", &files, 1);
  if (auto code = p.parse(args)) return *code;
  if (files.size() != 1) return usage_error("info", "expected one FILE, got " + std::to_string(files.size()));

  const std::unique_ptr<AnimzFile> file = open_animz(files[0]);
  const ClipView& v = file->view;
  const std::string& path = file->path;

  Decoder decoder;
  if (const Status s = decoder.init(v); s != Status::Ok) throw Error(path + ": " + describe(s));
  const std::span<const AnimatedTrack> tracks = decoder.tracks();

  // Rates of every block, and per animated sub-track the frame-weighted sum of bits.
  uint64_t histogram[format::kRateCount] = {};
  std::vector<double> track_bits(tracks.size(), 0.0);
  std::vector<uint8_t> rates(tracks.size());
  uint64_t block_bytes = 0;
  for (uint32_t b = 0; b < v.block_count(); ++b) {
    if (const Status s = decoder.block_rates(b, v.block_bytes(b), rates); s != Status::Ok)
      throw Error(path + ": block " + std::to_string(b) + ": " + describe(s));
    block_bytes += v.block_range(b).size;
    for (size_t t = 0; t < tracks.size(); ++t) {
      const uint8_t r = rates[t] < format::kRateCount ? rates[t] : uint8_t(format::kRateFloat);
      ++histogram[r];
      track_bits[t] += double(format::kBitRates[r]) * v.block_frames(b);
    }
  }

  const uint32_t sub_tracks = v.joint_count() * 3;
  const uint32_t defaults = sub_tracks - v.animated_count() - v.constant_count();
  const uint16_t version = uint16_t(uint16_t(file->bytes[4]) | uint16_t(uint16_t(file->bytes[5]) << 8));
  std::printf("%s\n", path.c_str());
  std::printf("  format version   %u\n", unsigned(version));
  std::printf("  joints           %u%s\n", v.joint_count(),
              v.has_skeleton() ? " (skeleton embedded)" : " (no skeleton)");
  std::printf("  frames           %u at %g Hz, %.3f s, %u blocks of up to %u frames\n", v.frame_count(),
              double(v.sample_rate()), double(v.duration()), v.block_count(), format::kBlockFrames);
  std::printf("  flags            %s\n", flag_names(v.flags()).c_str());
  std::printf("  rotation format  %s\n", (v.flags() & format::kFlagDropLargest)
                                             ? "drop the largest component (2 bits per block say which)"
                                             : "drop W (rebuilt from x, y, z)");
  std::printf("  sub-tracks       %u: %u default (rest pose), %u constant, %u animated\n", sub_tracks, defaults,
              v.constant_count(), v.animated_count());
  std::printf("  skeleton hash    %016" PRIx64 "\n", v.skeleton_hash());
  const double raw = double(v.frame_count()) * v.joint_count() * 40.0;
  std::printf("  size             %" PRIu64 " bytes; raw %.0f bytes (frames x joints x 40), ratio %.2f\n",
              v.file_size(), raw, raw / double(v.file_size()));

  const ClipView::SectionSizes sz = v.section_sizes();
  const uint64_t listed = uint64_t(sz.header) + sz.kinds + sz.constants + sz.clip_ranges + sz.block_index + sz.skeleton;
  Table sections({"<section", "bytes", "share"});
  const double total = double(v.file_size());
  auto section = [&](const char* name, uint64_t bytes) {
    sections.add({name, std::to_string(bytes), percent(double(bytes), total)});
  };
  section("header", sz.header);
  section("track kinds", sz.kinds);
  section("constants", sz.constants);
  section("clip ranges", sz.clip_ranges);
  section("block index", sz.block_index);
  section("skeleton", sz.skeleton);
  // Whatever the sections and blocks do not account for is alignment padding.
  if (v.metadata_size() > listed) section("metadata padding", v.metadata_size() - listed);
  section("blocks", block_bytes);
  if (v.file_size() > v.metadata_size() + block_bytes)
    section("block padding", v.file_size() - v.metadata_size() - block_bytes);
  sections.rule();
  section("total", v.file_size());
  std::printf("\n");
  sections.print(std::cout);

  uint64_t rate_total = 0;
  for (uint64_t c : histogram) rate_total += c;
  std::printf("\nbit rates per component, over %u blocks x %zu animated sub-tracks:\n", v.block_count(), tracks.size());
  if (rate_total == 0) {
    std::printf("  (no animated sub-track)\n");
  } else {
    uint64_t peak = 0;
    for (uint64_t c : histogram) peak = std::max(peak, c);
    constexpr int kBar = 40;
    for (uint32_t r = 0; r < format::kRateCount; ++r) {
      const int len = int((histogram[r] * kBar + peak - 1) / peak);  // any use shows at least one mark
      const char* what = r == format::kRateConstant ? "  (constant in block)"
                         : r == format::kRateFloat  ? "  (float)"
                                                    : "";
      char head[64];
      std::snprintf(head, sizeof head, "  %2u bits %8" PRIu64 " %6s  ", unsigned(format::kBitRates[r]), histogram[r],
                    percent(double(histogram[r]), double(rate_total)).c_str());
      std::string line = head + std::string(size_t(len), '#') + what;
      while (line.back() == ' ') line.pop_back();
      std::printf("%s\n", line.c_str());
    }
  }

  // Mean bits per joint sub-track: the animated ones are in file order; map each to its joint.
  std::vector<double> mean(size_t(v.joint_count()) * 3, -1.0);
  for (size_t t = 0; t < tracks.size(); ++t)
    mean[size_t(tracks[t].joint) * 3 + tracks[t].sub_track] = track_bits[t] / double(v.frame_count());
  Table joints({"joint", "<name", "<parent", "<R", "<T", "<S"});
  for (uint32_t j = 0; j < v.joint_count(); ++j) {
    std::vector<std::string> row{
        std::to_string(j), v.has_skeleton() ? std::string(v.joint_name(j)) : "-",
        v.has_skeleton() ? (v.parent(j) < 0 ? "-" : std::string(v.joint_name(uint32_t(v.parent(j))))) : "-"};
    for (uint32_t s = 0; s < 3; ++s) {
      switch (v.kind(j, s)) {
        case format::kDefault:
          row.push_back("default");
          break;
        case format::kConstant:
          row.push_back("constant");
          break;
        default:
          row.push_back("animated " + fixed(mean[size_t(j) * 3 + s], 1) + " bits");
          break;
      }
    }
    joints.add(std::move(row));
  }
  std::printf("\njoints (R, T, S: how the %s, %s and %s are stored; bits per component per frame):\n",
              kSubTrackNames[0], kSubTrackNames[1], kSubTrackNames[2]);
  joints.print(std::cout);
  return kExitOk;
}

}  // namespace animz::cli
