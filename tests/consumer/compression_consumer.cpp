// Links the installed compression library (or the codec library alone) and calls into it.
#include <animz/compression/clip.h>

#include <cstdio>

int main() {
  animz::offline::Skeleton skeleton;
  skeleton.names = {"root", "prop"};
  skeleton.parents = {-1, 0};
  skeleton.rest.resize(2);
  animz::offline::validate(skeleton, "consumer");
  const auto settings = animz::offline::default_joint_error(skeleton, {"prop"});
  if (settings.size() != 2 || settings[1].shell_distance != animz::offline::kHighAccuracyShellDistance) return 1;
  std::puts("compression_consumer: ok");
  return 0;
}
