#include <animz/compression/clip.h>
#include <animz/runtime/format.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <unordered_set>

#include "codec.h"
#include "quat_math.h"

namespace animz::offline {

int32_t Skeleton::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return int32_t(i);
  return -1;
}

std::vector<JointError> default_joint_error(const Skeleton& skeleton, const std::vector<std::string>& high_accuracy) {
  std::vector<JointError> out(skeleton.joint_count());
  for (const std::string& name : high_accuracy) {
    const int32_t j = skeleton.find(name);
    if (j < 0) throw Error("high-accuracy joint '" + name + "' is not in the skeleton");
    out[size_t(j)].shell_distance = kHighAccuracyShellDistance;
  }
  return out;
}

namespace {

bool finite(const Transform& t) {
  const float v[10] = {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w, t.translation.x,
                       t.translation.y, t.translation.z, t.scale.x, t.scale.y, t.scale.z};
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

bool unit(const Quat& q) {
  const double n = double(q.x) * q.x + double(q.y) * q.y + double(q.z) * q.z + double(q.w) * q.w;
  return std::fabs(n - 1.0) <= format::kUnitTolerance;  // what the runtime's reader accepts
}

std::string where(const std::string& what, const Skeleton& s, size_t joint) {
  return what + ": joint " + std::to_string(joint) + " '" + s.names[joint] + "'";
}

}  // namespace

namespace {
std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

std::string sample_rate_problem(double rate) {
  if (rate >= kMinSampleRate && rate <= kMaxSampleRate) return {};
  return "sample rate " + short_number(rate) + " Hz is outside [" + short_number(kMinSampleRate) + ", " +
         short_number(kMaxSampleRate) + "] Hz";
}

std::string duration_problem(double seconds) {
  if (seconds <= kMaxDuration) return {};
  return "a duration of " + short_number(seconds) + " s is more than the limit of " + short_number(kMaxDuration) +
         " s (one day)";
}

void validate(const Skeleton& s, const std::string& what) {
  const size_t n = s.names.size();
  if (n == 0) throw Error(what + ": the skeleton has no joints");
  if (s.parents.size() != n || s.rest.size() != n)
    throw Error(what + ": skeleton arrays disagree (" + std::to_string(n) + " names, " +
                std::to_string(s.parents.size()) + " parents, " + std::to_string(s.rest.size()) + " rest transforms)");
  std::unordered_set<std::string> seen;
  for (size_t j = 0; j < n; ++j) {
    // A parent listed before its child rules out cycles too: every chain strictly decreases to a root.
    if (s.parents[j] >= int32_t(j) || s.parents[j] < -1)
      throw Error(where(what, s, j) + ": parent " + std::to_string(s.parents[j]) +
                  " is not listed before it (parents must come first; a cycle or bad order)");
    if (!seen.insert(s.names[j]).second) throw Error(where(what, s, j) + ": the name is used twice");
    if (!finite(s.rest[j])) throw Error(where(what, s, j) + ": rest pose is NaN or infinite");
    if (!unit(s.rest[j].rotation)) throw Error(where(what, s, j) + ": rest rotation is not a unit quaternion");
  }
}

void validate(const Clip& clip, const std::string& what) {
  // A clip of scalar tracks only has no joint (docs/scalar_tracks.md).
  if (clip.joint_count() > 0 || clip.scalars.empty()) validate(clip.skeleton, what);
  const uint32_t n = clip.joint_count();
  if (const std::string why = sample_rate_problem(clip.sample_rate); !why.empty()) throw Error(what + ": " + why);
  if (clip.frame_count == 0) throw Error(what + ": the clip has no frames");
  if (const std::string why = duration_problem(double(clip.frame_count - 1) / clip.sample_rate); !why.empty())
    throw Error(what + ": " + why);
  if (clip.samples.size() != size_t(clip.frame_count) * n)
    throw Error(what + ": " + std::to_string(clip.samples.size()) + " samples, expected frames x joints = " +
                std::to_string(size_t(clip.frame_count) * n));
  if (clip.joint_error.size() != n) throw Error(what + ": error settings are not one per joint");
  for (uint32_t j = 0; j < n; ++j) {
    const JointError& e = clip.joint_error[j];
    if (!(e.shell_distance > 0.0f) || !(e.threshold > 0.0f) || !std::isfinite(e.shell_distance) ||
        !std::isfinite(e.threshold))
      throw Error(where(what, clip.skeleton, j) + ": shell distance and threshold must be positive and finite");
  }
  codec::check_scalar_tracks(clip, what);
  for (uint32_t f = 0; f < clip.frame_count; ++f)
    for (uint32_t j = 0; j < n; ++j) {
      const Transform& t = clip.at(f, j);
      if (!finite(t)) throw Error(where(what, clip.skeleton, j) + ", frame " + std::to_string(f) + ": NaN or infinite value");
      if (!unit(t.rotation))
        throw Error(where(what, clip.skeleton, j) + ", frame " + std::to_string(f) + ": rotation is not a unit quaternion");
    }
}

void sample_local(const Clip& clip, double t, Wrap wrap, Transform* out) {
  const uint32_t n = clip.joint_count();
  if (clip.frame_count == 0) return;
  const double rate = clip.sample_rate;
  double frame = t * rate;
  uint32_t a, b;
  double alpha;
  if (wrap == Wrap::Loop) {
    const double period = double(clip.frame_count);
    frame = std::fmod(frame, period);
    if (frame < 0.0) frame += period;
    a = std::min(uint32_t(frame), clip.frame_count - 1);
    b = a + 1 == clip.frame_count ? 0 : a + 1;
    alpha = frame - a;
  } else {
    frame = std::clamp(frame, 0.0, double(clip.frame_count - 1));
    a = std::min(uint32_t(frame), clip.frame_count - 1);
    b = std::min(a + 1, clip.frame_count - 1);
    alpha = frame - a;
  }
  for (uint32_t j = 0; j < n; ++j) out[j] = qmath::lerp(clip.at(a, j), clip.at(b, j), float(alpha));
}

void local_to_object(const Skeleton& skeleton, const Transform* local, Transform* out) {
  for (uint32_t j = 0; j < skeleton.joint_count(); ++j) {
    const int32_t p = skeleton.parents[j];
    out[j] = p < 0 ? local[j] : qmath::compose(out[p], local[j]);
  }
}

}  // namespace animz::offline
