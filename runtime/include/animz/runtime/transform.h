// animz runtime: the plain types poses are made of.
#pragma once

namespace animz {

// A unit quaternion (x, y, z, w), Hamilton convention, rotating column vectors: v' = q v q^-1.
struct Quat {
  float x = 0.0f, y = 0.0f, z = 0.0f, w = 1.0f;
};

struct Vec3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

// A joint's local transform relative to its parent, in metres:
// p_parent = translation + rotate(rotation, scale * p_local).
struct Transform {
  Quat rotation{};
  Vec3 translation{};
  Vec3 scale{1.0f, 1.0f, 1.0f};
};

}  // namespace animz
