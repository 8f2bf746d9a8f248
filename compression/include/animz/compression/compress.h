// animz compression: turns a Clip into an .animz file (format: runtime/format.h, docs/FORMAT.md).
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/mesh.h>
#include <animz/compression/metric.h>
#include <animz/runtime/clip_view.h>
#include <animz/runtime/format.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace animz::offline {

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
  // Frames per block, 1 to format::kMaxBlockFrames (32), or 0: 16 (format::kBlockFrames), and for a clip of up
  // to 64 frames whichever length with fewer blocks makes the smaller file (each is compressed: up to 3x the
  // time of such a short clip). Longer blocks store fewer block headers but wider block ranges (docs/codec.md).
  uint32_t block_frames = 0;
  uint32_t threads = 0;        // 0 = every core; the output is the same bytes whatever the count
  // Runs the compressor's loops on this pool instead (threads is then ignored): a batch shares one pool, so no
  // thread is started per clip. Not owned; must outlive the call.
  TaskPool* pool = nullptr;
  // The error metric (metric.h). Auto: the mesh metric when mesh is set, else ACL's virtual vertices (Joint).
  MetricKind metric = MetricKind::Auto;
  // A skinned mesh of the clip's skeleton (joint indices and inverse_bind per clip joint), not owned; it must
  // outlive the call. The metric then bounds the displacement of its vertices.
  const SkinnedMesh* mesh = nullptr;
  // The metric already built for this clip, Metric(clip.skeleton, clip.joint_error, metric, mesh), so that a batch
  // of clips of one skeleton and mesh builds it once (sorting the mesh's points is most of the cost). Not owned;
  // must outlive the call. Null: compress builds it. Its kind and thresholds are checked against the clip's.
  const Metric* prebuilt_metric = nullptr;
  // An additive clip (Clip::additive, e.g. from make_additive) is measured over this base pose, one local
  // transform per joint (the clip's skeleton), applied as AdditiveJob applies it at weight 1: the error bound
  // then holds for the base with the additive applied, in object space (and on the mesh). Empty: an additive
  // clip is measured as it is, as a pose of its own. Not owned; must outlive the call.
  std::span<const Transform> additive_base;
};

struct CompressStats {
  double seconds = 0.0;
  uint32_t default_tracks = 0, constant_tracks = 0, animated_tracks = 0;
  uint32_t repair_rounds = 0;  // verification passes that had to raise a rate (midpoints, cross-block blends)
  double max_error = 0.0;      // metres, over every frame and midpoint, as the runtime decodes the file
  uint32_t max_error_joint = 0;
  MetricKind metric = MetricKind::Joint;  // the metric max_error was measured with
  // ACL's joint metric (MetricKind::Joint, the clip's joint_error shells) over the same frames and midpoints,
  // whatever metric held the bound (equal to max_error when that was Joint), and its joint.
  double joint_metric_error = 0.0;  // metres
  uint32_t joint_metric_joint = 0;
  size_t metric_points = 0, search_points = 0;  // the metric's points (all joints), and those the search measures
  // With a mesh: the largest skinned displacement of a vertex (linear blend skinning), over every frame and
  // midpoint as the runtime decodes the file, and that vertex.
  double mesh_max_error = 0.0;  // metres
  uint32_t mesh_worst_vertex = 0;
  uint32_t mesh_worst_joint = 0;  // that vertex's most weighted joint
};

// Compression's cost per frame grows with the sum over joints of their depth (joints from it to its root, itself
// included): each joint's subtree is measured whenever one of its tracks is tried. A skeleton past this sum is
// refused at once (Error) rather than run for hours. Real rigs are far below it (300 joints of depth 40 at most
// make 12,000); a 65,535-joint fan makes 131,069 and compresses; chains longer than 2,828 joints are refused.
// Below it a frame costs at most ~1.6 s of one core (docs/codec.md), and memory stays O(joints x frames).
inline constexpr uint64_t kMaxDepthSum = 4'000'000;

// Compresses the clip so that every joint's error (error.h) stays at or below its threshold at every frame
// and halfway between frames, as the runtime decodes and interpolates it. That holds with the default
// RotationFormat::DropLargest; with DropW a joint turned close to 180 degrees (W near 0) can exceed it, since
// float32 cannot rebuild W there, and CompressStats::max_error reports by how much. Validates the clip first. Throws
// Error on invalid input (and a mesh that does not fit the skeleton). Cost: roughly O(frames x joints x depth x
// points per joint), in parallel over 16-frame blocks; memory O(joints x (frames + 16 x threads) + mesh points).
std::vector<std::byte> compress(const Clip& clip, const CompressSettings& settings = {}, CompressStats* stats = nullptr);

// What a file's metric record (version 2 record 5, docs/FORMAT.md) says: the metric compress held the bound on
// and, when the file embeds its skeleton, its largest error as verified on the decoded file. compress writes it
// for the vertex and mesh metrics; a file without one was made with the joint metric (or before the record).
struct MetricRecord {
  MetricKind kind = MetricKind::Joint;
  bool has_figures = false;
  // Vertex or joint metric: the largest error (metres) and its joint. Mesh: the largest skinned displacement of
  // a mesh vertex (metres), that vertex and its most weighted joint.
  float max_error = 0.0f;
  uint32_t vertex = 0;
  uint32_t joint = 0;
};

// Reads the metric record of an opened file: nullopt when it has none (version 1, the joint metric) or an
// unknown metric code. Bytes after the known fields are ignored (room for a later writer). Safe for any view
// ClipView::open accepted; cost O(records).
std::optional<MetricRecord> read_metric_record(const ClipView& view);

}  // namespace animz::offline
