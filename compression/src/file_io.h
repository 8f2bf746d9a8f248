// File reading shared by the importers (internal).
#pragma once

#include <string>

namespace animz::offline {

// The whole file as text (read_file's checks: a regular file, never a FIFO or device). Throws Error naming the
// path when it is missing, not a regular file, over 2 GiB or unreadable.
std::string read_text_file(const std::string& path);

}  // namespace animz::offline
