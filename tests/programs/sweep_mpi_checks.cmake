# granlayer-sweep under MPI: two ranks give the rows one process gives, and the rows a dead job
# left in a part file are recovered rather than run again.
#
#   cmake -DSWEEP=... -DMPIEXEC="mpiexec;-n;2;..." -DWORK_DIR=dir -P sweep_mpi_checks.cmake
cmake_minimum_required(VERSION 3.20)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(points --l 10 --density 0.6:0.76:0.04 --equilibrate-per-sphere 20 --collisions-per-sphere 100 --no-fit)

include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

run_command("${SWEEP}" ${points} --out "${WORK_DIR}/one.csv" OUTPUT log)
run_command(${MPIEXEC} "${SWEEP}" ${points} --out "${WORK_DIR}/two.csv" OUTPUT log)
if(NOT log MATCHES "5 to run on 2 ranks" OR NOT log MATCHES "\\[rank 1\\]: \\[2/2\\]")
  message(FATAL_ERROR "two ranks did not share the 5 points:\n${log}")
endif()
physics_rows("${WORK_DIR}/one.csv" expected)
physics_rows("${WORK_DIR}/two.csv" got)
if(NOT got STREQUAL expected)
  message(FATAL_ERROR "two ranks wrote other rows than one process:\n${expected}\n---\n${got}")
endif()
file(GLOB parts "${WORK_DIR}/two.csv.part*")
if(parts)
  message(FATAL_ERROR "part files left behind: ${parts}")
endif()

# A job that died left the header and one finished row in rank 1's part file.
file(STRINGS "${WORK_DIR}/one.csv" lines)
list(GET lines 0 header)
list(GET lines 2 row)
file(WRITE "${WORK_DIR}/three.csv.part1" "${header}\n${row}\n")
run_command(${MPIEXEC} "${SWEEP}" ${points} --out "${WORK_DIR}/three.csv" OUTPUT log)
if(NOT log MATCHES "1 rows recovered" OR NOT log MATCHES "1 already done, 4 to run")
  message(FATAL_ERROR "the part file's row was not recovered:\n${log}")
endif()
physics_rows("${WORK_DIR}/three.csv" got)
if(NOT got STREQUAL expected)
  message(FATAL_ERROR "recovered sweep differs:\n${expected}\n---\n${got}")
endif()
message(STATUS "granlayer-sweep under MPI: shares points and recovers part files")
