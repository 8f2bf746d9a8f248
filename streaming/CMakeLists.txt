# animz::streaming: plays compressed clips from memory, a memory-mapped file or background reads, through a ring
# of decoded blocks per player served by one shared streamer (an I/O thread and decode workers).
# Depends on animz::runtime and the OS threads library only.
find_package(Threads REQUIRED)
add_library(animz_streaming
  src/source.cpp
  src/streamer.cpp
  src/player.cpp
)
add_library(animz::streaming ALIAS animz_streaming)
set_target_properties(animz_streaming PROPERTIES EXPORT_NAME streaming OUTPUT_NAME animz_streaming)
target_include_directories(animz_streaming PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(animz_streaming PUBLIC cxx_std_20)
target_link_libraries(animz_streaming
  PUBLIC animz::runtime Threads::Threads
  PRIVATE $<BUILD_INTERFACE:animz_warnings>)
install(TARGETS animz_streaming EXPORT animzTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
