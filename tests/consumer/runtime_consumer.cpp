// Includes the installed runtime headers and links the installed library, as an engine would.
#include <animz/runtime/clip_sampler.h>
#include <animz/runtime/clip_view.h>
#include <animz/runtime/matrix.h>
#include <animz/runtime/transform.h>

#include <array>
#include <cstddef>
#include <cstdio>

int main() {
  const animz::Transform identity;
  if (identity.rotation.w != 1.0f || identity.scale.x != 1.0f) return 1;
  // Garbage must be refused with a status, not a crash: this calls into the library.
  const std::array<std::byte, 8> garbage{};
  animz::ClipView view;
  const animz::Status status = animz::ClipView::open(garbage, view);
  if (status == animz::Status::Ok) return 1;
  // The matrix helpers and the instruction-set dispatch link too.
  if (animz::to_matrix(identity).m[15] != 1.0f) return 1;
  std::printf("runtime_consumer: ok (garbage refused: %s; decoding with %s)\n", animz::describe(status),
              animz::isa_name(animz::best_isa()));
  return 0;
}
