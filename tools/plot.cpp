// animz-plot: the pictures of docs/cli.md, drawn from animz's own JSON output (stb_image_write for the PNG,
// stb_easy_font for the labels), so that each picture says which commands made it:
//
//   animz-plot sizes OUT.png LABEL:MM=compress.json...   ratio against --threshold, one line per LABEL (the clip
//                                                        of that name in each JSON, e.g. "Walk:0.1=t0.1.json")
//   animz-plot timeline OUT.png verify.json [--bound MM]  the first file's largest joint error over time
//                                                        (verify --json --timeline), and the bound
//   animz-plot blocks OUT.png info.json                   the first file's mean bits per animated component,
//                                                        block by block (info --json)
//
// Exits 0, 1 when a JSON file cannot be read or lacks a field, 2 for a wrong command line.
#include <stb/stb_easy_font.h>
#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"

namespace {

struct Rgb {
  unsigned char r, g, b;
};
constexpr Rgb kInk{40, 40, 40}, kGrid{225, 225, 225}, kRed{200, 40, 40};
constexpr Rgb kSeries[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {148, 103, 189}, {140, 86, 75}, {227, 119, 194}};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(size_t(w) * size_t(h) * 3, 255) {}
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = std::max(0, std::min(y0, y1)); y <= std::min(h_ - 1, std::max(y0, y1)); ++y)
      for (int x = std::max(0, std::min(x0, x1)); x <= std::min(w_ - 1, std::max(x0, x1)); ++x) {
        unsigned char* p = &px_[(size_t(y) * size_t(w_) + size_t(x)) * 3];
        p[0] = c.r, p[1] = c.g, p[2] = c.b;
      }
  }
  // A line `width` pixels wide, by small steps along it.
  void line(double x0, double y0, double x1, double y1, Rgb c, int width = 2) {
    const int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
    for (int i = 0; i <= steps; ++i) {
      const double s = double(i) / steps;
      const int x = int(std::lround(x0 + (x1 - x0) * s)), y = int(std::lround(y0 + (y1 - y0) * s));
      fill(x - width / 2, y - width / 2, x + (width - 1) / 2, y + (width - 1) / 2, c);
    }
  }
  // Text at (x, y) (top left), `scale` pixels per font unit; align: 0 left, 1 centre, 2 right.
  void text(int x, int y, const std::string& s, Rgb c, int scale = 2, int align = 0) {
    std::vector<char> buf(s.size() * 300 + 300);
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buf.data(), int(buf.size()));
    const int width = stb_easy_font_width(const_cast<char*>(s.c_str())) * scale;
    x -= align == 1 ? width / 2 : align == 2 ? width : 0;
    const float* v = reinterpret_cast<const float*>(buf.data());  // 4 vertices of x, y, z, colour per quad
    for (int q = 0; q < quads; ++q) {
      const float* a = v + q * 16;
      fill(x + int(a[0] * scale), y + int(a[1] * scale), x + int(a[8] * scale) - 1, y + int(a[9] * scale) - 1, c);
    }
  }
  void save(const std::string& path) const {
    if (!stbi_write_png(path.c_str(), w_, h_, 3, px_.data(), w_ * 3))
      throw std::runtime_error(path + ": cannot write the PNG");
  }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  int w_, h_;
  std::vector<unsigned char> px_;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, std::fabs(v) >= 100 || v == std::floor(v) ? "%.0f" : std::fabs(v) >= 1 ? "%.1f" : "%.3g", v);
  return buf;
}

// A plot area with axes, ticks, grid and labels; maps data to pixels (x optionally logarithmic).
struct Axes {
  Canvas& c;
  double x0, x1, y0, y1;
  bool log_x = false;
  int left = 110, right = 30, top = 90, bottom = 80;

  double px(double x) const {
    const double s = log_x ? (std::log10(x) - std::log10(x0)) / (std::log10(x1) - std::log10(x0)) : (x - x0) / (x1 - x0);
    return left + s * (c.width() - left - right);
  }
  double py(double y) const { return c.height() - bottom - (y - y0) / (y1 - y0) * (c.height() - top - bottom); }

  void draw(const std::string& title, const std::string& xlabel, const std::string& ylabel,
            const std::vector<double>& xticks, int yticks = 5) {
    for (int i = 0; i <= yticks; ++i) {
      const double y = y0 + (y1 - y0) * i / yticks;
      c.line(left, py(y), c.width() - right, py(y), kGrid, 1);
      c.text(left - 8, int(py(y)) - 6, number(y), kInk, 2, 2);
    }
    for (double x : xticks) {
      c.line(px(x), top, px(x), c.height() - bottom, kGrid, 1);
      c.text(int(px(x)), c.height() - bottom + 10, number(x), kInk, 2, 1);
    }
    c.line(left, top, left, c.height() - bottom, kInk, 2);
    c.line(left, c.height() - bottom, c.width() - right, c.height() - bottom, kInk, 2);
    c.text(c.width() / 2, 12, title, kInk, 3, 1);
    c.text((left + c.width() - right) / 2, c.height() - bottom + 40, xlabel, kInk, 2, 1);
    c.text(10, top - 28, ylabel, kInk, 2, 0);
  }
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
}

double nice_top(double v);

// Ticks from lo at a round step (1, 2, 2.5 or 5 times a power of ten), about n of them up to hi.
std::vector<double> nice_ticks(double lo, double hi, int n) {
  const double step = nice_top((hi - lo) / n);
  std::vector<double> t;
  for (double x = lo; x <= hi + 1e-9 * step; x += step) t.push_back(x);
  return t;
}

double nice_top(double v) {
  if (!(v > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (v <= m * p) return m * p;
  return 10 * p;
}

// sizes: LABEL:MM=FILE.json ... -> compression ratio of clip LABEL against the threshold MM.
void plot_sizes(const std::string& out, const std::vector<std::string>& specs) {
  std::map<std::string, std::vector<std::pair<double, double>>> series;  // label -> (mm, ratio)
  std::vector<std::string> order;
  for (const std::string& spec : specs) {
    const size_t colon = spec.find(':'), eq = spec.find('=');
    if (colon == std::string::npos || eq == std::string::npos || eq < colon)
      throw animz::cli::UsageError("expected LABEL:MM=FILE.json, got '" + spec + "'");
    const std::string label = spec.substr(0, colon), file = spec.substr(eq + 1);
    const double mm = animz::cli::Parser::number_of<double>("sizes", "a threshold in mm", spec.substr(colon + 1, eq - colon - 1),
                                                            animz::cli::Positive);
    const nlohmann::json doc = read_json(file);
    bool found = false;
    for (const auto& c : doc.at("clips"))
      if (c.value("clip", "") == label && c.value("ok", false)) {
        if (!series.count(label)) order.push_back(label);
        series[label].push_back({mm, c.at("ratio").get<double>()});
        found = true;
      }
    if (!found) throw std::runtime_error(file + ": no compressed clip named '" + label + "'");
  }
  double xmin = 1e30, xmax = 0, ymax = 0;
  for (auto& [label, points] : series) {
    std::sort(points.begin(), points.end());
    for (auto [x, y] : points) xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymax = std::max(ymax, y);
  }
  Canvas c(900, 540);
  Axes a{c, xmin, xmax, 0.0, nice_top(ymax * 1.05), true};
  std::vector<double> ticks;
  for (const auto& [label, points] : series)
    for (auto [x, y] : points)
      if (std::find(ticks.begin(), ticks.end(), x) == ticks.end()) ticks.push_back(x);
  a.draw("Compression ratio against the error bound", "--threshold (mm, log scale)", "raw size / file size", ticks);
  for (size_t s = 0; s < order.size(); ++s) {
    const auto& points = series[order[s]];
    const Rgb col = kSeries[s % std::size(kSeries)];
    for (size_t i = 0; i + 1 < points.size(); ++i)
      c.line(a.px(points[i].first), a.py(points[i].second), a.px(points[i + 1].first), a.py(points[i + 1].second), col, 3);
    for (auto [x, y] : points) c.fill(int(a.px(x)) - 4, int(a.py(y)) - 4, int(a.px(x)) + 4, int(a.py(y)) + 4, col);
    c.fill(a.left + 20, a.top + 10 + int(s) * 24, a.left + 40, a.top + 22 + int(s) * 24, col);
    c.text(a.left + 48, a.top + 8 + int(s) * 24, order[s], kInk);
  }
  c.save(out);
}

// timeline: verify --json --timeline -> the first file's largest joint error over time, and the bound.
void plot_timeline(const std::string& out, const std::string& file, double bound_mm) {
  const nlohmann::json doc = read_json(file);
  const nlohmann::json& f = doc.at("files").at(0);
  if (!f.contains("timeline")) throw std::runtime_error(file + ": no timeline (run verify with --json and --timeline)");
  const double step = f["timeline"].at("step_s").get<double>();
  const std::vector<double> e = f["timeline"].at("max_error_mm").get<std::vector<double>>();
  if (e.size() < 2) throw std::runtime_error(file + ": the timeline has fewer than 2 steps");
  Canvas c(900, 480);
  const double top = nice_top(std::max(bound_mm, *std::max_element(e.begin(), e.end())) * 1.1);
  const double duration = step * double(e.size() - 1);
  Axes a{c, 0.0, duration, 0.0, top};
  a.draw("Error over time: clip '" + f.value("clip", std::string("?")) + "' (frames and midpoints)", "time (s)",
         "largest joint error (mm)", nice_ticks(0.0, duration, 6));
  c.line(a.px(0), a.py(bound_mm), a.px(duration), a.py(bound_mm), kRed, 2);
  c.text(int(a.px(duration)) - 4, int(a.py(bound_mm)) - 18, "bound " + number(bound_mm) + " mm", kRed, 2, 2);
  for (size_t i = 0; i + 1 < e.size(); ++i)
    c.line(a.px(step * double(i)), a.py(e[i]), a.px(step * double(i + 1)), a.py(e[i + 1]), kSeries[0], 2);
  c.save(out);
}

// blocks: info --json -> the first file's mean bits per animated component per frame, block by block.
void plot_blocks(const std::string& out, const std::string& file) {
  const nlohmann::json doc = read_json(file);
  const nlohmann::json& f = doc.at("files").at(0);
  const std::vector<double> bits = f.at("block_mean_bits").get<std::vector<double>>();
  const std::vector<double> bytes = f.at("block_bytes").get<std::vector<double>>();
  if (bits.empty()) throw std::runtime_error(file + ": no blocks");
  Canvas c(900, 480);
  const double top = nice_top(*std::max_element(bits.begin(), bits.end()) * 1.1);
  Axes a{c, 0.0, double(bits.size()), 0.0, top};
  std::vector<double> ticks;
  const size_t every = std::max<size_t>(1, bits.size() / 10);
  for (size_t b = 0; b < bits.size(); b += every) ticks.push_back(double(b) + 0.5);
  a.draw("Bits per block: " + f.value("path", std::string("?")).substr(f.value("path", std::string()).rfind('/') + 1) +
             " (" + std::to_string(bits.size()) + " blocks of " + std::to_string(f.value("block_frames", 0)) + " frames)",
         "block", "mean bits per animated component and frame", {});
  for (size_t b = 0; b < bits.size(); ++b) {
    const int x0 = int(a.px(double(b) + 0.1)), x1 = int(a.px(double(b) + 0.9));
    c.fill(x0, int(a.py(bits[b])), std::max(x0, x1), int(a.py(0)), kSeries[0]);
  }
  for (double t : ticks) c.text(int(a.px(t)), c.height() - a.bottom + 10, std::to_string(size_t(t)), kInk, 2, 1);
  double total = 0;
  for (double v : bytes) total += v;
  c.text(c.width() - a.right - 4, a.top + 4, "block bytes: " + number(total) + " in all", kInk, 2, 2);
  c.save(out);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace animz::cli;
  std::vector<std::string> operands;
  double bound = 0.1;
  Parser p("animz-plot", "sizes|timeline|blocks OUT.png INPUT... [--bound MM]",
           "Draws the pictures of docs/cli.md from animz's JSON output. sizes: LABEL:MM=compress.json...\n"
           "(the ratio of clip LABEL at threshold MM); timeline: verify.json from verify --json --timeline;\n"
           "blocks: info.json from info --json.");
  p.positional("KIND OUT INPUT...", "what to draw, the PNG to write, the JSON files", &operands, 3);
  p.number("--bound", "MM", "a length in mm", "the bound drawn on the timeline (default 0.1)", &bound, Positive);
  if (auto code = p.parse(argc, argv)) return *code;
  const std::string kind = operands[0], out = operands[1];
  const std::vector<std::string> inputs(operands.begin() + 2, operands.end());
  try {
    if (kind == "sizes")
      plot_sizes(out, inputs);
    else if (kind == "timeline" && inputs.size() == 1)
      plot_timeline(out, inputs[0], bound);
    else if (kind == "blocks" && inputs.size() == 1)
      plot_blocks(out, inputs[0]);
    else
      return p.usage_error("expected sizes OUT LABEL:MM=FILE..., timeline OUT FILE or blocks OUT FILE");
  } catch (const UsageError& e) {
    return p.usage_error(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animz-plot: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}
