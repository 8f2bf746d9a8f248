// BVH motion capture: HIERARCHY (ROOT/JOINT/End Site, OFFSET, CHANNELS) then MOTION (Frames:, Frame Time:, one
// line of channel values per frame). Euler angles are degrees composed in the order CHANNELS lists them.
#include <animz/compression/import.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <unordered_set>

#include "file_io.h"
#include "quat_math.h"

namespace animz::offline {
namespace {

using qmath::DQuat;
using qmath::DVec3;

// Guards the sample allocation of clips whose frame count the file size does not bound (no channels at all).
constexpr uint64_t kMaxSamples = uint64_t(1) << 26;

enum Channel : uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

struct BvhJoint {
  std::string name;
  int32_t parent = -1;
  DVec3 offset;
  std::vector<Channel> channels;
};

struct EndSite {
  int32_t parent;
  DVec3 offset;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string in_quotes(std::string_view s) {
  if (s.size() > 40) return "'" + std::string(s.substr(0, 40)) + "...'";
  return "'" + std::string(s) + "'";
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Whole numbers in full (a count of 1000000000000 reads better than 1e+12), others to `digits` digits.
std::string num(double v, int digits = 10) {
  char buf[64];
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

class Parser {
 public:
  Parser(std::string path, const std::string& text) : path_(std::move(path)), p_(text.data()), end_(p_ + text.size()) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw Error(path_ + ":" + std::to_string(line) + ": " + what);
  }

  // Next whitespace-separated token; empty at the end of the file.
  std::string_view token() {
    skip_space();
    tok_line_ = line_;
    const char* b = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    return {b, size_t(p_ - b)};
  }
  std::string_view peek() {
    const char* p = p_;
    const int line = line_;
    const std::string_view t = token();
    p_ = p;
    line_ = line;
    return t;
  }
  void expect(std::string_view want, const char* context) {
    const std::string_view t = token();
    if (t != want)
      fail(tok_line_, "expected '" + std::string(want) + "' " + context + ", found " +
                          (t.empty() ? std::string("the end of the file") : in_quotes(t)));
  }
  // The rest of the current line up to an opening brace, so names may contain spaces.
  std::string_view name_on_line() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
    const char* b = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r' && *p_ != '{') ++p_;
    const char* e = p_;
    while (e > b && is_space(e[-1])) --e;
    return {b, size_t(e - b)};
  }
  double number(const char* what) {
    const std::string_view t = token();
    double v = 0.0;
    if (!parse_number(t, v))
      fail(tok_line_, std::string("expected ") + what + ", found " +
                          (t.empty() ? std::string("the end of the file") : in_quotes(t)));
    return v;
  }
  static bool parse_number(std::string_view t, double& v) {
    const char* b = t.data();
    const char* e = b + t.size();
    if (b < e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e && b < e && std::isfinite(v);
  }

  int tok_line() const { return tok_line_; }
  int line() const { return line_; }
  const char* pos() const { return p_; }
  const char* end() const { return end_; }

 private:
  void skip_space() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
  }

  std::string path_;
  const char* p_;
  const char* end_;
  int line_ = 1;
  int tok_line_ = 1;
};

bool channel_from(std::string_view t, Channel& c) {
  static constexpr std::array<std::string_view, 6> kNames = {"xposition", "yposition", "zposition",
                                                             "xrotation", "yrotation", "zrotation"};
  if (t.size() != 9) return false;
  for (size_t i = 0; i < kNames.size(); ++i) {
    bool same = true;
    for (size_t k = 0; k < 9 && same; ++k) same = char(std::tolower(static_cast<unsigned char>(t[k]))) == kNames[i][k];
    if (same) {
      c = Channel(i);
      return true;
    }
  }
  return false;
}

struct Hierarchy {
  std::vector<BvhJoint> joints;
  std::vector<EndSite> end_sites;
  size_t channel_count = 0;
};

Hierarchy parse_hierarchy(Parser& in) {
  Hierarchy h;
  in.expect("HIERARCHY", "at the start of a BVH file");
  // Explicit stack of open braces (-1 for an End Site) so hostile nesting cannot overflow the call stack.
  std::vector<int32_t> open;
  std::unordered_set<std::string> names;
  for (;;) {
    const std::string_view t = in.token();
    const int line = in.tok_line();
    if (t.empty())
      in.fail(line, open.empty() ? "no MOTION section" : "the file ends inside the hierarchy (truncated?)");
    if (open.empty() && t == "MOTION") {
      if (h.joints.empty()) in.fail(line, "MOTION before any ROOT joint");
      return h;
    }
    if (t == "ROOT" || t == "JOINT") {
      if ((t == "ROOT") != open.empty())
        in.fail(line, t == "ROOT" ? "ROOT inside another joint (use JOINT)" : "JOINT outside any ROOT");
      if (!open.empty() && open.back() < 0) in.fail(line, "JOINT inside an End Site");
      BvhJoint j;
      j.name = std::string(in.name_on_line());
      if (j.name.empty()) in.fail(line, std::string(t) + " without a name");
      if (!names.insert(j.name).second) in.fail(line, "joint name " + in_quotes(j.name) + " is used twice");
      j.parent = open.empty() ? -1 : open.back();
      in.expect("{", ("after " + std::string(t) + " " + in_quotes(j.name)).c_str());
      const std::string context = "in joint " + in_quotes(j.name);
      in.expect("OFFSET", context.c_str());
      j.offset.x = in.number("an OFFSET x value");
      j.offset.y = in.number("an OFFSET y value");
      j.offset.z = in.number("an OFFSET z value");
      in.expect("CHANNELS", context.c_str());
      const double n = in.number("a channel count");
      const int count_line = in.tok_line();
      if (n < 0 || n > 6 || n != std::floor(n))
        in.fail(count_line, "CHANNELS count " + num(n) + " for " + in_quotes(j.name) + " is not 0 to 6");
      for (int k = 0; k < int(n); ++k) {
        const std::string_view ct = in.token();
        Channel c;
        if (!channel_from(ct, c))
          in.fail(in.tok_line(), "joint " + in_quotes(j.name) + ": CHANNELS " + std::to_string(int(n)) + " lists " +
                                     std::to_string(k) + " channel names, then " +
                                     (ct.empty() ? std::string("the end of the file") : in_quotes(ct)));
        if (std::find(j.channels.begin(), j.channels.end(), c) != j.channels.end())
          in.fail(in.tok_line(), "joint " + in_quotes(j.name) + ": channel " + in_quotes(ct) + " is listed twice");
        j.channels.push_back(c);
      }
      Channel extra;
      if (channel_from(in.peek(), extra))
        in.fail(in.line(), "joint " + in_quotes(j.name) + ": CHANNELS " + std::to_string(int(n)) +
                               " is followed by more channel names than it counts");
      h.channel_count += j.channels.size();
      open.push_back(int32_t(h.joints.size()));
      h.joints.push_back(std::move(j));
    } else if (t == "End") {
      if (open.empty() || open.back() < 0) in.fail(line, "End Site outside a joint");
      in.expect("Site", "after 'End'");
      in.expect("{", "after End Site");
      in.expect("OFFSET", "in End Site");
      EndSite e{open.back(), {}};
      e.offset.x = in.number("an OFFSET x value");
      e.offset.y = in.number("an OFFSET y value");
      e.offset.z = in.number("an OFFSET z value");
      h.end_sites.push_back(e);
      open.push_back(-1);
    } else if (t == "}") {
      if (open.empty()) in.fail(line, "'}' without a matching '{'");
      open.pop_back();
    } else {
      in.fail(line, "unexpected " + in_quotes(t) + (open.empty() ? " (expected ROOT or MOTION)" : ""));
    }
  }
}

DQuat axis_rotation(Channel c, double degrees) {
  const double half = degrees * (3.14159265358979323846 / 360.0);
  const double s = std::sin(half);
  DQuat q{0, 0, 0, std::cos(half)};
  (c == kXrot ? q.x : c == kYrot ? q.y : q.z) = s;
  return q;
}

// Object-space positions of joints and End Sites in the rest pose (identity rotations: offsets add up).
double rest_extent(const Hierarchy& h) {
  std::vector<DVec3> pos(h.joints.size());
  DVec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  auto grow = [&](const DVec3& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  };
  for (size_t j = 0; j < h.joints.size(); ++j) {
    const BvhJoint& b = h.joints[j];
    const DVec3 base = b.parent < 0 ? DVec3{} : pos[size_t(b.parent)];
    pos[j] = {base.x + b.offset.x, base.y + b.offset.y, base.z + b.offset.z};
    grow(pos[j]);
  }
  for (const EndSite& e : h.end_sites) {
    const DVec3& base = pos[size_t(e.parent)];
    grow({base.x + e.offset.x, base.y + e.offset.y, base.z + e.offset.z});
  }
  return std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
}

struct UnitGuess {
  double metres;
  const char* name;
};

// The unit whose character height is closest (in ratio) to a 1.7 m human.
UnitGuess guess_unit(double extent) {
  static constexpr UnitGuess kUnits[] = {{0.001, "1 mm"},
                                         {0.01, "1 cm"},
                                         {0.0254, "1 inch"},
                                         {0.056444, "5.6444 cm (CMU's BVH conversion)"},
                                         {1.0, "1 m"}};
  UnitGuess best = kUnits[1];
  double best_score = 1e300;
  for (const UnitGuess& u : kUnits) {
    const double score = std::fabs(std::log(extent * u.metres / 1.7));
    if (score < best_score) best_score = score, best = u;
  }
  return best;
}


}  // namespace

Import import_bvh(const std::string& path, const ImportOptions& options) {
  const std::string text = read_text_file(path);
  Parser in(path, text);
  const Hierarchy h = parse_hierarchy(in);

  in.expect("Frames:", "after MOTION");
  const double frames_value = in.number("a frame count after 'Frames:'");
  const int frames_line = in.tok_line();
  in.expect("Frame", "after the frame count");
  in.expect("Time:", "after 'Frame'");
  const double frame_time = in.number("a frame time in seconds after 'Frame Time:'");
  const int time_line = in.tok_line();

  if (frames_value != std::floor(frames_value) || frames_value < 0)
    in.fail(frames_line, "Frames: " + num(frames_value) + " is not a whole number of frames");
  if (frames_value == 0) in.fail(frames_line, "Frames: 0: the motion has no frames");
  // Every value takes at least two bytes (a digit and a separator): bound the count before allocating.
  const uint64_t remaining = uint64_t(in.end() - in.pos());
  const double needed = frames_value * double(h.channel_count) * 2.0 - 1.0;
  if (needed > double(remaining))
    in.fail(frames_line, "Frames: " + num(frames_value) + " with " + std::to_string(h.channel_count) +
                             " channels needs at least " + num(needed) + " bytes of motion data, the file has " +
                             std::to_string(remaining) + " left (truncated or a wrong count)");
  if (frames_value * double(h.joints.size()) > double(kMaxSamples))
    in.fail(frames_line, "Frames: " + num(frames_value) + " x " + std::to_string(h.joints.size()) +
                             " joints is more than the limit of " + std::to_string(kMaxSamples) + " samples");
  const uint64_t frame_count = uint64_t(frames_value);
  if (!(frame_time > 0.0)) in.fail(time_line, "Frame Time: " + num(frame_time) + " s is not a positive frame time");
  if (const std::string why = sample_rate_problem(1.0 / frame_time); !why.empty())
    in.fail(time_line, "Frame Time: " + num(frame_time) + " s: " + why);
  if (const std::string why = duration_problem((frames_value - 1.0) * frame_time); !why.empty())
    in.fail(time_line, "Frames: " + num(frames_value) + " at Frame Time: " + num(frame_time) + " s: " + why);

  Import out;
  double unit = options.bvh_unit;
  if (unit < 0.0 || !std::isfinite(unit))
    throw Error(path + ": ImportOptions::bvh_unit " + num(unit) + " is not a unit");
  if (unit > 0.0) {
    out.notes.push_back(path + ": BVH unit: 1 unit = " + num(unit, 7) + " m (from the options)");
  } else {
    const double extent = rest_extent(h);
    if (!(extent > 0.0)) throw Error(path + ": the rest pose has no extent: cannot guess the unit (set bvh_unit)");
    const UnitGuess g = guess_unit(extent);
    unit = g.metres;
    out.notes.push_back(path + ": BVH unit: guessed 1 unit = " + g.name + " from the rest pose's size of " +
                        fixed(extent, 2) + " units (" + fixed(extent * unit, 2) +
                        " m, assuming a human-sized character); set ImportOptions::bvh_unit to override");
  }

  Clip clip;
  clip.name = std::filesystem::path(path).stem().string();
  const size_t n = h.joints.size();
  for (const BvhJoint& j : h.joints) {
    clip.skeleton.names.push_back(j.name);
    clip.skeleton.parents.push_back(j.parent);
    Transform rest;
    rest.translation = {float(j.offset.x * unit), float(j.offset.y * unit), float(j.offset.z * unit)};
    clip.skeleton.rest.push_back(rest);
  }
  // The rate is stored rounded to whole hertz when the file's frame time is a rounded 1/N (0.0083333 -> 120).
  double rate = 1.0 / frame_time;
  if (rate >= 1.0 && std::fabs(rate - std::round(rate)) <= 1e-3) rate = std::round(rate);
  clip.sample_rate = float(rate);
  clip.frame_count = uint32_t(frame_count);
  clip.samples.resize(frame_count * n);
  clip.joint_error = default_joint_error(clip.skeleton, options.high_accuracy);

  // Motion lines: exactly channel_count finite values each.
  const char* p = in.pos();
  const char* end = in.end();
  int line = in.line();
  // The rest of the Frame Time line must be empty.
  while (p < end && *p != '\n') {
    if (!is_space(*p)) in.fail(line, "unexpected text after the frame time");
    ++p;
  }
  std::vector<double> values(h.channel_count);
  uint64_t frame = 0;
  while (frame < frame_count) {
    if (p >= end)
      in.fail(line, "the file ends after " + std::to_string(frame) + " of " + std::to_string(frame_count) +
                        " frames (truncated?)");
    ++p;  // the newline ending the previous line
    ++line;
    size_t count = 0;
    for (;;) {
      while (p < end && *p != '\n' && is_space(*p)) ++p;
      if (p >= end || *p == '\n') break;
      const char* b = p;
      while (p < end && !is_space(*p)) ++p;
      double v;
      if (!Parser::parse_number({b, size_t(p - b)}, v))
        in.fail(line, "frame " + std::to_string(frame) + ", value " + std::to_string(count + 1) + ": " +
                          in_quotes({b, size_t(p - b)}) + " is not a finite number");
      if (count == values.size())
        in.fail(line, "frame " + std::to_string(frame) + " has more than the " + std::to_string(values.size()) +
                          " values the channels call for");
      values[count++] = v;
    }
    if (count == 0 && h.channel_count != 0) continue;  // blank line
    if (count != values.size())
      in.fail(line, "frame " + std::to_string(frame) + " has " + std::to_string(count) +
                        " values, the channels call for " + std::to_string(values.size()) + " (truncated line?)");
    size_t k = 0;
    for (size_t j = 0; j < n; ++j) {
      const BvhJoint& b = h.joints[j];
      DVec3 t = b.offset;
      DQuat q;
      for (Channel c : b.channels) {
        const double v = values[k++];
        switch (c) {
          case kXpos: t.x += v; break;
          case kYpos: t.y += v; break;
          case kZpos: t.z += v; break;
          default: q = qmath::mul(q, axis_rotation(c, v)); break;
        }
      }
      q = qmath::normalize(q);
      Transform& s = clip.samples[frame * n + j];
      s.rotation = {float(q.x), float(q.y), float(q.z), float(q.w)};
      s.translation = {float(t.x * unit), float(t.y * unit), float(t.z * unit)};
    }
    ++frame;
  }
  // Some exporters write more frame lines than they count (Boxing_Toes.bvh: one more); the count wins.
  uint64_t extra = 0;
  while (p < end) {
    ++p;
    bool blank = true;
    for (; p < end && *p != '\n'; ++p) blank = blank && is_space(*p);
    extra += blank ? 0 : 1;
  }
  if (extra > 0)
    out.notes.push_back(path + ": " + std::to_string(extra) + " line(s) after the " + std::to_string(frame_count) +
                        " frames 'Frames:' counts are ignored");

  validate(clip, path);
  out.clips.push_back(std::move(clip));
  return out;
}

}  // namespace animz::offline
