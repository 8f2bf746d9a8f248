// animz info: what is inside an .animz file: the header, where the bytes go, which bit rates the blocks
// chose, and how each joint's sub-tracks are stored. Reading every block also checks every block checksum.
#include <animz/compression/compress.h>
#include <animz/runtime/block_decoder.h>
#include <animz/runtime/inspect.h>
#include <animz/runtime/scalar_tracks.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "cli.h"
#include "toolkit.h"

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
  add(format::kFlagAdditive, "additive");
  return s.empty() ? "none" : s;
}

const char* kSubTrackNames[3] = {"rotation", "translation", "scale"};

// What info reports about one file: gathered once, printed as text or JSON.
struct Info {
  uint16_t version = 0;
  uint64_t histogram[format::kRateCount] = {};
  std::vector<uint64_t> block_bytes;     // per block
  std::vector<double> block_bits;        // per block: mean bits per animated component per frame
  std::vector<double> mean;              // per joint x sub-track: mean bits per component per frame, -1 if not animated
  uint64_t blocks_total = 0;
  size_t animated = 0;
};

Info gather(const AnimzFile& file) {
  const ClipView& v = file.view;
  const std::string& path = file.path;
  Decoder decoder;
  if (const Status s = decoder.init(v); s != Status::Ok) throw Error(path + ": " + describe(s));
  std::vector<inspect::AnimatedTrack> tracks(v.animated_count());
  if (const Status s = inspect::animated_tracks(v, tracks); s != Status::Ok) throw Error(path + ": " + describe(s));
  Info info;
  info.animated = tracks.size();
  // Rates of every block, and per animated sub-track the frame-weighted sum of bits.
  std::vector<double> track_bits(tracks.size(), 0.0);
  std::vector<uint8_t> rates(tracks.size());
  for (uint32_t b = 0; b < v.block_count(); ++b) {
    if (const Status s = inspect::block_rates(decoder, b, v.block_bytes(b), rates); s != Status::Ok)
      throw Error(path + ": block " + std::to_string(b) + ": " + describe(s));
    info.block_bytes.push_back(v.block_range(b).size);
    info.blocks_total += v.block_range(b).size;
    double sum = 0.0;
    for (size_t t = 0; t < tracks.size(); ++t) {
      const uint8_t r = rates[t] < format::kRateCount ? rates[t] : uint8_t(format::kRateFloat);
      ++info.histogram[r];
      track_bits[t] += double(format::kBitRates[r]) * v.block_frames(b);
      sum += double(format::kBitRates[r]);
    }
    info.block_bits.push_back(tracks.empty() ? 0.0 : sum / double(tracks.size()));
  }
  info.mean.assign(size_t(v.joint_count()) * 3, -1.0);
  for (size_t t = 0; t < tracks.size(); ++t)
    info.mean[size_t(tracks[t].joint) * 3 + tracks[t].sub_track] = track_bits[t] / double(v.frame_count());
  info.version = v.version();
  return info;
}

const char* kind_name(uint8_t kind) {
  return kind == format::kDefault ? "default" : kind == format::kConstant ? "constant" : "animated";
}

// The metric record (FORMAT.md record 5): absent means the joint metric (or a writer before the record).
std::string joint_label(const ClipView& v, uint32_t joint) {
  if (joint >= v.joint_count()) return "joint " + std::to_string(joint) + " (not in the clip)";
  return v.has_skeleton() ? "joint '" + std::string(v.joint_name(joint)) + "'" : "joint " + std::to_string(joint);
}

std::string metric_text(const ClipView& v) {
  const std::optional<MetricRecord> m = read_metric_record(v);
  if (!m) return "joint (no metric record: ACL's virtual vertices, the default without a mesh)";
  std::string s = metric_name(m->kind);
  if (!m->has_figures) return s + " (figures not recorded: no skeleton)";
  if (m->kind == MetricKind::Mesh)
    return s + ": largest vertex displacement " + fixed(double(m->max_error) * 1000.0, 4) + " mm at vertex " +
           std::to_string(m->vertex) + " (" + joint_label(v, m->joint) + ")";
  return s + ": largest error " + fixed(double(m->max_error) * 1000.0, 4) + " mm at " + joint_label(v, m->joint);
}

nlohmann::ordered_json metric_json(const ClipView& v) {
  const std::optional<MetricRecord> m = read_metric_record(v);
  nlohmann::ordered_json j{{"kind", m ? metric_name(m->kind) : "joint"}, {"recorded", m.has_value()}};
  if (m && m->has_figures) {
    j[m->kind == MetricKind::Mesh ? "mesh_max_mm" : "max_error_mm"] = double(m->max_error) * 1000.0;
    if (m->kind == MetricKind::Mesh) j["vertex"] = m->vertex;
    j["joint"] = m->joint;
    if (v.has_skeleton() && m->joint < v.joint_count()) j["joint_name"] = std::string(v.joint_name(m->joint));
  }
  return j;
}

nlohmann::ordered_json to_json(const AnimzFile& file, const Info& info) {
  const ClipView& v = file.view;
  nlohmann::ordered_json j;
  j["path"] = file.path;
  j["format_version"] = info.version;
  j["clip_name"] = std::string(v.clip_name());
  j["source"] = std::string(v.source_name());
  j["start_time_s"] = v.start_time();
  j["additive"] = v.additive();
  j["joints"] = v.joint_count();
  j["skeleton_embedded"] = v.has_skeleton();
  j["frames"] = v.frame_count();
  j["sample_rate_hz"] = v.sample_rate();
  j["duration_s"] = v.duration();
  j["blocks"] = v.block_count();
  j["block_frames"] = v.block_frames();
  std::vector<std::string> flags;
  if (v.flags() & format::kFlagDropLargest) flags.push_back("drop-largest");
  if (v.flags() & format::kFlagPageAligned) flags.push_back("page-aligned");
  if (v.flags() & format::kFlagSkeleton) flags.push_back("skeleton");
  if (v.flags() & format::kFlagAdditive) flags.push_back("additive");
  j["flags"] = flags;
  j["rotation_format"] = (v.flags() & format::kFlagDropLargest) ? "drop-largest" : "drop-w";
  const uint32_t sub_tracks = v.joint_count() * 3;
  j["sub_tracks"] = {{"default", sub_tracks - v.animated_count() - v.constant_count()},
                     {"constant", v.constant_count()},
                     {"animated", v.animated_count()}};
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016" PRIx64, v.skeleton_hash());
  j["skeleton_hash"] = hash;
  j["metric"] = metric_json(v);
  j["bytes"] = v.file_size();
  const uint64_t raw = uint64_t(v.frame_count()) * v.joint_count() * 40u;
  j["raw_bytes"] = raw;
  j["ratio"] = double(raw) / double(v.file_size());
  const inspect::SectionSizes sz = inspect::section_sizes(v);
  j["sections"] = {{"header", sz.header},           {"records", sz.records},    {"track_kinds", sz.kinds},
                   {"constants", sz.constants},     {"clip_ranges", sz.clip_ranges},
                   {"block_index", sz.block_index}, {"skeleton", sz.skeleton},
                   {"metadata", v.metadata_size()}, {"blocks", info.blocks_total}};
  nlohmann::ordered_json rates = nlohmann::ordered_json::array();
  for (uint32_t r = 0; r < format::kRateCount; ++r)
    rates.push_back({{"bits", format::kBitRates[r]}, {"count", info.histogram[r]}});
  j["bit_rates"] = std::move(rates);
  j["block_bytes"] = info.block_bytes;
  j["block_mean_bits"] = info.block_bits;
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (uint32_t n = 0; n < v.joint_count(); ++n) {
    nlohmann::ordered_json e;
    e["index"] = n;
    e["name"] = v.has_skeleton() ? nlohmann::ordered_json(std::string(v.joint_name(n))) : nlohmann::ordered_json();
    e["parent"] = v.has_skeleton() ? v.parent(n) : -2;
    for (uint32_t s = 0; s < 3; ++s) {
      nlohmann::ordered_json st{{"kind", kind_name(v.kind(n, s))}};
      if (v.kind(n, s) == format::kAnimated) st["mean_bits"] = info.mean[size_t(n) * 3 + s];
      e[kSubTrackNames[s]] = std::move(st);
    }
    joints.push_back(std::move(e));
  }
  j["joint_tracks"] = std::move(joints);
  ScalarTracks scalars;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  if (scalars.init(v) == Status::Ok)
    for (uint32_t i = 0; i < scalars.track_count(); ++i) {
      const ScalarTrackInfo& t = scalars.track(i);
      list.push_back({{"name", std::string(t.name)}, {"components", t.components}, {"kind", kind_name(t.kind)},
                      {"precision", t.precision}});
    }
  j["scalar_tracks"] = std::move(list);
  return j;
}

void print_text(const AnimzFile& file, const Info& info);

void print_text(const AnimzFile& file, const Info& info) {
  const ClipView& v = file.view;
  const std::string& path = file.path;
  const uint32_t sub_tracks = v.joint_count() * 3;
  const uint32_t defaults = sub_tracks - v.animated_count() - v.constant_count();
  std::printf("%s\n", path.c_str());
  std::printf("  format version   %u\n", unsigned(info.version));
  if (!v.clip_name().empty()) std::printf("  clip name        %.*s\n", int(v.clip_name().size()), v.clip_name().data());
  if (!v.source_name().empty())
    std::printf("  source           %.*s\n", int(v.source_name().size()), v.source_name().data());
  if (v.start_time() != 0.0) std::printf("  start time       %.6g s\n", v.start_time());
  std::printf("  joints           %u%s\n", v.joint_count(),
              v.has_skeleton() ? " (skeleton embedded)" : " (no skeleton)");
  std::printf("  frames           %u at %g Hz, %.3f s, %u blocks of up to %u frames\n", v.frame_count(),
              double(v.sample_rate()), double(v.duration()), v.block_count(), v.block_frames());
  std::printf("  flags            %s\n", flag_names(v.flags()).c_str());
  std::printf("  rotation format  %s\n", (v.flags() & format::kFlagDropLargest)
                                             ? "drop the largest component (2 bits per block say which)"
                                             : "drop W (rebuilt from x, y, z)");
  std::printf("  sub-tracks       %u: %u default (%s), %u constant, %u animated\n", sub_tracks, defaults,
              v.additive() ? "identity" : "rest pose",
              v.constant_count(), v.animated_count());
  std::printf("  skeleton hash    %016" PRIx64 "\n", v.skeleton_hash());
  std::printf("  metric           %s\n", metric_text(v).c_str());
  const double raw = double(v.frame_count()) * v.joint_count() * 40.0;
  std::printf("  size             %" PRIu64 " bytes; raw %.0f bytes (frames x joints x 40), ratio %.2f\n",
              v.file_size(), raw, raw / double(v.file_size()));

  const inspect::SectionSizes sz = inspect::section_sizes(v);
  const uint64_t listed = uint64_t(sz.header) + sz.records + sz.kinds + sz.constants + sz.clip_ranges + sz.block_index + sz.skeleton;
  Table sections({"<section", "bytes", "share"});
  const double total = double(v.file_size());
  auto section = [&](const char* name, uint64_t bytes) {
    sections.add({name, std::to_string(bytes), percent(double(bytes), total)});
  };
  section("header", sz.header);
  if (v.version() >= 2) section("records", sz.records);
  section("track kinds", sz.kinds);
  section("constants", sz.constants);
  section("clip ranges", sz.clip_ranges);
  section("block index", sz.block_index);
  section("skeleton", sz.skeleton);
  // Whatever the sections and blocks do not account for is alignment padding.
  if (v.metadata_size() > listed) section("metadata padding", v.metadata_size() - listed);
  section("blocks", info.blocks_total);
  if (v.file_size() > v.metadata_size() + info.blocks_total)
    section("block padding", v.file_size() - v.metadata_size() - info.blocks_total);
  sections.rule();
  section("total", v.file_size());
  std::printf("\n");
  sections.print(std::cout);

  uint64_t rate_total = 0;
  for (uint64_t c : info.histogram) rate_total += c;
  std::printf("\nbit rates per component, over %u blocks x %zu animated sub-tracks:\n", v.block_count(), info.animated);
  if (rate_total == 0) {
    std::printf("  (no animated sub-track)\n");
  } else {
    uint64_t peak = 0;
    for (uint64_t c : info.histogram) peak = std::max(peak, c);
    constexpr int kBar = 40;
    for (uint32_t r = 0; r < format::kRateCount; ++r) {
      const int len = int((info.histogram[r] * kBar + peak - 1) / peak);  // any use shows at least one mark
      const char* what = r == format::kRateConstant ? "  (constant in block)"
                         : r == format::kRateFloat  ? "  (float)"
                                                    : "";
      char head[64];
      std::snprintf(head, sizeof head, "  %2u bits %8" PRIu64 " %6s  ", unsigned(format::kBitRates[r]), info.histogram[r],
                    percent(double(info.histogram[r]), double(rate_total)).c_str());
      std::string line = head + std::string(size_t(len), '#') + what;
      while (line.back() == ' ') line.pop_back();
      std::printf("%s\n", line.c_str());
    }
  }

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
          row.push_back("animated " + fixed(info.mean[size_t(j) * 3 + s], 1) + " bits");
          break;
      }
    }
    joints.add(std::move(row));
  }
  std::printf("\njoints (R, T, S: how the %s, %s and %s are stored; bits per component per frame):\n",
              kSubTrackNames[0], kSubTrackNames[1], kSubTrackNames[2]);
  joints.print(std::cout);
  ScalarTracks scalars;
  if (const Status st = scalars.init(v); st != Status::Ok) {
    std::printf("\nscalar tracks: %s\n", describe(st));
  } else if (scalars.track_count() > 0) {
    Table t({"track", "<name", "components", "<kind", "precision"});
    for (uint32_t i = 0; i < scalars.track_count(); ++i) {
      const ScalarTrackInfo& s = scalars.track(i);
      t.add({std::to_string(i), std::string(s.name), std::to_string(s.components), kind_name(s.kind),
             fixed(s.precision, 6)});
    }
    std::printf("\nscalar tracks (%u; default is 0 in every component; precision in the track's own units):\n",
                scalars.track_count());
    t.print(std::cout);
  }
}

}  // namespace

int cmd_info(std::span<const std::string> args) {
  Parser p("info", "FILE... [--json OUT]",
           "Prints what each .animz FILE holds: joints, frames, rate, flags and rotation format; the bytes of each\n"
           "section; a histogram of the bit rates chosen over every block and animated sub-track (0 bits: constant\n"
           "within the block, 32: raw float); and per joint how its rotation (R), translation (T) and scale (S)\n"
           "are stored: at the rest pose (default), one value for the clip (constant), or animated with the mean\n"
           "bits per component per frame. --json writes the same as one JSON document (fields: docs/cli.md).\n"
           "Every block is read, so a damaged block is reported; exits 1 if any FILE is bad (the others are\n"
           "still reported).");
  std::vector<std::string> files;
  std::string json;
  p.positional("FILE", "the .animz files", &files, 1);
  p.text("--json", "OUT", "write JSON to OUT ('-': stdout, instead of the text)", &json);
  if (auto code = p.parse(args)) return *code;

  int failures = 0;
  nlohmann::ordered_json doc;
  doc["animz_version"] = version();
  doc["command"] = "info";
  doc["files"] = nlohmann::ordered_json::array();
  for (size_t i = 0; i < files.size(); ++i) {
    try {
      const std::unique_ptr<AnimzFile> file = open_animz(files[i]);
      const Info info = gather(*file);
      if (json != "-") {
        if (i > 0) std::printf("\n");
        print_text(*file, info);
      }
      if (!json.empty()) doc["files"].push_back(to_json(*file, info));
    } catch (const std::exception& e) {
      std::fflush(stdout);
      std::cerr << "animz info: " << e.what() << "\n";
      if (!json.empty()) doc["files"].push_back({{"path", files[i]}, {"error", e.what()}});
      ++failures;
    }
  }
  std::fflush(stdout);
  if (!json.empty()) write_output(json, doc.dump(2) + "\n");
  return failures ? kExitFailure : kExitOk;
}

}  // namespace animz::cli
