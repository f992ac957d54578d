# Helpers of the granlayer-sweep checks: running a command that must end with a given exit code,
# and a sweep file's rows compared across runs.

# run_command(COMMAND... [EXPECT_EXIT code] [OUTPUT var]): runs COMMAND, fails unless it exits
# with `code` (default 0), and puts its standard output and error, joined, in `var`.
function(run_command)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "EXPECT_EXIT;OUTPUT" "")
  if(NOT DEFINED arg_EXPECT_EXIT)
    set(arg_EXPECT_EXIT 0)
  endif()
  execute_process(COMMAND ${arg_UNPARSED_ARGUMENTS} RESULT_VARIABLE code OUTPUT_VARIABLE out
    ERROR_VARIABLE err)
  if(NOT code EQUAL arg_EXPECT_EXIT)
    message(FATAL_ERROR "${arg_UNPARSED_ARGUMENTS}: exit ${code}, expected ${arg_EXPECT_EXIT}\n"
      "${out}\n${err}")
  endif()
  if(arg_OUTPUT)
    set(${arg_OUTPUT} "${out}${err}" PARENT_SCOPE)
  endif()
endfunction()

# The rows of a sweep file without the columns that depend on the machine's speed
# (wall_seconds and collisions_per_second are the 30th and 31st), sorted.
function(physics_rows file result)
  file(STRINGS "${file}" lines)
  set(rows "")
  foreach(line IN LISTS lines)
    string(REPLACE "," ";" fields "${line}")
    list(REMOVE_AT fields 29 30)
    list(JOIN fields "," line)
    list(APPEND rows "${line}")
  endforeach()
  list(SORT rows)
  set(${result} "${rows}" PARENT_SCOPE)
endfunction()
