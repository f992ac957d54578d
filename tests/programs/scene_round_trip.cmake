# A scene written with --write-scene and read back with --scene runs the same scene: run A with
# flags writes the file, run B with only the file (and --json) must print the same JSON, the
# effective scene included, but for the fields that time the run.
#
#   cmake -DRUNNER=path/to/granlayer-hard "-DFLAGS=--n;300;--density;0.7" -DWORK_DIR=dir
#     -P scene_round_trip.cmake
cmake_minimum_required(VERSION 3.20)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(scene "${WORK_DIR}/scene.toml")

function(run_json result)
  execute_process(COMMAND "${RUNNER}" ${ARGN} --json RESULT_VARIABLE code OUTPUT_VARIABLE out
    ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${RUNNER} ${ARGN} --json: exit ${code}\n${out}\n${err}")
  endif()
  # The speed of the machine is no part of the scene.
  string(REGEX REPLACE "\"(wall_seconds[a-z_]*|[a-z_]*per_second[a-z_]*)\": [^,}]*" "\"\\1\": T" out "${out}")
  set(${result} "${out}" PARENT_SCOPE)
endfunction()

run_json(from_flags ${FLAGS} --write-scene "${scene}")
if(NOT EXISTS "${scene}")
  message(FATAL_ERROR "--write-scene wrote no ${scene}")
endif()
file(READ "${scene}" text)
message(STATUS "${scene}:\n${text}")
run_json(from_file --scene "${scene}")
if(NOT from_flags STREQUAL from_file)
  message(FATAL_ERROR "the scene read back ran differently:\n${from_flags}\n---\n${from_file}")
endif()
if(NOT from_file MATCHES "\"scene\": \"[^\"]")
  message(FATAL_ERROR "no effective scene in the JSON:\n${from_file}")
endif()
message(STATUS "same JSON from the flags and from ${scene}")
