// animz import: reads clips with the project's importers and prints what came out, so a user can check a file
// before compressing it (joints, frames, rate, size, and what the importer guessed or skipped).
#include <animz/compression/import.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <span>
#include <string>
#include <vector>

#include "cli.h"
#include "naming.h"

namespace animz::cli {

using namespace animz::offline;

namespace {

struct Row {
  std::string file, clip, joints, frames, rate, duration, raw;
};

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void print_table(const std::vector<Row>& rows) {
  const Row head{"file", "clip", "joints", "frames", "rate (Hz)", "duration (s)", "raw bytes"};
  size_t w[7] = {};
  auto widen = [&](const Row& r) {
    const std::string* f[7] = {&r.file, &r.clip, &r.joints, &r.frames, &r.rate, &r.duration, &r.raw};
    for (int i = 0; i < 7; ++i) w[i] = std::max(w[i], f[i]->size());
  };
  widen(head);
  for (const Row& r : rows) widen(r);
  auto print = [&](const Row& r) {
    const std::string* f[7] = {&r.file, &r.clip, &r.joints, &r.frames, &r.rate, &r.duration, &r.raw};
    for (int i = 0; i < 7; ++i) {
      const std::string pad(w[i] - f[i]->size(), ' ');
      // Text columns left-aligned, numbers right-aligned.
      std::cout << (i < 2 ? *f[i] + pad : pad + *f[i]) << (i < 6 ? "  " : "\n");
    }
  };
  print(head);
  print(Row{std::string(w[0], '-'), std::string(w[1], '-'), std::string(w[2], '-'), std::string(w[3], '-'),
            std::string(w[4], '-'), std::string(w[5], '-'), std::string(w[6], '-')});
  for (const Row& r : rows) print(r);
}

}  // namespace

int cmd_import(std::span<const std::string> args) {
  Parser p("import", "FILE... [--sample-rate HZ] [--bvh-unit M] [--high-accuracy NAMES]",
           "Imports every clip of each FILE (.gltf, .glb, .bvh, .acl.sjson; folders and globs as for compress)\n"
           "and prints a table: joints, frames, sample rate, duration and raw size (frames x joints x 40 bytes,\n"
           "ACL's convention), then the notes each importer left (units it guessed, channels it skipped). Exits 1\n"
           "if any file fails to import.");
  std::vector<std::string> files;
  ImportOptions options;
  p.positional("FILE", "clip files to import (one or more)", &files, 1);
  p.number("--sample-rate", "HZ", "a rate in Hz", "resample glTF clips at HZ (default: the clip's own rate)",
           &options.sample_rate, Positive);
  p.number("--bvh-unit", "M", "a length in metres", "metres per BVH unit (default: guessed from the height)",
           &options.bvh_unit, Positive);
  p.list("--high-accuracy", "NAMES", "comma-separated joints held to a 1 m shell (props, cameras)",
         &options.high_accuracy);
  if (auto code = p.parse(args)) return *code;
  files = expand_inputs(files);

  std::vector<Row> rows;
  std::vector<std::string> notes;
  int failures = 0;
  uint64_t total_raw = 0;
  for (const std::string& path : files) {
    const std::string name = std::filesystem::path(path).filename().string();
    try {
      const Import imported = import_file(path, options);
      if (imported.clips.empty()) notes.push_back(name + ": no animation in the file");
      for (const Clip& clip : imported.clips) {
        rows.push_back({name, clip.name.empty() ? "(unnamed)" : clip.name, std::to_string(clip.joint_count()),
                        std::to_string(clip.frame_count), fixed(clip.sample_rate, 2), fixed(clip.duration(), 3),
                        std::to_string(clip.raw_bytes())});
        total_raw += clip.raw_bytes();
      }
      // Importers usually start a note with the file's path already; don't say it twice.
      for (const std::string& note : imported.notes)
        notes.push_back(note.starts_with(path) ? note : name + ": " + note);
    } catch (const std::exception& e) {
      // Keep going: one bad file should not hide what the others contain.
      std::cerr << "animz import: " << e.what() << "\n";
      ++failures;
    }
  }
  if (!rows.empty()) {
    print_table(rows);
    std::cout << rows.size() << " clip(s), " << total_raw << " raw bytes in all\n";
  }
  if (!notes.empty()) {
    std::cout << "\nnotes:\n";
    for (const std::string& n : notes) std::cout << "  " << n << "\n";
  }
  return failures ? kExitFailure : kExitOk;
}

}  // namespace animz::cli
