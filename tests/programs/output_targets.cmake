# What granlayer-hard writes, wherever it is told to, and what it says when a write fails. Run by
# ctest (runner.hard.output_targets):
#   cmake -DRUNNER=<granlayer-hard> -DWORK_DIR=<dir> -P output_targets.cmake
# - a checkpoint to a device is written through it: /dev/null takes it, /dev/full refuses it,
#   and both stay the device nodes they were (the atomic rename would replace them);
# - a checkpoint to a symbolic link writes the file it names and leaves the link a link;
# - a stale PATH.partial from a killed write is overwritten and gone afterwards;
# - results go out before a failed checkpoint is reported (exit 4), and a failed write to
#   standard output is an error (exit 4), not a success;
# - a run that cannot do what it was asked (one sphere at rest: no collision) prints valid JSON,
#   its non-finite numbers as null and named, and exits 3.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(w "${WORK_DIR}")
set(scene --n 100 --density 0.5 --collisions 500 --json --quiet)

function(expect_device path)
  execute_process(COMMAND test -c "${path}" RESULT_VARIABLE not_device)
  if(not_device)
    message(FATAL_ERROR "${path} is no longer a character device")
  endif()
endfunction()

execute_process(COMMAND "${RUNNER}" ${scene} --checkpoint /dev/null RESULT_VARIABLE code
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "a checkpoint to /dev/null: exit ${code}\n${err}")
endif()
expect_device(/dev/null)

execute_process(COMMAND "${RUNNER}" ${scene} --checkpoint /dev/full RESULT_VARIABLE code
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 4 OR NOT out MATCHES "^{\"n\": 100, " OR NOT err MATCHES "checkpoint was not written")
  message(FATAL_ERROR "a checkpoint to /dev/full: exit ${code} (4 expected), results first:\n${out}\n${err}")
endif()
expect_device(/dev/full)

file(WRITE "${w}/real.ckpt" "old")
file(CREATE_LINK "${w}/real.ckpt" "${w}/link.ckpt" SYMBOLIC)
file(WRITE "${w}/stale.ckpt.partial" "left by a killed write")
execute_process(COMMAND "${RUNNER}" ${scene} --checkpoint "${w}/link.ckpt" RESULT_VARIABLE code1
  OUTPUT_QUIET)
execute_process(COMMAND "${RUNNER}" ${scene} --checkpoint "${w}/stale.ckpt" RESULT_VARIABLE code2
  OUTPUT_QUIET)
if(NOT code1 EQUAL 0 OR NOT code2 EQUAL 0)
  message(FATAL_ERROR "checkpoints through a link and over a stale .partial: exit ${code1}, ${code2}")
endif()
if(NOT IS_SYMLINK "${w}/link.ckpt")
  message(FATAL_ERROR "the checkpoint replaced the link link.ckpt with a file")
endif()
foreach(file real.ckpt stale.ckpt)
  file(STRINGS "${w}/${file}" first LIMIT_COUNT 1)
  if(NOT first MATCHES "^granlayer checkpoint")
    message(FATAL_ERROR "${file} holds no checkpoint: '${first}'")
  endif()
endforeach()
if(EXISTS "${w}/stale.ckpt.partial")
  message(FATAL_ERROR "the stale stale.ckpt.partial is still there")
endif()

execute_process(COMMAND "${RUNNER}" ${scene} OUTPUT_FILE /dev/full RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code EQUAL 4 OR NOT err MATCHES "writing the results to standard output failed")
  message(FATAL_ERROR "results written to /dev/full: exit ${code} (4 expected)\n${err}")
endif()
expect_device(/dev/full)

execute_process(COMMAND "${RUNNER}" --n 1 --density 0.01 --json RESULT_VARIABLE code
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(JSON drift ERROR_VARIABLE invalid TYPE "${out}" energy_relative_drift)
if(invalid)
  message(FATAL_ERROR "one sphere at rest: the JSON does not parse (${invalid}):\n${out}")
endif()
string(JSON named GET "${out}" not_finite 0)
if(NOT code EQUAL 3 OR NOT drift STREQUAL "NULL" OR NOT named STREQUAL "energy_relative_drift" OR
   NOT err MATCHES "measured 0 of 100 collisions")
  message(FATAL_ERROR "one sphere at rest: exit ${code} (3 expected), drift ${drift}, not_finite "
                      "${named}\n${err}")
endif()
message(STATUS "devices written through, links followed, stale parts replaced, failures reported")
