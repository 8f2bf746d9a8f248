# animz: the command-line tool. Each command is one tools/cmd_<name>.cpp, found by the glob so that adding a
# command touches no CMake file (CONFIGURE_DEPENDS re-runs the glob when a file appears).

# The one argument parser (cli.h over CLI11), shared with animz-view and the benchmarks.
find_path(ANIMZ_CLI11_INCLUDE_DIR CLI/CLI.hpp)
if(NOT ANIMZ_CLI11_INCLUDE_DIR)
  message(FATAL_ERROR "CLI11 not found: apt-get install libcli11-dev (scripts/setup.sh installs it)")
endif()
add_library(animz_cli_parser STATIC cli.cpp naming.cpp)
target_include_directories(animz_cli_parser PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${ANIMZ_CLI11_INCLUDE_DIR})
target_compile_definitions(animz_cli_parser PRIVATE ANIMZ_VERSION="${PROJECT_VERSION}")
target_link_libraries(animz_cli_parser PRIVATE animz_warnings)

find_package(nlohmann_json 3 REQUIRED)
file(GLOB ANIMZ_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(animz main.cpp toolkit.cpp ${ANIMZ_CLI_COMMANDS})
target_link_libraries(animz PRIVATE animz_cli_parser animz::compression animz::runtime animz::streaming
  nlohmann_json::nlohmann_json animz_warnings)
# Exported as animz::animz, for animz_add_clips (cmake/animzClips.cmake).
install(TARGETS animz EXPORT animzTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# animz-plot: the pictures of docs/cli.md from animz's JSON output (stb for the PNG and the labels); not installed.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ANIMZ_PLOT_STB QUIET IMPORTED_TARGET stb)
endif()
if(ANIMZ_PLOT_STB_FOUND)
  add_executable(animz-plot plot.cpp)
  target_link_libraries(animz-plot PRIVATE animz_cli_parser nlohmann_json::nlohmann_json PkgConfig::ANIMZ_PLOT_STB
    animz_warnings)
endif()
