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
animz_test(assets_test assets_test.cpp LIBS animz::compression animz_assets)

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
