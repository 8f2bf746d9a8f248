#include <animz/runtime/additive.h>

#include <cmath>
#include <functional>

namespace animz {

namespace {

// Whether two spans of transforms overlap without being the same span (in place is allowed, a shift is not).
bool bad_overlap(std::span<const Transform> a, std::span<const Transform> b) {
  if (a.data() == b.data()) return false;
  const std::less<const Transform*> before;
  return before(a.data(), b.data() + b.size()) && before(b.data(), a.data() + a.size());
}

}  // namespace

Status AdditiveJob::validate() const {
  if (base.empty() || additive.size() != base.size() || out.size() != base.size()) return Status::BadArgument;
  if (!(weight >= 0.0f && weight <= 1.0f)) return Status::BadArgument;  // NaN fails both comparisons
  if (bad_overlap(out, base) || bad_overlap(out, additive)) return Status::BadArgument;
  return Status::Ok;
}

Status AdditiveJob::run() const {
  if (Status s = validate(); s != Status::Ok) return s;
  const float w = weight, v = 1.0f - weight;
  for (size_t j = 0; j < base.size(); ++j) {
    const Transform b = base[j], a = additive[j];
    // nlerp from the identity on the shortest path: q and -q are the same rotation.
    const float sign = a.rotation.w < 0.0f ? -1.0f : 1.0f;
    float x = w * (sign * a.rotation.x), y = w * (sign * a.rotation.y), z = w * (sign * a.rotation.z);
    float qw = v + w * (sign * a.rotation.w);
    const float n2 = x * x + y * y + z * z + qw * qw;
    if (n2 > 0.0f) {
      const float inv = 1.0f / std::sqrt(n2);
      x *= inv, y *= inv, z *= inv, qw *= inv;
    } else {
      x = y = z = 0.0f, qw = 1.0f;  // a zero additive rotation (not a rotation at all): no turn
    }
    const Quat& r = b.rotation;
    Transform& o = out[j];
    o.rotation = {r.w * x + r.x * qw + r.y * z - r.z * y, r.w * y - r.x * z + r.y * qw + r.z * x,
                  r.w * z + r.x * y - r.y * x + r.z * qw, r.w * qw - r.x * x - r.y * y - r.z * z};
    o.translation = {b.translation.x + w * a.translation.x, b.translation.y + w * a.translation.y,
                     b.translation.z + w * a.translation.z};
    o.scale = {b.scale.x * (v + w * a.scale.x), b.scale.y * (v + w * a.scale.y), b.scale.z * (v + w * a.scale.z)};
  }
  return Status::Ok;
}

}  // namespace animz
