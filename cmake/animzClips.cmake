# animz_add_clips: compresses a clip library as part of a CMake build. Shipped in the animz package
# (find_package(animz) includes it when the animz tool is installed); docs/cli.md, "Asset pipelines".
#
#   animz_add_clips(TARGET name SOURCES file... OUTPUT_DIR dir [THRESHOLD mm] [OPTIONS arg...])
#
# One build command per source file: `animz compress SOURCE -o OUTPUT_DIR -j 1 --quiet [--threshold MM]
# OPTIONS...`, whose outputs (OUTPUT_DIR/<stem>_<clip>.animz, or <stem>.animz: naming.h's folder rule) are
# declared, so Ninja or Make run the commands in parallel and rebuild only the clips of a source that changed
# (or of every source when the animz tool changed). The outputs are listed at configure time with
# `animz compress --dry-run`: a source that gains or loses clips needs cmake to run again. Each command reads
# one file and writes known files, with the same bytes on any machine and any -j, so a distributed build
# (remote execution, shared caches) runs it as it runs a compiler. A target `name` builds them all.
function(animz_add_clips)
  cmake_parse_arguments(ARG "" "TARGET;OUTPUT_DIR;THRESHOLD" "SOURCES;OPTIONS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_SOURCES OR NOT ARG_OUTPUT_DIR)
    message(FATAL_ERROR "animz_add_clips: TARGET, SOURCES and OUTPUT_DIR are required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "animz_add_clips: unknown arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET animz::animz)
    message(FATAL_ERROR "animz_add_clips: the animz tool (animz::animz) is not in this animz package")
  endif()
  get_target_property(animz_exe animz::animz LOCATION)
  set(options ${ARG_OPTIONS})
  if(ARG_THRESHOLD)
    list(APPEND options --threshold ${ARG_THRESHOLD})
  endif()
  get_filename_component(out_dir "${ARG_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  set(all_outputs)
  foreach(source IN LISTS ARG_SOURCES)
    get_filename_component(source_path "${source}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    execute_process(COMMAND "${animz_exe}" compress "${source_path}" -o "${out_dir}/" ${options} --dry-run
      OUTPUT_VARIABLE listed ERROR_VARIABLE errors RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "animz_add_clips: ${source}: ${errors}")
    endif()
    string(STRIP "${listed}" listed)
    string(REPLACE "\n" ";" outputs "${listed}")
    foreach(output IN LISTS outputs)
      if(output IN_LIST all_outputs)
        message(FATAL_ERROR "animz_add_clips: two sources write ${output}: rename one or give each its own OUTPUT_DIR")
      endif()
    endforeach()
    list(APPEND all_outputs ${outputs})
    add_custom_command(OUTPUT ${outputs}
      COMMAND "${animz_exe}" compress "${source_path}" -o "${out_dir}/" -j 1 --quiet ${options}
      DEPENDS "${source_path}" "${animz_exe}"
      COMMENT "animz compress ${source}"
      VERBATIM)
  endforeach()
  add_custom_target(${ARG_TARGET} ALL DEPENDS ${all_outputs})
  set_property(TARGET ${ARG_TARGET} PROPERTY ANIMZ_OUTPUTS "${all_outputs}")
endfunction()
