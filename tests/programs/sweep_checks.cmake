# granlayer-sweep as a user meets it: a sweep cut short and restarted, a point that fails among
# others that do not, and a sweep split into shards whose files are fitted together.
#
#   cmake -DSWEEP=path/to/granlayer-sweep -DWORK_DIR=dir -P sweep_checks.cmake
cmake_minimum_required(VERSION 3.20)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(small --l 10 --equilibrate-per-sphere 20 --collisions-per-sphere 100 --jobs 2)

include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

# 1. A whole sweep, then the same sweep cut short by a kill in the middle of its last line.
set(whole "${WORK_DIR}/whole.csv")
run_command("${SWEEP}" --density 0.6:0.72:0.04 ${small} --out "${whole}" --no-fit EXPECT_EXIT 0 OUTPUT log)
file(STRINGS "${whole}" lines)
list(LENGTH lines count)
if(NOT count EQUAL 5)
  message(FATAL_ERROR "expected a header and 4 rows in ${whole}, found ${count} lines")
endif()
file(READ "${whole}" text)
string(LENGTH "${text}" length)
math(EXPR cut "${length} - 40")
string(SUBSTRING "${text}" 0 ${cut} text)
set(cut_file "${WORK_DIR}/cut.csv")
file(WRITE "${cut_file}" "${text}")
run_command("${SWEEP}" --density 0.6:0.72:0.04 ${small} --out "${cut_file}" --no-fit EXPECT_EXIT 0 OUTPUT log)
if(NOT log MATCHES "cut short" OR NOT log MATCHES "3 of them already done")
  message(FATAL_ERROR "the restart did not report the cut line and the 3 points done:\n${log}")
endif()
physics_rows("${whole}" expected)
physics_rows("${cut_file}" restarted)
if(NOT expected STREQUAL restarted)
  message(FATAL_ERROR "the restarted sweep differs from the whole one:\n${expected}\n---\n${restarted}")
endif()
# Run again: nothing left to do, nothing appended.
run_command("${SWEEP}" --density 0.6:0.72:0.04 ${small} --out "${cut_file}" --no-fit EXPECT_EXIT 0 OUTPUT log)
file(STRINGS "${cut_file}" lines)
list(LENGTH lines count)
if(NOT log MATCHES "4 of them already done" OR NOT count EQUAL 5)
  message(FATAL_ERROR "a finished sweep ran again (${count} lines):\n${log}")
endif()

# 2. A point that fails at run time (no layered lattice holds ρ = 1.15 in this box) is reported;
# the others run and are written; the exit code says something failed.
set(failing "${WORK_DIR}/failing.csv")
run_command("${SWEEP}" --density 0.6,1.15,0.7 ${small} --out "${failing}" --no-fit EXPECT_EXIT 3 OUTPUT log)
file(STRINGS "${failing}" lines)
list(LENGTH lines count)
if(NOT count EQUAL 3 OR NOT log MATCHES "density=1.15 [^\n]*FAILED: [^\n]*lattice_placement"
   OR NOT log MATCHES "points that failed: 1 ")
  message(FATAL_ERROR "expected 2 rows and one reported failure (${count} lines):\n${log}")
endif()

# 3. Two shards make the whole sweep: same points, same numbers, and --fit-only reads them
# together (four densities: too few for a window, which it says).
run_command("${SWEEP}" --density 0.6:0.72:0.04 ${small} --shard 0/2 --out "${WORK_DIR}/shard0.csv" --no-fit EXPECT_EXIT 0 OUTPUT log)
run_command("${SWEEP}" --density 0.6:0.72:0.04 ${small} --shard 1/2 --out "${WORK_DIR}/shard1.csv" --no-fit EXPECT_EXIT 0 OUTPUT log)
physics_rows("${WORK_DIR}/shard0.csv" rows0)
physics_rows("${WORK_DIR}/shard1.csv" rows1)
list(LENGTH rows0 count0)
list(LENGTH rows1 count1)
list(REMOVE_DUPLICATES rows0)  # the header
list(APPEND rows0 ${rows1})
list(REMOVE_DUPLICATES rows0)
list(SORT rows0)
if(NOT count0 EQUAL 3 OR NOT count1 EQUAL 3 OR NOT rows0 STREQUAL expected)
  message(FATAL_ERROR "the shards (${count0}, ${count1} lines) do not make the whole sweep")
endif()
run_command("${SWEEP}" --fit-only "${WORK_DIR}/shard0.csv" "${WORK_DIR}/shard1.csv" EXPECT_EXIT 0 OUTPUT log)
if(NOT log MATCHES "\\(4 densities\\)\n  Psi8 rises +no fit: [^\n]*'x'")
  message(FATAL_ERROR "--fit-only of the two shards:\n${log}")
endif()
message(STATUS "granlayer-sweep: restart, failure and shards behave")
