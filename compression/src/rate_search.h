// The per-block bit-rate search (internal).
#pragma once

#include "codec.h"
#include "metric_eval.h"
#include "quat_math.h"

namespace animz::offline::codec {

// What a block's search needs from the clip, built once and shared by every block.
struct SearchContext {
  const Clip* clip = nullptr;
  const Plan* plan = nullptr;
  const Metric* metric = nullptr;
  const Hierarchy* hierarchy = nullptr;
  std::vector<size_t> point_first;              // per joint: its first search point in a frame's list, then the count
  std::vector<Transform> base_local;            // per joint: rest or constant values, as decoded
  std::vector<int32_t> track_of;                // per sub-track: its animated track index, or -1
  std::vector<double> threshold;                // per joint, metres, with the search's safety margin
  std::vector<DTransform> additive_base;        // per joint: the pose an additive clip is measured over, or empty
  SearchOrder order = SearchOrder::RootToLeaf;
  bool compensate = true;  // quantise tracks against their decoded parents (rate_search.cpp)
};

// Per-block state: the samples of every animated track, and the chosen rates and encodings.
struct BlockResult {
  std::vector<BlockSamples> samples;
  std::vector<EncodedTrack> tracks;
};

// Prepares the samples of block b and chooses the lowest rates that keep every joint within its threshold at
// every frame of the block. `floor` (empty, or one rate per track) sets minimum rates, for repairs.
BlockResult search_block(const SearchContext& ctx, uint32_t b, const std::vector<uint8_t>& floor);

}  // namespace animz::offline::codec
