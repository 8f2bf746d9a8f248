find_package(doctest REQUIRED)
include(doctest)

# Tests that read ../shared (beside the checkout) find it here; they skip cleanly when it is absent.
get_filename_component(ANIMZ_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

add_library(animz_test_main STATIC test_main.cpp)
target_link_libraries(animz_test_main PUBLIC doctest::doctest)
target_compile_definitions(animz_test_main PUBLIC
  ANIMZ_SHARED_DIR="${ANIMZ_SHARED_DIR}" ANIMZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# animz_test(NAME source... LIBS lib...): one doctest executable, its cases registered with ctest.
function(animz_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE animz_test_main animz_warnings ${T_LIBS})
  doctest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES SKIP_REGULAR_EXPRESSION "animz-skip:")
endfunction()

animz_test(clip_test clip_test.cpp LIBS animz::compression)
animz_test(error_test error_test.cpp LIBS animz::compression)
animz_test(metric_test metric_test.cpp LIBS animz::compression)
animz_test(import_test import_test.cpp LIBS animz::compression)
animz_test(file_io_test file_io_test.cpp LIBS animz::compression)
animz_test(assets_test assets_test.cpp LIBS animz::compression animz_assets)
animz_test(cli_args_test cli_args_test.cpp LIBS animz_cli_parser)
animz_test(compression_test compression_test.cpp LIBS animz::compression)
animz_test(task_pool_test task_pool_test.cpp LIBS animz::compression)
animz_test(runtime_test runtime_test.cpp LIBS animz::compression glm::glm)
animz_test(streaming_test streaming_test.cpp LIBS animz::streaming animz::compression)
animz_test(additive_test additive_test.cpp LIBS animz::compression)
animz_test(scalar_tracks_test scalar_tracks_test.cpp LIBS animz::compression)
# The animz command-line tool, run as a subprocess.
animz_test(cli_test cli_test.cpp cli_gltf_test.cpp LIBS animz::compression)
target_compile_definitions(cli_test PRIVATE ANIMZ_CLI="$<TARGET_FILE:animz>")
# glTF clients from npm for decompress --into (tests/gltf_client/): scripts/setup.sh installs three and
# gltf-validator into ANIMZ_NPM_DIR (default ~/.cache/animz/npm, outside the source tree); the cases skip when node
# or the packages are missing.
find_program(ANIMZ_NODE node)
if(DEFINED ENV{ANIMZ_NPM_DIR})
  set(ANIMZ_NPM_DIR_DEFAULT "$ENV{ANIMZ_NPM_DIR}")
else()
  set(ANIMZ_NPM_DIR_DEFAULT "$ENV{HOME}/.cache/animz/npm")
endif()
set(ANIMZ_NPM_DIR "${ANIMZ_NPM_DIR_DEFAULT}" CACHE PATH "Folder of the npm packages the glTF client tests use")
target_compile_definitions(cli_test PRIVATE ANIMZ_NODE="$<$<BOOL:${ANIMZ_NODE}>:${ANIMZ_NODE}>"
  ANIMZ_NODE_MODULES="${ANIMZ_NPM_DIR}/node_modules" ANIMZ_GLTF_CLIENT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/gltf_client")
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(cli_test animz)
animz_test(regression_test regression_test.cpp LIBS animz::streaming)
target_include_directories(regression_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Golden clips of every released format version (tests/data/README.md), and the tool that wrote their poses.
animz_test(golden_test golden_test.cpp LIBS animz::runtime)
add_executable(animz_golden_poses golden/make_golden_poses.cpp)
target_link_libraries(animz_golden_poses PRIVATE animz::runtime animz_warnings)
add_executable(animz_golden_clips golden/make_golden_clips.cpp)
target_link_libraries(animz_golden_clips PRIVATE animz::compression animz_warnings)
target_compile_definitions(animz_golden_clips PRIVATE ANIMZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Writes the fuzz seed corpus (tests/fuzz/corpus/) from the project's own data: see docs/fuzzing.md.
add_executable(animz_fuzz_seeds fuzz/make_seeds.cpp)
target_link_libraries(animz_fuzz_seeds PRIVATE animz::compression animz_warnings)
target_compile_definitions(animz_fuzz_seeds PRIVATE ANIMZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(ANIMZ_SANITIZE)
  # The biggest clips are cut to their first frames in the (several times slower) sanitizer build.
  target_compile_definitions(compression_test PRIVATE ANIMZ_TEST_SANITIZED=1)
  target_compile_definitions(runtime_test PRIVATE ANIMZ_TEST_SANITIZED=1)
endif()

# The sample viewer, run as a subprocess: headless through OSMesa, the window build under xvfb-run (required).
if(TARGET animz-view)
  find_program(ANIMZ_XVFB_RUN xvfb-run)
  animz_test(viewer_test viewer_test.cpp LIBS animz::compression PkgConfig::ANIMZ_STB)
  target_compile_definitions(viewer_test PRIVATE ANIMZ_VIEW_EXE="$<TARGET_FILE:animz-view>"
    ANIMZ_XVFB_RUN="$<$<BOOL:${ANIMZ_XVFB_RUN}>:${ANIMZ_XVFB_RUN}>"
    ANIMZ_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference_images")
  add_dependencies(viewer_test animz-view)
endif()

# Installs this build into a scratch prefix and builds and runs tests/consumer against it, as an engine would
# use animz through find_package. A sanitized build's libraries need the sanitizer runtime in the consumer too.
set(ANIMZ_CONSUMER_FLAGS "")
if(ANIMZ_SANITIZE)
  set(ANIMZ_CONSUMER_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME install_consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DCONFIG=$<CONFIG> -DCXX_COMPILER=${CMAKE_CXX_COMPILER} "-DCXX_FLAGS=${ANIMZ_CONSUMER_FLAGS}"
  -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
# animz_add_clips (cmake/animzClips.cmake) in a small asset build against the installed package.
add_test(NAME clips_pipeline COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/clips_pipeline -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DCONFIG=$<CONFIG> "-DGENERATOR=${CMAKE_GENERATOR}" -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/clips_pipeline_test.cmake)
set_tests_properties(clips_pipeline PROPERTIES TIMEOUT 600)

# libFuzzer targets (docs/fuzzing.md): fuzz_clip_view over ClipView::open, every decoder path and ClipSampler;
# fuzz_streaming over playback from each streaming source. Clang only; the sources are compiled into them with
# coverage instrumentation and ASan + UBSan.
option(ANIMZ_FUZZ "Build the libFuzzer targets fuzz_clip_view and fuzz_streaming (needs clang)" OFF)
if(ANIMZ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ANIMZ_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  get_target_property(ANIMZ_RUNTIME_SOURCES animz_runtime SOURCES)
  get_target_property(ANIMZ_RUNTIME_DIR animz_runtime SOURCE_DIR)
  list(TRANSFORM ANIMZ_RUNTIME_SOURCES PREPEND "${ANIMZ_RUNTIME_DIR}/")
  get_target_property(ANIMZ_STREAMING_SOURCES animz_streaming SOURCES)
  get_target_property(ANIMZ_STREAMING_DIR animz_streaming SOURCE_DIR)
  list(TRANSFORM ANIMZ_STREAMING_SOURCES PREPEND "${ANIMZ_STREAMING_DIR}/")
  # fuzz_clip_view: the runtime; fuzz_streaming: the runtime and the streaming layer.
  foreach(target fuzz_clip_view fuzz_streaming)
    if(target STREQUAL "fuzz_streaming")
      add_executable(${target} fuzz/${target}.cpp ${ANIMZ_RUNTIME_SOURCES} ${ANIMZ_STREAMING_SOURCES})
      target_include_directories(${target} PRIVATE ${ANIMZ_STREAMING_DIR}/include)
      target_link_libraries(${target} PRIVATE Threads::Threads)
    else()
      add_executable(${target} fuzz/${target}.cpp ${ANIMZ_RUNTIME_SOURCES})
    endif()
    target_include_directories(${target} PRIVATE ${ANIMZ_RUNTIME_DIR}/include)
    target_compile_features(${target} PRIVATE cxx_std_20)
    target_compile_options(${target} PRIVATE -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${target} PRIVATE animz_warnings)
  endforeach()
endif()

# The README's two commands are shell scripts that CI's test run does not otherwise execute in full (run.sh not
# at all): a quoting slip in either must still fail a test.
foreach(script run.sh test.sh scripts/setup.sh)
  add_test(NAME "shell syntax: ${script}" COMMAND bash -n ${PROJECT_SOURCE_DIR}/${script})
endforeach()
