// animz-view: PNG output (stb_image_write).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace animz::view {

// Writes rgba (width x height, top row first) as an RGB PNG; alpha is dropped (frames are opaque). Returns
// false when the file cannot be written.
bool write_png(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace animz::view
