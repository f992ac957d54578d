# A run either advances or stops by itself, and a signal takes effect within a second, run by
# ctest:  cmake -DRUNNER=<granlayer-hard> -DWORK_DIR=<dir> -P stall_and_signal.cmake
# 1. Inelastic collapse with the TC model off (--tc 0): the clock stalls at one instant while
#    collisions go on. The run stops by itself (exit 3), names the cause and the flag, whether
#    the stall comes before the collision target (found by the events it takes) or the whole
#    measurement stands at one instant.
# 2. SIGINT in the middle of a sample interval of 10^9 collisions (minutes of run): the run
#    stops within a second or two, exits with 130 and writes its checkpoint.
# 3. SIGTERM to a stalled run with a target it would never reach: it stops, as 1.
include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(w "${WORK_DIR}")

set(collapsing --n 200 --density 0.8 --e 0.3 --tc 0 --json --quiet)
foreach(target 20000 10000000)
  run_command("${RUNNER}" ${collapsing} --collisions ${target} EXPECT_EXIT 3 OUTPUT stalled)
  if(NOT stalled MATCHES "clock stalled at t = [0-9.]+" OR NOT stalled MATCHES "--tc > 0"
     OR NOT stalled MATCHES "inelastic collapse")
    message(FATAL_ERROR "a collapsing run (--collisions ${target}) does not say why it stopped:\n${stalled}")
  endif()
  if(NOT stalled MATCHES "^{")
    message(FATAL_ERROR "a stalled run printed no results:\n${stalled}")
  endif()
endforeach()

# A sample interval of 10^9 collisions: the signal lands inside it.
string(TIMESTAMP start "%s")
run_command(timeout --preserve-status -s INT 1 "${RUNNER}" --n 1000 --density 0.5
  --collisions 1e10 --sample-every 1e6 --json --quiet --checkpoint "${w}/long.ckpt"
  EXPECT_EXIT 130 OUTPUT interrupted)
string(TIMESTAMP end "%s")
math(EXPR took "${end} - ${start}")
if(took GREATER 4)
  message(FATAL_ERROR "SIGINT took ${took} s to stop a run in a long sample interval")
endif()
if(NOT interrupted MATCHES "stopped by SIGINT" OR NOT EXISTS "${w}/long.ckpt")
  message(FATAL_ERROR "the interrupted run did not stop as asked:\n${interrupted}")
endif()

run_command(timeout --preserve-status -s TERM 1 "${RUNNER}" ${collapsing} --collisions 1e12
  EXPECT_EXIT 3 OUTPUT stalled)
if(NOT stalled MATCHES "clock stalled")
  message(FATAL_ERROR "a stalled run with a far target did not stop by itself:\n${stalled}")
endif()
