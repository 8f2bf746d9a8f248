#include "procedural.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace animz::assets {

namespace {

struct Joint {
  const char* name;
  int parent;
  std::array<double, 3> offset;    // cm, from the parent
  std::array<double, 3> end_site;  // cm; all zero when the joint has children
};

// Parents come before children, and each joint's children follow it in BVH (depth-first) order.
const std::vector<Joint> kSkeleton = {
    {"Hips", -1, {0, 95, 0}, {}},
    {"Spine", 0, {0, 10, 0}, {}},
    {"Chest", 1, {0, 15, 0}, {}},
    {"Head", 2, {0, 22, 0}, {0, 20, 0}},
    {"LeftShoulder", 2, {5, 17, 0}, {}},
    {"LeftArm", 4, {13, 0, 0}, {}},
    {"LeftForeArm", 5, {0, -28, 0}, {}},
    {"LeftHand", 6, {0, -25, 0}, {0, -18, 0}},
    {"RightShoulder", 2, {-5, 17, 0}, {}},
    {"RightArm", 8, {-13, 0, 0}, {}},
    {"RightForeArm", 9, {0, -28, 0}, {}},
    {"RightHand", 10, {0, -25, 0}, {0, -18, 0}},
    {"LeftUpLeg", 0, {9, -5, 0}, {}},
    {"LeftLeg", 12, {0, -42, 0}, {}},
    {"LeftFoot", 13, {0, -42, 0}, {}},
    {"LeftToeBase", 14, {0, -6, 13}, {0, 0, 6}},
    {"RightUpLeg", 0, {-9, -5, 0}, {}},
    {"RightLeg", 16, {0, -42, 0}, {}},
    {"RightFoot", 17, {0, -42, 0}, {}},
    {"RightToeBase", 18, {0, -6, 13}, {0, 0, 6}},
};

// Fixed-point text, with -0 printed as 0 so that the file does not depend on the sign of a rounded zero.
std::string num(double v, int decimals = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos) s = std::string(buf + (buf[0] == '-'));
  return s;
}

std::string vec(const std::array<double, 3>& v) { return num(v[0]) + " " + num(v[1]) + " " + num(v[2]); }

bool has_children(int j) {
  for (const Joint& k : kSkeleton)
    if (k.parent == j) return true;
  return false;
}

void write_joint(std::string& out, int j, int depth) {
  const std::string indent(size_t(depth) * 2, ' ');
  const Joint& joint = kSkeleton[size_t(j)];
  out += indent + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n" + indent + "{\n";
  out += indent + "  OFFSET " + vec(joint.offset) + "\n";
  out += indent + (joint.parent < 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                                    : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
  for (int c = 0; c < int(kSkeleton.size()); ++c)
    if (kSkeleton[size_t(c)].parent == j) write_joint(out, c, depth + 1);
  if (!has_children(j))
    out += indent + "  End Site\n" + indent + "  {\n" + indent + "    OFFSET " + vec(joint.end_site) + "\n" +
           indent + "  }\n";
  out += indent + "}\n";
}

// Z, X, Y Euler angles (degrees) of every joint at time t: a gait cycle of one second, legs and arms swinging
// in opposition, the torso counter-rotating, the knees and elbows flexing but never past straight.
std::vector<std::array<double, 3>> walk_pose(double t, std::array<double, 3>& root_position) {
  const double p = 2.0 * std::numbers::pi * t;  // gait phase
  const double s = std::sin(p), c = std::cos(p), s2 = std::sin(2 * p), c2 = std::cos(2 * p);
  root_position = {2.0 * s, 95.0 + 2.0 * c2, 120.0 * t};
  std::vector<std::array<double, 3>> r(kSkeleton.size(), {0, 0, 0});
  r[0] = {3 * s, 2 * s2, 5 * s};              // Hips: roll, pitch at double rate, yaw
  r[1] = {-1.5 * s, 2, -3 * s};               // Spine: counter-rotates the hips
  r[2] = {-1.5 * s, 1 + s2, -4 * s};          // Chest
  r[3] = {0.5 * s, -3 + s2, 2 * s};           // Head: steadies the gaze
  for (int side = 0; side < 2; ++side) {
    // The right side mirrors the left (Y and Z angles negated) half a cycle later.
    const double m = side == 0 ? 1.0 : -1.0;
    const double phase = p + (side == 0 ? 0.0 : std::numbers::pi);
    const double ls = std::sin(phase), lc = std::cos(phase);
    const int arm = side == 0 ? 4 : 8, leg = side == 0 ? 12 : 16;
    r[size_t(arm)] = {m * 3 * s2, 0, m * 2 * c};                                  // Shoulder
    r[size_t(arm) + 1] = {m * 8, 20 * ls, m * 4 * s};                             // Arm: swings against its leg
    r[size_t(arm) + 2] = {0, -(20 + 10 * (1 + ls)), m * 5};                       // ForeArm: elbow bent forward
    r[size_t(arm) + 3] = {m * 5 * s2, -5 + 3 * lc, 0};                            // Hand
    r[size_t(leg)] = {m * 2 * c, -25 * ls, m * 3 * s};                            // UpLeg: hip flexion
    r[size_t(leg) + 1] = {0, 5 + 25 * (1 - std::cos(phase + 0.5)), 0};          // Leg: knee, never straight
    r[size_t(leg) + 2] = {0, 10 * lc, m * 2 * s};                                 // Foot: ankle
    r[size_t(leg) + 3] = {0, 8 * (1 + ls), 0};                                    // ToeBase
  }
  return r;
}

}  // namespace

std::string procedural_walk_bvh() {
  std::string out = "HIERARCHY\n";
  write_joint(out, 0, 0);
  out += "MOTION\nFrames: ";
  out += std::to_string(kWalkFrames);
  out += "\nFrame Time: ";
  out += num(1.0 / kWalkSampleRate, 7);
  out += "\n";
  for (int f = 0; f < kWalkFrames; ++f) {
    std::array<double, 3> root{};
    const auto pose = walk_pose(f / kWalkSampleRate, root);
    std::string line = vec(root);
    // Channel values in the order the hierarchy declares them: depth-first, which is kSkeleton's order.
    for (const auto& zxy : pose) {
      line += ' ';
      line += vec(zxy);
    }
    out += line;
    out += '\n';
  }
  return out;
}

std::span<const Asset> all() {
  static const Asset kAssets[] = {{"procedural_walk.bvh", &procedural_walk_bvh}};
  return kAssets;
}

}  // namespace animz::assets
