# animz::runtime: decodes and samples compressed clips. The C++ standard library is its only dependency.
add_library(animz_runtime
  src/checksum.cpp
  src/clip_view.cpp
  src/inspect.cpp
  src/block_decoder.cpp
  src/block_kernels.cpp
  src/block_kernels_avx2.cpp
  src/lane_layout.cpp
  src/sampler.cpp
  src/clip_sampler.cpp
  src/matrix.cpp
  src/additive.cpp
  src/scalar_tracks.cpp
)
add_library(animz::runtime ALIAS animz_runtime)
set_target_properties(animz_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME animz_runtime)
target_include_directories(animz_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(animz_runtime PUBLIC cxx_std_20)
target_link_libraries(animz_runtime PRIVATE $<BUILD_INTERFACE:animz_warnings>)
install(TARGETS animz_runtime EXPORT animzTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
