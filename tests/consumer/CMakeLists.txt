# A stand-in for an engine that uses an installed animz: it sees only what `cmake --install` put in the prefix.
# tests/consumer_test.cmake configures, builds and runs it.
cmake_minimum_required(VERSION 3.20)
project(animz_consumer LANGUAGES CXX)

find_package(animz REQUIRED)
message(STATUS "animz ${animz_VERSION} from ${animz_DIR}")

add_executable(runtime_consumer runtime_consumer.cpp)
target_link_libraries(runtime_consumer PRIVATE animz::runtime)

# Every build exports the streaming library; it needs the threads library found again by the package config.
add_executable(streaming_consumer streaming_consumer.cpp)
target_link_libraries(streaming_consumer PRIVATE animz::streaming)

# The compression library is exported only by full builds; its private dependencies (glm, TinyGLTF) must be
# found again through the package config, which this checks.
if(TARGET animz::compression)
  add_executable(compression_consumer compression_consumer.cpp)
  target_link_libraries(compression_consumer PRIVATE animz::compression)
  # The codec alone (clip model, metric, compressor): no importer, so nothing of glm or TinyGLTF.
  add_executable(codec_consumer compression_consumer.cpp)
  target_link_libraries(codec_consumer PRIVATE animz::codec)
endif()
