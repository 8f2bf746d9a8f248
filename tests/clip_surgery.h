// Clip surgery shared by the codec tests and the fuzz seed generator (which has no test framework): frame
// ranges and joint subsets of real clips. Bad arguments throw std::invalid_argument.
#pragma once

#include <animz/compression/clip.h>

#include <stdexcept>

namespace animz::test {

using namespace animz::offline;

// Frames [first, first + count) of a clip.
inline Clip frames(const Clip& c, uint32_t first, uint32_t count) {
  if (first + count > c.frame_count) throw std::invalid_argument("frames: past the clip's end");
  Clip out = c;
  out.frame_count = count;
  out.samples.assign(c.samples.begin() + ptrdiff_t(size_t(first) * c.joint_count()),
                     c.samples.begin() + ptrdiff_t(size_t(first + count) * c.joint_count()));
  return out;
}

// The first `joints` joints of a clip (parents come first, so this is a valid skeleton).
inline Clip first_joints(const Clip& c, uint32_t joints) {
  if (joints > c.joint_count()) throw std::invalid_argument("first_joints: more joints than the clip has");
  Clip out = c;
  out.skeleton.names.resize(joints);
  out.skeleton.parents.resize(joints);
  out.skeleton.rest.resize(joints);
  out.joint_error.resize(joints);
  out.samples.clear();
  for (uint32_t f = 0; f < c.frame_count; ++f)
    for (uint32_t j = 0; j < joints; ++j) out.samples.push_back(c.at(f, j));
  return out;
}

}  // namespace animz::test
