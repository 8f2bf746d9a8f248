// animz compression: turns a Clip into an .animz file (format: runtime/format.h, docs/FORMAT.md).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/file_io.h>  // read_file, write_file_atomic (they lived here first)

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace animz {

class TaskPool;

enum class RotationFormat : uint8_t {
  DropLargest,  // the default: the largest component is dropped (2 bits per block say which) and rebuilt
  DropW,        // W is dropped and rebuilt; loses precision for joints turned close to 180 degrees
};

// Order of the bit-rate search's first pass over the joints.
enum class SearchOrder : uint8_t { RootToLeaf, LeafToRoot };

struct CompressSettings {
  RotationFormat rotation_format = RotationFormat::DropLargest;
  SearchOrder order = SearchOrder::RootToLeaf;
  bool page_aligned = false;   // every block on a 4 KiB page, for memory mapping and streaming
  bool embed_skeleton = true;  // joint names, parents and rest pose, so the file plays and inspects alone
  uint32_t threads = 0;        // 0 = every core; the output is the same bytes whatever the count
  // Runs the compressor's loops on this pool instead (threads is then ignored): a batch shares one pool, so no
  // thread is started per clip. Not owned; must outlive the call.
  TaskPool* pool = nullptr;
};

struct CompressStats {
  double seconds = 0.0;
  uint32_t default_tracks = 0, constant_tracks = 0, animated_tracks = 0;
  uint32_t repair_rounds = 0;  // verification passes that had to raise a rate (midpoints, cross-block blends)
  double max_error = 0.0;      // metres, over every frame and midpoint, as the runtime decodes the file
};

// Compresses the clip so that every joint's error (error.h) stays at or below its threshold at every frame
// and halfway between frames, as the runtime decodes and interpolates it. That holds with the default
// RotationFormat::DropLargest; with DropW a joint turned close to 180 degrees (W near 0) can exceed it, since
// float32 cannot rebuild W there, and CompressStats::max_error reports by how much. Validates the clip first. Throws
// Error on invalid input. Cost: roughly O(frames x joints x depth), in parallel over 16-frame blocks.
std::vector<std::byte> compress(const Clip& clip, const CompressSettings& settings = {}, CompressStats* stats = nullptr);

}  // namespace animz
