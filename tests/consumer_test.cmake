# cmake -DBUILD_DIR=... -DWORK_DIR=... -DSOURCE_DIR=... -DCXX_COMPILER=... [-DCONFIG=...] [-DCXX_FLAGS=...]
#       [-DEXPECT_COMPRESSION=OFF] -P consumer_test.cmake
# Installs the build into WORK_DIR/prefix, then configures, builds and runs tests/consumer against it alone.
# It runs as a ctest after the whole build, since `cmake --install` needs every installed target built.
foreach(var BUILD_DIR WORK_DIR SOURCE_DIR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${what} failed (${rc}): ${ARGN}")
  endif()
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/build)
file(REMOVE_RECURSE ${WORK_DIR})
set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} ${config_args})

# Point find_package at this prefix's config only, so that an animz installed elsewhere (/usr/local) cannot
# stand in for it.
file(GLOB_RECURSE config ${prefix}/animzConfig.cmake)
list(LENGTH config n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "consumer test: expected one animzConfig.cmake under ${prefix}, found: ${config}")
endif()
get_filename_component(animz_dir ${config} DIRECTORY)
foreach(header animz/runtime/transform.h animz/runtime/clip_view.h)
  if(NOT EXISTS ${prefix}/include/${header})
    message(FATAL_ERROR "consumer test: ${header} was not installed")
  endif()
endforeach()

set(build_type Release)
if(CONFIG)
  set(build_type ${CONFIG})
endif()
run("configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/consumer -B ${build} -Danimz_DIR=${animz_dir}
    -DCMAKE_BUILD_TYPE=${build_type} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
run("build" ${CMAKE_COMMAND} --build ${build} ${config_args})

foreach(exe runtime_consumer streaming_consumer compression_consumer codec_consumer)
  if(EXISTS ${build}/${exe})
    run("${exe}" ${build}/${exe})
  endif()
endforeach()
# A full build must export animz::compression; a runtime-only one (EXPECT_COMPRESSION=OFF) must not.
if(NOT DEFINED EXPECT_COMPRESSION)
  set(EXPECT_COMPRESSION ON)
endif()
if(EXPECT_COMPRESSION AND NOT EXISTS ${build}/compression_consumer)
  message(FATAL_ERROR "consumer test: the installed package has no animz::compression")
elseif(NOT EXPECT_COMPRESSION AND EXISTS ${build}/compression_consumer)
  message(FATAL_ERROR "consumer test: a runtime-only install exports animz::compression")
endif()
message(STATUS "consumer test: passed against ${prefix}")
