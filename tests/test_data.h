// Where the tests find real data: Debian packages (always installed by the project's setup) and ../shared
// (beside CI and the checkout, not on a user's machine).
#pragma once

#include <doctest/doctest.h>

#include <filesystem>
#include <iostream>
#include <string>

namespace animz::test {

inline const std::string kBvhDir = "/usr/share/assimp/models/BVH";
inline const std::string kCgeDir = "/usr/share/doc/castle-game-engine-doc/examples";
inline const std::string kKnight = kCgeDir + "/animations/play_animation/data/gltf_knight/knight.gltf";

inline std::string shared_dir() { return ANIMZ_SHARED_DIR; }
inline bool have_shared() { return std::filesystem::exists(shared_dir() + "/data"); }

// A Debian data package is part of the test setup: its absence is a failure, not a skip.
inline void require_file(const std::string& path) {
  INFO("missing test data (install the Debian package, see README): " << path);
  REQUIRE(std::filesystem::exists(path));
}

}  // namespace animz::test

// Ends the test case as skipped (ctest reports it so, through SKIP_REGULAR_EXPRESSION) when ../shared is absent.
#define ANIMZ_REQUIRE_SHARED()                                                               \
  do {                                                                                       \
    if (!::animz::test::have_shared()) {                                                     \
      std::cout << "animz-skip: " << ::animz::test::shared_dir() << " is absent" << std::endl; \
      return;                                                                                \
    }                                                                                        \
  } while (0)
