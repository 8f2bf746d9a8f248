cmake_minimum_required(VERSION 3.20)
project(animz VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANIMZ_WERROR "Treat warnings as errors" OFF)
option(ANIMZ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANIMZ_BUILD_TESTS "Build the tests" ON)
option(ANIMZ_BUILD_BENCH "Build the benchmarks" ON)
option(ANIMZ_BUILD_VIEWER "Build the sample viewer" ON)
option(ANIMZ_RUNTIME_ONLY "Build only the runtime and streaming libraries (no third-party dependencies)" OFF)

add_library(animz_warnings INTERFACE)
target_compile_options(animz_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${ANIMZ_WERROR}>:-Werror>)
# GCC 12 reports bogus -Wrestrict inside libstdc++ for std::string concatenation at -O2/-O3 (GCC bugs 105329,
# 105651); it fires in any file that builds strings with +, so it is off for that compiler only.
target_compile_options(animz_warnings INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
if(ANIMZ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Decoding must give the same bits in every build and on every code path (scalar, SSE2, AVX2).
add_compile_options(-ffp-contract=off)

include(GNUInstallDirs)
add_subdirectory(runtime)
add_subdirectory(streaming)
if(NOT ANIMZ_RUNTIME_ONLY)
  find_package(glm REQUIRED)
  find_package(TinyGLTF REQUIRED)
  find_package(Threads REQUIRED)
  add_subdirectory(compression)
  add_subdirectory(tools)
  add_subdirectory(assets)
  if(ANIMZ_BUILD_VIEWER)
    add_subdirectory(sample_viewer)
  endif()
  if(ANIMZ_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
  if(ANIMZ_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()

# The CMake package an engine finds with find_package(animz).
include(CMakePackageConfigHelpers)
install(EXPORT animzTargets NAMESPACE animz:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/animz)
configure_package_config_file(cmake/animzConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/animzConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/animz)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/animzConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/animzConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/animzConfigVersion.cmake
  cmake/animzClips.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/animz)
