# animz::compression: importers, the clip model, the error metric and the codec (offline).
add_library(animz_compression
  src/clip.cpp
  src/error.cpp
  src/metric.cpp
  src/import.cpp
  src/import_acl_sjson.cpp
  src/import_bvh.cpp
  src/import_gltf.cpp
  src/compress.cpp
  src/task_pool.cpp
  src/block_encoder.cpp
  src/rate_search.cpp
  src/writer.cpp
  src/file_io.cpp
  src/export_acl_sjson.cpp
  src/export_gltf.cpp
)
add_library(animz::compression ALIAS animz_compression)
set_target_properties(animz_compression PROPERTIES EXPORT_NAME compression OUTPUT_NAME animz_compression)
target_include_directories(animz_compression PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(animz_compression
  PUBLIC animz::runtime
  PRIVATE glm::glm TinyGLTF::TinyGLTF Threads::Threads $<BUILD_INTERFACE:animz_warnings>)
install(TARGETS animz_compression EXPORT animzTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
