// ACL's raw clip format (.acl.sjson, version 5): simplified JSON (`key = value`, unquoted keys, optional commas,
// // and /* */ comments) holding a clip header, bones with bind poses, and per-bone tracks, in centimetres.
// Binary-exact files store each float as a quoted hexadecimal bit pattern (ACL writes 64-bit doubles).
#include <animz/compression/import.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <unordered_map>

#include "file_io.h"

namespace animz::offline {
namespace {

constexpr double kCentimetre = 0.01;
constexpr uint64_t kMaxSamples = uint64_t(1) << 26;  // frames x bones (2.5 GiB of samples at most)
constexpr uint64_t kMaxUnbackedSamples = uint64_t(1) << 20;  // the same when no track holds data (40 MiB)
constexpr int kMaxDepth = 64;  // nesting of skipped values

// Whole numbers in full (a count of 1000000000000 reads better than 1e+12), others to 10 digits.
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, v == std::floor(v) && std::fabs(v) < 1e15 ? "%.0f" : "%.10g", v);
  return buf;
}

std::string in_quotes(std::string_view s) {
  if (s.size() > 40) return "'" + std::string(s.substr(0, 40)) + "...'";
  return "'" + std::string(s) + "'";
}

// Characters that end a bare number or word.
constexpr auto kDelimiter = [] {
  std::array<bool, 256> d{};
  for (const char c : std::string_view(" \t\r\n,{}[]=:\"/")) d[static_cast<unsigned char>(c)] = true;
  return d;
}();

enum class Tok { End, LBrace, RBrace, LBracket, RBracket, Equals, String, Number, Word };

struct Token {
  Tok kind = Tok::End;
  std::string_view text;  // strings without their quotes (escapes left as written)
  int line = 0;
};

std::string describe(const Token& t) {
  switch (t.kind) {
    case Tok::End: return "the end of the file (truncated?)";
    case Tok::String: return "the string \"" + std::string(t.text.substr(0, 40)) + "\"";
    default: return in_quotes(t.text);
  }
}

class Lexer {
 public:
  Lexer(std::string path, const std::string& text) : path_(std::move(path)), p_(text.data()), end_(p_ + text.size()) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw Error(path_ + ":" + std::to_string(line) + ": " + what);
  }

  Token next() {
    if (has_peek_) {
      has_peek_ = false;
      return peeked_;
    }
    return scan();
  }
  const Token& peek() {
    if (!has_peek_) peeked_ = scan(), has_peek_ = true;
    return peeked_;
  }
  Token expect(Tok kind, const std::string& what) {
    Token t = next();
    if (t.kind != kind) fail(t.line, "expected " + what + ", found " + describe(t));
    return t;
  }

  // Skips one value of any shape, iteratively so that hostile nesting cannot exhaust the stack.
  void skip_value() {
    int depth = 0;
    do {
      const Token t = next();
      switch (t.kind) {
        case Tok::LBrace:
        case Tok::LBracket:
          if (++depth > kMaxDepth) fail(t.line, "values nested more than " + std::to_string(kMaxDepth) + " deep");
          break;
        case Tok::RBrace:
        case Tok::RBracket:
          if (depth == 0) fail(t.line, "unexpected " + describe(t));
          --depth;
          break;
        case Tok::End: fail(t.line, "the file ends inside a value (truncated?)");
        case Tok::Equals:
          if (depth == 0) fail(t.line, "expected a value, found '='");
          break;
        default: break;
      }
    } while (depth > 0);
  }

 private:
  Token scan() {
    for (;;) {
      while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n' || *p_ == ',')) {
        if (*p_ == '\n') ++line_;
        ++p_;
      }
      if (end_ - p_ >= 2 && p_[0] == '/' && p_[1] == '/') {
        while (p_ < end_ && *p_ != '\n') ++p_;
      } else if (end_ - p_ >= 2 && p_[0] == '/' && p_[1] == '*') {
        const int start = line_;
        p_ += 2;
        while (p_ < end_ && !(p_[0] == '*' && end_ - p_ >= 2 && p_[1] == '/')) line_ += *p_++ == '\n';
        if (p_ >= end_) fail(start, "unterminated /* comment");
        p_ += 2;
      } else {
        break;
      }
    }
    Token t;
    t.line = line_;
    if (p_ >= end_) return t;
    const char c = *p_;
    auto single = [&](Tok k) {
      t.kind = k;
      t.text = {p_++, 1};
      return t;
    };
    switch (c) {
      case '{': return single(Tok::LBrace);
      case '}': return single(Tok::RBrace);
      case '[': return single(Tok::LBracket);
      case ']': return single(Tok::RBracket);
      case '=':
      case ':': return single(Tok::Equals);
      case '"': {
        const char* b = ++p_;
        while (p_ < end_ && *p_ != '"' && *p_ != '\n') p_ += (*p_ == '\\' && end_ - p_ >= 2) ? 2 : 1;
        if (p_ >= end_ || *p_ != '"') fail(t.line, "unterminated string");
        t.kind = Tok::String;
        t.text = {b, size_t(p_ - b)};
        ++p_;
        return t;
      }
      default: break;
    }
    const char* b = p_;
    const bool numeric = c == '-' || c == '+' || c == '.' || (c >= '0' && c <= '9');
    const bool word = c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
    if (!numeric && !word) fail(t.line, "unexpected character " + in_quotes(std::string_view(p_, 1)));
    while (p_ < end_ && !kDelimiter[static_cast<unsigned char>(*p_)]) ++p_;
    t.kind = numeric ? Tok::Number : Tok::Word;
    t.text = {b, size_t(p_ - b)};
    return t;
  }

  std::string path_;
  const char* p_;
  const char* end_;
  int line_ = 1;
  Token peeked_;
  bool has_peek_ = false;
};

bool parse_decimal(std::string_view s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b < e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return b < e && r.ec == std::errc() && r.ptr == e;
}

// A binary-exact value: the bit pattern of a double (9 to 16 hex digits, as ACL writes) or a float (up to 8),
// with or without 0x; or a C99 hexadecimal float literal ("0x1.8p+1").
bool parse_hex(std::string_view s, double& v) {
  bool negative = false;
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) negative = s[0] == '-', s.remove_prefix(1);
  if (s.size() >= 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) s.remove_prefix(2);
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  if (s.find_first_of(".pP") != std::string_view::npos) {
    const auto r = std::from_chars(b, e, v, std::chars_format::hex);
    if (r.ec != std::errc() || r.ptr != e) return false;
  } else {
    if (negative || s.size() > 16) return false;
    uint64_t bits = 0;
    const auto r = std::from_chars(b, e, bits, 16);
    if (r.ec != std::errc() || r.ptr != e) return false;
    v = s.size() <= 8 ? double(std::bit_cast<float>(uint32_t(bits))) : std::bit_cast<double>(bits);
    return true;
  }
  if (negative) v = -v;
  return true;
}

struct Bone {
  std::string name, parent;
  int line = 0;
  double vertex_distance = -1.0;  // centimetres; < 0 when absent
  double rotation[4] = {0, 0, 0, 1};
  double translation[3] = {0, 0, 0};
  double scale[3] = {1, 1, 1};
};

struct Track {
  std::string name;
  int line = 0;
  // Floats as stored (translations already in metres), 4 or 3 per sample; empty when the track lacks them.
  std::vector<float> rotations, translations, scales;
  int rotations_line = 0, translations_line = 0, scales_line = 0;
};

class SjsonReader {
 public:
  SjsonReader(const std::string& path, const std::string& text) : path_(path), in_(path, text) {}

  void read() {
    bool have_version = false, have_clip = false, have_bones = false, have_tracks = false;
    for (;;) {
      const Token key = in_.next();
      if (key.kind == Tok::End) break;
      if (key.kind != Tok::Word && key.kind != Tok::String)
        in_.fail(key.line, "expected a key such as 'clip', found " + describe(key));
      in_.expect(Tok::Equals, "'=' after " + in_quotes(key.text));
      if (key.text == "version") {
        const Token v = in_.next();
        double version = 0;
        if (v.kind != Tok::Number || !parse_decimal(v.text, version) || version != std::floor(version) || version < 1)
          in_.fail(v.line, "version must be a whole number, found " + describe(v));
        if (version > 5) in_.fail(v.line, "file format version " + num(version) + " is newer than the supported 5");
        have_version = true;
      } else if (key.text == "clip") {
        read_clip_header();
        have_clip = true;
      } else if (key.text == "bones") {
        if (!have_clip) in_.fail(key.line, "'bones' before the 'clip' header");
        read_bones();
        have_bones = true;
      } else if (key.text == "tracks") {
        if (!have_clip) in_.fail(key.line, "'tracks' before the 'clip' header");
        read_tracks();
        have_tracks = true;
      } else if (key.text == "track_list") {
        in_.fail(key.line, "this is an ACL track list (scalar tracks), not a clip");
      } else {
        if (key.text == "base_tracks") notes_.push_back(path_ + ": the additive base clip ('base_tracks') is ignored");
        in_.skip_value();  // settings and anything newer: not needed to import the motion
      }
    }
    if (!have_version) throw Error(path_ + ": not an ACL clip: no 'version'");
    if (!have_clip) throw Error(path_ + ": not an ACL clip: no 'clip' header");
    if (!have_bones || bones_.empty()) throw Error(path_ + ": the clip has no bones");
    if (!have_tracks) notes_.push_back(path_ + ": no 'tracks': every bone holds its bind pose");
  }

  Import build(const ImportOptions& options) {
    const std::vector<size_t> order = parents_first();
    const size_t n = bones_.size();
    if (num_samples_ * n > kMaxSamples)
      in_.fail(num_samples_line_, "num_samples = " + std::to_string(num_samples_) + " x " + std::to_string(n) +
                                      " bones is more than the limit of " + std::to_string(kMaxSamples) + " samples");
    std::unordered_map<std::string_view, size_t> joint_of;  // bone name -> joint index
    Clip clip;
    clip.name = name_.empty() ? stem() : name_;
    clip.sample_rate = float(sample_rate_);
    clip.frame_count = uint32_t(num_samples_);
    Skeleton& s = clip.skeleton;
    for (size_t j = 0; j < n; ++j) {
      const Bone& b = bones_[order[j]];
      joint_of[b.name] = j;
      s.names.push_back(b.name);
      s.parents.push_back(b.parent.empty() ? -1 : int32_t(joint_of.at(b.parent)));
      Transform rest;
      if (!to_unit(b.rotation, rest.rotation))
        in_.fail(b.line, "bone " + in_quotes(b.name) + " bind_rotation: not a unit quaternion (length " +
                             num(length(b.rotation)) + ")");
      rest.translation = {float(b.translation[0] * kCentimetre), float(b.translation[1] * kCentimetre),
                          float(b.translation[2] * kCentimetre)};
      rest.scale = {float(b.scale[0]), float(b.scale[1]), float(b.scale[2])};
      s.rest.push_back(rest);
    }

    std::vector<const Track*> track_of(n, nullptr);
    for (const Track& t : tracks_) {
      const auto it = joint_of.find(t.name);
      if (it == joint_of.end()) in_.fail(t.line, "track " + in_quotes(t.name) + " names no bone");
      if (track_of[it->second]) in_.fail(t.line, "a second track for bone " + in_quotes(t.name));
      track_of[it->second] = &t;
      check_count(t, t.rotations, 4, t.rotations_line, "rotations");
      check_count(t, t.translations, 3, t.translations_line, "translations");
      check_count(t, t.scales, 3, t.scales_line, "scales");
    }

    // With sample data, check_count has tied num_samples to what the file holds; without any, nothing backs it:
    // a few bytes must not allocate gigabytes of rest poses.
    const bool backed = std::any_of(tracks_.begin(), tracks_.end(), [](const Track& t) {
      return !t.rotations.empty() || !t.translations.empty() || !t.scales.empty();
    });
    if (!backed && num_samples_ * n > kMaxUnbackedSamples)
      in_.fail(num_samples_line_, "num_samples = " + std::to_string(num_samples_) + " x " + std::to_string(n) +
                                      " bones with no sample data in the file is more than the limit of " +
                                      std::to_string(kMaxUnbackedSamples) + " samples");
    clip.samples.resize(num_samples_ * n);
    for (size_t j = 0; j < n; ++j) {
      const Track* t = track_of[j];
      for (uint64_t f = 0; f < num_samples_; ++f) {
        Transform x = s.rest[j];
        if (t && !t->rotations.empty()) {
          const float* q = &t->rotations[f * 4];
          const double d[4] = {q[0], q[1], q[2], q[3]};
          if (!to_unit(d, x.rotation))
            in_.fail(t->rotations_line, "track " + in_quotes(t->name) + " rotations sample " + std::to_string(f) +
                                            ": not a unit quaternion (length " + num(length(d)) + ")");
        }
        if (t && !t->translations.empty()) {
          const float* v = &t->translations[f * 3];
          x.translation = {v[0], v[1], v[2]};
        }
        if (t && !t->scales.empty()) {
          const float* v = &t->scales[f * 3];
          x.scale = {v[0], v[1], v[2]};
        }
        clip.samples[f * n + j] = x;
      }
    }

    clip.joint_error = default_joint_error(s, options.high_accuracy);
    bool missing_distance = false;
    for (size_t j = 0; j < n; ++j) {
      const Bone& b = bones_[order[j]];
      if (clip.joint_error[j].shell_distance == kHighAccuracyShellDistance) continue;
      if (b.vertex_distance < 0) {
        missing_distance = true;
        continue;
      }
      clip.joint_error[j].shell_distance = float(b.vertex_distance * kCentimetre);
    }
    if (missing_distance)
      notes_.push_back(path_ + ": bones without vertex_distance use the default shell distance of 3 cm");

    validate(clip, path_);
    Import out;
    out.clips.push_back(std::move(clip));
    out.notes = std::move(notes_);
    return out;
  }

 private:
  std::string stem() const {
    std::string name = std::filesystem::path(path_).filename().string();
    for (const char* ext : {".sjson", ".acl"})
      if (name.size() > std::strlen(ext) && name.ends_with(ext)) name.resize(name.size() - std::strlen(ext));
    return name;
  }

  std::string string_value(const std::string& what) {
    const Token t = in_.expect(Tok::String, what + " (a quoted string)");
    if (t.text.find('\\') == std::string_view::npos) return std::string(t.text);
    std::string s;
    for (size_t i = 0; i < t.text.size(); ++i) {
      char c = t.text[i];
      if (c == '\\' && i + 1 < t.text.size()) {
        c = t.text[++i];
        c = c == 'n' ? '\n' : c == 't' ? '\t' : c;
      }
      s.push_back(c);
    }
    return s;
  }

  bool try_number(const Token& t, double& v) const {
    const bool ok = t.kind == Tok::Number ? parse_decimal(t.text, v)
                                          : t.kind == Tok::String && binary_exact_ && parse_hex(t.text, v);
    return ok && std::isfinite(v);
  }
  [[noreturn]] void bad_number(const Token& t, const std::string& what) const {
    std::string_view word = t.text;
    if (!word.empty() && (word[0] == '-' || word[0] == '+')) word.remove_prefix(1);
    std::string head(word.substr(0, 3));
    for (char& c : head) c = char(c | 0x20);
    const bool nonfinite = (t.kind == Tok::Word || t.kind == Tok::Number) && (head == "nan" || head == "inf");
    double v = 0.0;
    if (nonfinite || (t.kind == Tok::String && binary_exact_ && parse_hex(t.text, v)))
      in_.fail(t.line, what + ": " + describe(t) + " is not a finite number");
    in_.fail(t.line, what + ": expected a " + std::string(binary_exact_ ? "binary-exact " : "") + "number, found " +
                         describe(t));
  }
  double number(const std::string& what) {
    const Token t = in_.next();
    double v = 0.0;
    if (!try_number(t, v)) bad_number(t, what);
    return v;
  }

  bool boolean(const std::string& what) {
    const Token t = in_.next();
    if (t.kind == Tok::Word && (t.text == "true" || t.text == "false")) return t.text == "true";
    in_.fail(t.line, what + ": expected true or false, found " + describe(t));
  }

  template <size_t N>
  void fixed_array(double (&out)[N], const std::string& what) {
    in_.expect(Tok::LBracket, what + ": '['");
    for (size_t i = 0; i < N; ++i) {
      if (in_.peek().kind == Tok::RBracket)
        in_.fail(in_.peek().line, what + ": " + std::to_string(i) + " values, expected " + std::to_string(N));
      out[i] = number(what);
    }
    const Token t = in_.next();
    if (t.kind != Tok::RBracket) in_.fail(t.line, what + ": more than " + std::to_string(N) + " values");
  }

  void read_clip_header() {
    in_.expect(Tok::LBrace, "'{' to open the clip header");
    bool have_samples = false, have_rate = false;
    for (;;) {
      const Token key = in_.next();
      if (key.kind == Tok::RBrace) break;
      if (key.kind != Tok::Word && key.kind != Tok::String)
        in_.fail(key.line, "clip: expected a key or '}', found " + describe(key));
      in_.expect(Tok::Equals, "'=' after " + in_quotes(key.text));
      if (key.text == "name") {
        name_ = string_value("clip name");
      } else if (key.text == "num_samples") {
        const double v = number("clip num_samples");
        num_samples_line_ = key.line;
        if (v != std::floor(v) || v < 0) in_.fail(key.line, "num_samples = " + num(v) + " is not a whole number");
        if (v == 0) in_.fail(key.line, "num_samples = 0: the clip has no samples");
        if (v > double(UINT32_MAX)) in_.fail(key.line, "num_samples = " + num(v) + " is more than 2^32 - 1");
        num_samples_ = uint64_t(v);
        have_samples = true;
      } else if (key.text == "sample_rate") {
        sample_rate_ = number("clip sample_rate");
        if (const std::string why = sample_rate_problem(sample_rate_); !why.empty())
          in_.fail(key.line, "sample_rate = " + num(sample_rate_) + ": " + why);
        have_rate = true;
      } else if (key.text == "is_binary_exact") {
        binary_exact_ = boolean("is_binary_exact");
      } else if (key.text == "additive_format") {
        const std::string format = string_value("additive_format");
        if (format != "none")
          notes_.push_back(path_ + ": the clip is additive ('" + format + "'); it is imported without its base");
      } else {
        in_.skip_value();
      }
    }
    if (!have_samples) in_.fail(in_.peek().line, "the clip header has no num_samples");
    if (!have_rate) in_.fail(in_.peek().line, "the clip header has no sample_rate");
  }

  void read_bones() {
    in_.expect(Tok::LBracket, "'[' to open the bones");
    for (;;) {
      Token t = in_.next();
      if (t.kind == Tok::RBracket) break;
      if (t.kind != Tok::LBrace) in_.fail(t.line, "bones: expected '{' or ']', found " + describe(t));
      Bone b;
      b.line = t.line;
      bool have_name = false, have_parent = false;
      for (;;) {
        const Token key = in_.next();
        if (key.kind == Tok::RBrace) break;
        if (key.kind != Tok::Word && key.kind != Tok::String)
          in_.fail(key.line, "bone: expected a key or '}', found " + describe(key));
        in_.expect(Tok::Equals, "'=' after " + in_quotes(key.text));
        const std::string what =
            "bone " + (have_name ? in_quotes(b.name) + " " : std::string()) + std::string(key.text);
        if (key.text == "name") {
          b.name = string_value(what);
          have_name = true;
        } else if (key.text == "parent") {
          b.parent = string_value(what);
          have_parent = true;
        } else if (key.text == "vertex_distance") {
          b.vertex_distance = number(what);
          if (!(b.vertex_distance > 0.0))
            in_.fail(key.line, what + " = " + num(b.vertex_distance) + " is not positive");
        } else if (key.text == "bind_rotation") {
          fixed_array(b.rotation, what);
        } else if (key.text == "bind_translation") {
          fixed_array(b.translation, what);
        } else if (key.text == "bind_scale") {
          fixed_array(b.scale, what);
        } else {
          in_.skip_value();
        }
      }
      if (!have_name) in_.fail(b.line, "a bone without a name");
      if (!have_parent) in_.fail(b.line, "bone " + in_quotes(b.name) + " has no parent (use parent = \"\" for a root)");
      bones_.push_back(std::move(b));
    }
  }

  // Reads [[a, b, c] ...] into out, converting by factor. No reservation up front: the header's count is not
  // to be trusted before the data bears it out.
  void sample_array(std::vector<float>& out, size_t width, double factor, const std::string& what) {
    in_.expect(Tok::LBracket, what + ": '['");
    for (uint64_t sample = 0;; ++sample) {
      const Token t = in_.next();
      if (t.kind == Tok::RBracket) break;
      if (t.kind != Tok::LBracket)
        in_.fail(t.line, what + ": expected '[' to open sample " + std::to_string(sample) + ", found " + describe(t));
      if (sample >= num_samples_)
        in_.fail(t.line, what + ": more samples than num_samples = " + std::to_string(num_samples_));
      for (size_t i = 0; i < width; ++i) {
        const Token v = in_.next();
        double x;
        if (!try_number(v, x)) {
          const std::string where = what + " sample " + std::to_string(sample);
          if (v.kind == Tok::RBracket)
            in_.fail(v.line, where + ": " + std::to_string(i) + " values, expected " + std::to_string(width));
          bad_number(v, where);
        }
        out.push_back(float(x * factor));
      }
      const Token close = in_.next();
      if (close.kind != Tok::RBracket)
        in_.fail(close.line,
                 what + " sample " + std::to_string(sample) + ": more than " + std::to_string(width) + " values");
    }
  }

  void read_tracks() {
    in_.expect(Tok::LBracket, "'[' to open the tracks");
    for (;;) {
      const Token t = in_.next();
      if (t.kind == Tok::RBracket) break;
      if (t.kind != Tok::LBrace) in_.fail(t.line, "tracks: expected '{' or ']', found " + describe(t));
      Track track;
      track.line = t.line;
      bool have_name = false;
      for (;;) {
        const Token key = in_.next();
        if (key.kind == Tok::RBrace) break;
        if (key.kind != Tok::Word && key.kind != Tok::String)
          in_.fail(key.line, "track: expected a key or '}', found " + describe(key));
        in_.expect(Tok::Equals, "'=' after " + in_quotes(key.text));
        const std::string what =
            "track " + (have_name ? in_quotes(track.name) + " " : std::string()) + std::string(key.text);
        if (key.text == "name") {
          track.name = string_value(what);
          have_name = true;
        } else if (key.text == "rotations") {
          track.rotations_line = key.line;
          sample_array(track.rotations, 4, 1.0, what);
        } else if (key.text == "translations") {
          track.translations_line = key.line;
          sample_array(track.translations, 3, kCentimetre, what);
        } else if (key.text == "scales") {
          track.scales_line = key.line;
          sample_array(track.scales, 3, 1.0, what);
        } else {
          in_.skip_value();
        }
      }
      if (!have_name) in_.fail(track.line, "a track without a name");
      tracks_.push_back(std::move(track));
    }
  }

  void check_count(const Track& t, const std::vector<float>& v, size_t width, int line, const char* what) const {
    if (line == 0 || v.size() == num_samples_ * width) return;
    in_.fail(line, "track " + in_quotes(t.name) + " " + what + ": " + std::to_string(v.size() / width) +
                       " samples, the clip's num_samples is " + std::to_string(num_samples_));
  }

  static double length(const double* q) { return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]); }
  // Normalises what is a unit quaternion up to the file's decimal precision; anything further off is an error.
  static bool to_unit(const double* q, Quat& out) {
    const double len = length(q);
    if (!(std::fabs(len - 1.0) <= 1e-2)) return false;
    out = {float(q[0] / len), float(q[1] / len), float(q[2] / len), float(q[3] / len)};
    return true;
  }

  // Bone indices in an order with parents first (file order when it already is), rejecting cycles.
  std::vector<size_t> parents_first() {
    const size_t n = bones_.size();
    std::unordered_map<std::string_view, size_t> index;
    for (size_t i = 0; i < n; ++i)
      if (!index.emplace(bones_[i].name, i).second)
        in_.fail(bones_[i].line, "bone name " + in_quotes(bones_[i].name) + " is used twice");
    std::vector<int64_t> parent(n, -1);
    for (size_t i = 0; i < n; ++i) {
      const Bone& b = bones_[i];
      if (b.parent.empty()) continue;
      const auto it = index.find(b.parent);
      if (it == index.end())
        in_.fail(b.line, "bone " + in_quotes(b.name) + ": parent " + in_quotes(b.parent) + " is not a bone");
      parent[i] = int64_t(it->second);
    }
    enum : uint8_t { kNew, kOnPath, kDone };
    std::vector<uint8_t> state(n, kNew);
    std::vector<size_t> order, chain;
    order.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      chain.clear();
      for (int64_t k = int64_t(i); k >= 0 && state[size_t(k)] != kDone; k = parent[size_t(k)]) {
        if (state[size_t(k)] == kOnPath) {
          std::string cycle = in_quotes(bones_[size_t(k)].name);
          for (auto c = std::find(chain.begin(), chain.end(), size_t(k)) + 1; c != chain.end(); ++c)
            cycle += " -> " + in_quotes(bones_[*c].name);
          cycle += " -> " + in_quotes(bones_[size_t(k)].name);
          in_.fail(bones_[size_t(k)].line, "cyclic parents: " + cycle);
        }
        state[size_t(k)] = kOnPath;
        chain.push_back(size_t(k));
      }
      for (auto c = chain.rbegin(); c != chain.rend(); ++c) {
        state[*c] = kDone;
        order.push_back(*c);
      }
    }
    for (size_t i = 0; i < n; ++i)
      if (order[i] != i) {
        notes_.push_back(path_ + ": bones reordered so that parents come before their children");
        break;
      }
    return order;
  }

  std::string path_;
  Lexer in_;
  std::vector<std::string> notes_;
  std::string name_;
  uint64_t num_samples_ = 0;
  int num_samples_line_ = 0;
  double sample_rate_ = 0.0;
  bool binary_exact_ = false;
  std::vector<Bone> bones_;
  std::vector<Track> tracks_;
};


}  // namespace

Import import_acl_sjson(const std::string& path, const ImportOptions& options) {
  const std::string text = read_text_file(path);
  SjsonReader reader(path, text);
  reader.read();
  return reader.build(options);
}

}  // namespace animz::offline
