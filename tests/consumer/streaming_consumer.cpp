// Links the installed streaming library (and, through it, the threads library) and calls into it.
#include <animz/streaming/source.h>

#include <cstdio>
#include <memory>

int main() {
  std::unique_ptr<animz::streaming::Source> source;
  const animz::streaming::Status status = animz::streaming::open_mapped_file("/nonexistent/animz-consumer.animz", source);
  if (status == animz::streaming::Status::Ok) return 1;
  std::printf("streaming_consumer: ok (missing file refused: %s)\n", animz::streaming::describe(status));
  return 0;
}
