// animz-view: the lossy pose source: an .animz clip decoded by the runtime (ClipView + ClipSampler), either read
// from a file or compressed in-process from the raw clip.
#pragma once

#include "pose_source.h"

#include <animz/compression/compress.h>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace animz::view {

using namespace animz::offline;

// Decodes `bytes` (a whole .animz file) for `clip`, the raw clip it was made from. Throws animz::offline::Error when the
// file does not open or does not fit the clip (joint or frame count).
std::unique_ptr<PoseSource> decode_source(std::vector<std::byte> bytes, const Clip& clip, std::string label);

// Reads path and decodes it for clip.
std::unique_ptr<PoseSource> open_compressed(const std::string& path, const Clip& clip);

// Compresses clip with every joint's threshold set to threshold (metres), keeping its shell distances; with the
// mesh metric on mesh when given (the file's own skinned mesh, in the clip's joint indices; not owned).
std::vector<std::byte> compress_bytes(const Clip& clip, float threshold, const SkinnedMesh* mesh,
                                      CompressStats* stats = nullptr);
// The same for an additive clip (make_additive) with its error bounded over base (CompressSettings::additive_base).
std::vector<std::byte> compress_additive_bytes(const Clip& additive, std::span<const Transform> base, float threshold,
                                               const SkinnedMesh* mesh, CompressStats* stats = nullptr);
// "animz 0.1 mm": how the panel names a clip compressed in-process.
std::string compressed_label(float threshold);

// Plays the clip in `bytes` through animz::streaming: a Streamer (an I/O thread, a decode worker) and one Player
// with a ring of 4 blocks, reading path with pread when it is given, else the bytes in memory. sample(t) moves the
// player to t (update for small steps, seek for jumps); a block not resident yet is a miss and the player's held
// pose is drawn, unless wait_for_blocks (headless: deterministic frames), which polls until the player is
// ready. Throws animz::offline::Error when the streamer refuses the clip.
std::unique_ptr<PoseSource> stream_source(std::vector<std::byte> bytes, const std::string& path, const Clip& clip,
                                          std::string label, bool wait_for_blocks);

// Index of the clip an .animz file was compressed from: among the clips with its joint and frame counts (and
// skeleton hash, when any clip matches it), the one its decoded frames are closest to; -1 if none fits. Throws
// animz::offline::Error on a bad file. Cost: a few decoded frames per candidate.
int find_matching_clip(const std::vector<std::byte>& bytes, const std::vector<Clip>& clips);

}  // namespace animz::view
