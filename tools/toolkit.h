// animz command line, the shared toolkit of the commands: opening .animz files, decoding them back into clips
// (for export and for error checks), the error-bound options, writing results to a file or stdout, and text
// tables. Which files are read and written is naming.h.
#pragma once

#include <animz/compression/clip.h>
#include <animz/compression/import.h>
#include <animz/compression/metric.h>
#include <animz/runtime/clip_view.h>

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli.h"
#include "naming.h"

namespace animz::cli {

// The tool is built on the offline side (importers, codec, metric) throughout.
using namespace animz::offline;

// A whole .animz file in memory with its validated view. Held by pointer: the view points into bytes.
struct AnimzFile {
  std::string path;
  std::vector<std::byte> bytes;
  ClipView view;
};

// Reads path header first (read_animz_file: refuses non-regular files, short files and trailing bytes before
// reading more than 64 bytes) and validates it (ClipView::open). Throws Error "path: <what is wrong>".
std::unique_ptr<AnimzFile> open_animz(const std::string& path);

// The skeleton embedded in the file (kFlagSkeleton); the file must have one.
Skeleton embedded_skeleton(const ClipView& view);

// Every frame of the file decoded (block checksums verified) into a Clip with the given skeleton, whose rest
// pose fills the sub-tracks the file leaves at rest, and its scalar tracks at every frame (with their precision).
// joint_error is the default (3 cm shell, 0.1 mm).
// Throws Error naming the file and frame on a decoding failure.
Clip decode_clip(const AnimzFile& file, const Skeleton& skeleton);

// The skeleton of the first clip of SOURCE that has joint_count joints; throws Error naming SOURCE if none.
Skeleton skeleton_from_source(const std::string& source, uint32_t joint_count);

// Whether clip c has the joint and frame counts of the file v.
bool clip_fits(const Clip& c, const ClipView& v);

// Index of the clip of `imported` (from SOURCE `source`) that the file v at path `file` was made from, or -1. The
// candidates are the clips `wanted` selects (clip_selected; all without it); of those that fit (clip_fits), the
// one the file names (format v2), else (older files) the one `animz compress` would have named this file after
// ({name}, {stem}_{clip}, {clip}: glTF clips of one character often share their frame counts), else the first.
// A `wanted` that selects clips none of which fits gives its first, so the mismatch is reported by name.
int pick_clip(const Import& imported, const ClipView& v, const std::vector<std::string>& wanted,
              const std::string& source, const std::string& file);

// --threshold, --shell and --high-accuracy, shared by compress, verify and decompress; both in mm, like every
// length the tools print. A threshold or shell left at 0 keeps what the importer chose (0.1 mm, 30 mm, an ACL
// clip's own vertex_distance).
struct ErrorOptions {
  float threshold_mm = 0.0f;
  float shell_mm = 0.0f;
  std::vector<std::string> high_accuracy;

  std::string metric = "auto";  // --metric auto|mesh|vertex|joint
  std::string mesh_path;         // --mesh FILE
  std::optional<Import> mesh_file;

  void add_to(Parser& p);
  // Overrides clip.joint_error; high-accuracy joints keep their 1 m shell. Throws Error for an unknown joint.
  void apply(Clip& clip) const;
  // Imports --mesh FILE (once, before any clip is compressed). Throws Error naming it when it has no mesh.
  void load_mesh();
  // The mesh the metric measures for a clip of `source`: --mesh FILE's (joints matched by name), else the
  // source's own skinned mesh; none when neither fits. Throws Error naming the mesh file when it cannot fit.
  // Safe to call from several threads once load_mesh has run.
  std::optional<SkinnedMesh> mesh_for(const Clip& clip, const Import& source, const std::string& source_path) const;
  // The metric --metric names (auto: mesh with a mesh, else joint). Throws Error for mesh without one.
  MetricKind kind(bool have_mesh, const std::string& source_path) const;
};

// --additive-base FILE[:CLIP[@TIME]]: the pose every clip is stored relative to (docs/additive.md).
struct AdditiveBase {
  std::string spec;               // as given, for messages
  Skeleton skeleton;
  std::vector<Transform> pose;    // empty without --additive-base
};

// Imports FILE of the spec FILE[:CLIP[@TIME]] (also FILE@TIME; a path that exists is a FILE whatever it holds)
// and samples the pose of CLIP (the file's only clip if not named) at TIME seconds from its first frame (default
// 0). Throws UsageError for a TIME that is not a number, Error naming the spec for an unknown clip, a file of
// several clips with none named or a time outside the clip.
AdditiveBase load_additive_base(const std::string& spec, const ImportOptions& options);

// Prints "animz CMD: message" and the --help hint like Parser does, and returns the usage exit code (2).
int usage_error(const std::string& command, const std::string& message);

// message, prefixed with "path: " unless it already names the path (importer errors do).
std::string naming(const std::string& path, const std::string& message);

// Writes text to path through write_file_atomic, or to stdout for "-". Throws Error naming the path.
void write_output(const std::string& path, const std::string& text);

std::string fixed(double v, int decimals);
// 1234567 -> "1,234,567".
std::string grouped(uint64_t v);

// A text table: left-aligned text columns, right-aligned numeric ones, a dashed rule under the header.
class Table {
 public:
  // A header starting with '<' marks a left-aligned column (the '<' is not printed).
  explicit Table(std::vector<std::string> headers);
  void add(std::vector<std::string> row);
  void rule();  // a dashed line before the next row (e.g. above totals)
  void print(std::ostream& out) const;
  bool empty() const { return rows_.empty(); }

 private:
  std::vector<std::string> headers_;
  std::vector<bool> left_;
  std::vector<std::vector<std::string>> rows_;  // an empty row is a rule
};

}  // namespace animz::cli
