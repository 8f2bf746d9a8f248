# Benchmarks: built in the normal build (ANIMZ_BUILD_BENCH, on by default), never registered with ctest —
# benchmarks report wall-clock figures and assert nothing. docs/performance.md says how to run them.

# Clips and reference figures beside the checkout (../shared); the benchmarks skip what is absent.
get_filename_component(ANIMZ_BENCH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

# animz_bench(NAME source...): one benchmark executable with the shared harness (bench_common.h).
function(animz_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE animz::compression animz::runtime animz_cli_parser animz_warnings)
  target_compile_definitions(${name} PRIVATE ANIMZ_BENCH_SHARED_DIR="${ANIMZ_BENCH_SHARED_DIR}")
endfunction()

animz_bench(animz_bench_runtime runtime_bench.cpp)
animz_bench(animz_bench_compress compress_bench.cpp)
animz_bench(animz_bench_streaming streaming_bench.cpp)
target_link_libraries(animz_bench_streaming PRIVATE animz::streaming)
animz_bench(animz_bench_hierarchy hierarchy_bench.cpp)
animz_bench(animz_bench_tracks tracks_bench.cpp)
