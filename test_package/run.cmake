# Run by ctest: installs granlayer into a scratch prefix (MODE=find_package) or points at the
# source tree (MODE=add_subdirectory), then configures, builds and runs test_package/.
foreach(var SOURCE_DIR BINARY_DIR WORK_DIR MODE GENERATOR CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake needs -D${var}=...")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "failed (${code}): ${command}")
  endif()
endfunction()

set(configure_args -S "${SOURCE_DIR}/test_package" -B "${build}" -G "${GENERATOR}"
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release)
if(MODE STREQUAL "find_package")
  run("${CMAKE_COMMAND}" --install "${BINARY_DIR}" --prefix "${prefix}")
  if(NOT EXISTS "${prefix}/share/cmake/granlayer/granlayerConfigVersion.cmake")
    message(FATAL_ERROR "install did not write granlayerConfigVersion.cmake")
  endif()
  list(APPEND configure_args -DGRANLAYER_CONSUME=find_package "-DCMAKE_PREFIX_PATH=${prefix}")
else()
  list(APPEND configure_args -DGRANLAYER_CONSUME=add_subdirectory
    "-DGRANLAYER_SOURCE_DIR=${SOURCE_DIR}")
endif()
run("${CMAKE_COMMAND}" ${configure_args})
run("${CMAKE_COMMAND}" --build "${build}")
run("${build}/consumer")
