# animz: the command-line tool. Each command is one tools/cmd_<name>.cpp, found by the glob so that adding a
# command touches no CMake file (CONFIGURE_DEPENDS re-runs the glob when a file appears).
file(GLOB ANIMZ_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(animz main.cpp export.cpp ${ANIMZ_CLI_COMMANDS})
target_link_libraries(animz PRIVATE animz::compression animz::runtime animz_warnings)
target_link_libraries(animz PRIVATE animz::streaming)
install(TARGETS animz RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
