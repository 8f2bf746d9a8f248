#include <animz/runtime/matrix.h>

namespace animz {

Mat4 to_matrix(const Transform& t) {
  const Quat& q = t.rotation;
  const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const float xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  const Vec3& s = t.scale;
  return {{(1 - 2 * (yy + zz)) * s.x, 2 * (xy + wz) * s.x, 2 * (xz - wy) * s.x, 0,  //
           2 * (xy - wz) * s.y, (1 - 2 * (xx + zz)) * s.y, 2 * (yz + wx) * s.y, 0,  //
           2 * (xz + wy) * s.z, 2 * (yz - wx) * s.z, (1 - 2 * (xx + yy)) * s.z, 0,  //
           t.translation.x, t.translation.y, t.translation.z, 1}};
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) sum += a.m[k * 4 + row] * b.m[c * 4 + k];
      r.m[c * 4 + row] = sum;
    }
  return r;
}

Status local_to_object(std::span<const Transform> local, std::span<const int32_t> parents, std::span<Mat4> out) {
  if (local.size() != parents.size() || out.size() != local.size()) return Status::BadArgument;
  for (size_t j = 0; j < parents.size(); ++j)
    if (parents[j] >= 0 && size_t(parents[j]) >= j) return Status::BadArgument;
  for (size_t j = 0; j < local.size(); ++j) {
    const Mat4 m = to_matrix(local[j]);
    out[j] = parents[j] < 0 ? m : multiply(out[size_t(parents[j])], m);
  }
  return Status::Ok;
}

}  // namespace animz
