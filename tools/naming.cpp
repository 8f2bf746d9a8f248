#include "naming.h"

#include <fnmatch.h>
#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "cli.h"

namespace animz::cli {

namespace fs = std::filesystem;

bool ends_with_ci(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(), s.end() - std::ptrdiff_t(suffix.size()), [](char a, char b) {
    auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    return lower(a) == lower(b);
  });
}

bool is_clip_file(const std::string& path) {
  for (const char* ext : {".gltf", ".glb", ".bvh", ".sjson"})
    if (ends_with_ci(path, ext)) return true;
  return false;
}

std::string file_stem(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  if (ends_with_ci(name, ".acl.sjson")) return name.substr(0, name.size() - 10);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

std::string sanitize(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_';
    out.push_back(ok ? c : '_');
  }
  if (out.empty() || out[0] == '.') out.insert(out.begin(), '_');
  return out;
}

namespace {

// required: a folder named on the command line must hold a clip file; one a glob matched need not.
void add_folder(const std::string& dir, std::vector<std::string>& out, bool required) {
  std::vector<std::string> found;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw std::runtime_error(dir + ": cannot read the folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw std::runtime_error(dir + ": cannot read the folder: " + ec.message());
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.') {  // hidden: .git, editor backups
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file(ec) && is_clip_file(name)) found.push_back(it->path().string());
  }
  if (found.empty() && required) throw std::runtime_error(dir + ": no clip file (.gltf, .glb, .bvh, .acl.sjson) in the folder");
  std::sort(found.begin(), found.end());
  out.insert(out.end(), found.begin(), found.end());
}

}  // namespace

std::vector<std::string> expand_inputs(const std::vector<std::string>& operands) {
  std::vector<std::string> files;
  for (const std::string& op : operands) {
    std::error_code ec;
    if (fs::is_directory(op, ec)) {
      add_folder(op, files, true);
    } else if (fs::exists(op, ec) || op.find_first_of("*?[") == std::string::npos) {
      files.push_back(op);  // a missing plain path is the importer's "cannot open", named per file
    } else {
      glob_t g{};
      const int rc = ::glob(op.c_str(), 0, nullptr, &g);
      std::vector<std::string> matched;
      if (rc == 0)
        for (size_t i = 0; i < g.gl_pathc; ++i) {
          const std::string p = g.gl_pathv[i];
          if (fs::is_directory(p, ec))
            add_folder(p, matched, false);
          else if (is_clip_file(p))
            matched.push_back(p);
        }
      globfree(&g);
      if (matched.empty()) throw std::runtime_error(op + ": no clip file matches the pattern");
      files.insert(files.end(), matched.begin(), matched.end());
    }
  }
  // Each file once (by its normalized path), in first-seen order.
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (std::string& f : files)
    if (seen.insert(fs::path(f).lexically_normal().string()).second) unique.push_back(std::move(f));
  return unique;
}

bool clip_selected(const std::string& clip, const std::vector<std::string>& patterns) {
  if (patterns.empty()) return true;
  for (const std::string& p : patterns)
    if (p == clip || fnmatch(p.c_str(), clip.c_str(), 0) == 0) return true;
  return false;
}

bool output_is_folder(const std::string& out, const std::string& ext) {
  return out != "-" && !ends_with_ci(out, ext) && out.find('{') == std::string::npos;
}

namespace {

std::string expand_template(const std::string& t, const OutputRequest& r) {
  const std::string stem = file_stem(r.input);
  std::string out;
  for (size_t i = 0; i < t.size(); ++i) {
    if (t[i] != '{') {
      out.push_back(t[i]);
      continue;
    }
    const size_t close = t.find('}', i);
    if (close == std::string::npos) throw std::runtime_error("-o " + t + ": '{' without '}'");
    const std::string field = t.substr(i + 1, close - i - 1);
    if (field == "stem")
      out += sanitize(stem);
    else if (field == "clip")
      out += sanitize(r.clip);
    else if (field == "index")
      out += std::to_string(r.index);
    else if (field == "name")
      out += sanitize(r.clip == stem ? stem : stem + "_" + r.clip);
    else
      throw std::runtime_error("-o " + t + ": unknown field {" + field + "} (known: {stem}, {clip}, {index}, {name})");
    i = close;
  }
  return out;
}

}  // namespace

std::vector<std::string> output_paths(const std::string& out, const std::vector<OutputRequest>& requests,
                                      const std::string& ext) {
  std::vector<std::string> paths;
  if (!output_is_folder(out, ext) && out.find('{') == std::string::npos) {
    if (requests.size() > 1)
      throw UsageError(std::string(out == "-" ? "-o -" : "-o " + out) + " is one file, but " +
                       std::to_string(requests.size()) + " clips are selected: give a folder or a template such as " +
                       "'out/{stem}_{clip}" + ext + "', or choose one with --clip");
    if (!requests.empty()) paths.push_back(out);
    return paths;
  }
  const std::string t = out.find('{') != std::string::npos ? out : (fs::path(out) / ("{name}" + ext)).string();
  std::map<std::string, int> used;
  for (const OutputRequest& r : requests) {
    std::string p = expand_template(t, r);
    if (used[p]++) {
      // Insert _k before the extension (ext, or the last '.' of the file name).
      std::string base = p, tail;
      if (ends_with_ci(p, ext)) {
        base = p.substr(0, p.size() - ext.size());
        tail = p.substr(p.size() - ext.size());
      }
      for (int k = used[p];; ++k) {
        const std::string candidate = base + "_" + std::to_string(k) + tail;
        if (!used.count(candidate)) {
          p = candidate;
          used[p] = 1;
          break;
        }
      }
    }
    paths.push_back(p);
  }
  return paths;
}

}  // namespace animz::cli
