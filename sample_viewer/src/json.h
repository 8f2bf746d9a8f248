// animz-view: just enough JSON writing for frames.json.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace animz::view {

inline std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Shortest round-trip-ish form; JSON has no NaN or infinity, so those become null.
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", v);
  return text;
}

// A float printed at float precision: 0.1f as 0.1, not 0.100000001.
inline std::string json_float(float v) {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.7g", double(v));
  return text;
}

}  // namespace animz::view
