// animz command line: which files a command reads and which files it writes, as plain functions the tests call
// (tests/cli_args_test.cpp) and docs/cli.md describes.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace animz::cli {

// The extensions compress reads, lower case; ".acl.sjson" files also end in ".sjson".
bool is_clip_file(const std::string& path);

// IN operands of compress turned into files, in order, each once: a file is taken as it is (whatever its
// extension: the importer says if it is wrong); a folder is searched recursively for clip files (is_clip_file),
// sorted by path, hidden entries skipped; an operand with *, ? or [ that is not an existing path is a glob
// (glob(3), sorted). Throws std::runtime_error "IN: ..." for an operand that names nothing, or a folder or glob
// with no clip file. Cost: one directory walk per folder.
std::vector<std::string> expand_inputs(const std::vector<std::string>& operands);

// Whether a clip name matches one of the --clip patterns: an exact name, or a glob (fnmatch: *, ?, [...]).
// No pattern matches every clip.
bool clip_selected(const std::string& clip, const std::vector<std::string>& patterns);

// Where the clips of compress (and decompress) go. OUT is
//   "-"                      standard output; one clip only
//   ends in EXT (".animz")   that one file; one clip only (several are a usage error, never a silent folder)
//   contains '{'             a template: {stem} the input's file name without its extension (".acl.sjson" is
//                            one), {clip} the clip's name, {index} the clip's index in its file (0-based),
//                            {name} "{stem}_{clip}", or {stem} alone when the clip is named like its file
//                            (BVH and sjson clips are); each field made safe as a file name (sanitize)
//   anything else            a folder: OUT/{name}EXT
// The rule never depends on how many clips a file holds. Two clips that would get one name (a.bvh and
// other/a.bvh) get "_2", "_3", ... before the extension, in input order.
struct OutputRequest {
  std::string input;  // the source file's path
  std::string clip;   // the clip's name
  uint32_t index = 0; // the clip's index in its file
};
// One output path per request, in order. ext: ".animz" for compress. Throws UsageError (cli.h) for a file OUT
// with several requests, and std::runtime_error for a template with an unknown field or an unclosed '{'.
std::vector<std::string> output_paths(const std::string& out, const std::vector<OutputRequest>& requests,
                                      const std::string& ext);

// Whether output_paths(out, ...) writes into a folder OUT that may need creating.
bool output_is_folder(const std::string& out, const std::string& ext);

// File name without folder and extension; ".acl.sjson" counts as one extension.
std::string file_stem(const std::string& path);
// Only letters, digits, '.', '-' and '_' (others become '_'), never empty or hidden: safe as a file name.
std::string sanitize(const std::string& name);
bool ends_with_ci(const std::string& s, const std::string& suffix);

}  // namespace animz::cli
