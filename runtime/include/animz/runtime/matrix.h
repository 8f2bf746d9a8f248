// animz runtime: matrices from poses, for skinning and attachments.
#pragma once

#include <animz/runtime/clip_view.h>
#include <animz/runtime/transform.h>

#include <cstdint>
#include <span>

namespace animz {

// A 4x4 matrix stored column-major (m[column * 4 + row]), as OpenGL, glm and most engines keep them; it maps
// column vectors: p' = M p.
struct Mat4 {
  float m[16];
};

// The matrix of a transform: p' = translation + rotate(rotation, scale * p). The rotation must be unit length
// (the sampler's are). Cost: about 30 flops.
Mat4 to_matrix(const Transform& t);

// a * b (apply b, then a). Cost: 64 multiply-adds.
Mat4 multiply(const Mat4& a, const Mat4& b);

// Object-space matrices of a local-space pose: a root's (parents[j] < 0) is to_matrix(local[j]), any other
// joint's out[parents[j]] * to_matrix(local[j]). Parents come before their children (parents[j] < j), as in
// every animz clip (ClipView::parent gives them when the clip embeds its skeleton). Fails with BadArgument,
// leaving out untouched, when the spans differ in size or a parent does not come first. Cost: O(joints), no
// allocation.
Status local_to_object(std::span<const Transform> local, std::span<const int32_t> parents, std::span<Mat4> out);

}  // namespace animz
