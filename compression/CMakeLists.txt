# The offline side (namespace animz::offline), in two libraries:
# - animz::codec: the clip model, the error metric, the compressor and writer, the task pool and whole-file
#   reading/writing. No third-party dependency (the C++ standard library and threads).
# - animz::interchange: importers and exporters for glTF (tinygltf, glm), BVH and ACL's .acl.sjson.
# animz::compression links both, for consumers that want the whole offline side.
set(ANIMZ_COMPRESSION_INCLUDE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(animz_codec
  src/clip.cpp
  src/additive.cpp
  src/error.cpp
  src/metric.cpp
  src/compress.cpp
  src/task_pool.cpp
  src/block_encoder.cpp
  src/rate_search.cpp
  src/writer.cpp
  src/scalar_encoder.cpp
  src/file_io.cpp
)
add_library(animz::codec ALIAS animz_codec)
set_target_properties(animz_codec PROPERTIES EXPORT_NAME codec OUTPUT_NAME animz_codec)
target_include_directories(animz_codec PUBLIC ${ANIMZ_COMPRESSION_INCLUDE})
target_link_libraries(animz_codec
  PUBLIC animz::runtime
  PRIVATE Threads::Threads $<BUILD_INTERFACE:animz_warnings>)

add_library(animz_interchange
  src/import.cpp
  src/import_acl_sjson.cpp
  src/import_bvh.cpp
  src/import_gltf.cpp
  src/export_acl_sjson.cpp
  src/export_gltf.cpp
  src/export_gltf_into.cpp
)
add_library(animz::interchange ALIAS animz_interchange)
set_target_properties(animz_interchange PROPERTIES EXPORT_NAME interchange OUTPUT_NAME animz_interchange)
target_include_directories(animz_interchange PUBLIC ${ANIMZ_COMPRESSION_INCLUDE})
target_link_libraries(animz_interchange
  PUBLIC animz::codec
  PRIVATE glm::glm TinyGLTF::TinyGLTF $<BUILD_INTERFACE:animz_warnings>)

add_library(animz_compression INTERFACE)
add_library(animz::compression ALIAS animz_compression)
set_target_properties(animz_compression PROPERTIES EXPORT_NAME compression)
target_link_libraries(animz_compression INTERFACE animz::codec animz::interchange)

install(TARGETS animz_codec animz_interchange animz_compression EXPORT animzTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
