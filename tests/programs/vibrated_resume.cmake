# A vibrated hard-sphere run (granlayer-hard --forcing vibrated) stopped half-way and resumed for
# the rest ends in the uninterrupted run's state and trajectory, byte for byte: the plates'
# phase, the probe and the time-averaged temperatures are in the checkpoint. With ROUGH (the
# flags of rough spheres), the spins too, and the frames carry them (OVITO's `omega`). Run by
# ctest:
#   cmake -DRUNNER=<granlayer-hard> -DWORK_DIR=<dir> [-DROUGH=<flags>] -P vibrated_resume.cmake
include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(w "${WORK_DIR}")
set(scene --forcing vibrated --n 400 --density 0.6 --e 0.869 --e-wall 0.905 --settle 0.02 ${ROUGH})
set(collisions 60000)

run_command("${RUNNER}" ${scene} --collisions ${collisions} --json --quiet
  --checkpoint "${w}/reference.ckpt" --trajectory "${w}/reference.xyz" --every 7000
  --fields "${w}/reference.csv" --bin 2 OUTPUT reference_json)
run_command("${RUNNER}" ${scene} --bin 2 --collisions 30000 --json --quiet
  --checkpoint "${w}/half.ckpt" --trajectory "${w}/halves.xyz" --every 7000 OUTPUT half_json)
string(JSON done GET "${half_json}" collisions)
math(EXPR rest "${collisions} - ${done}")
run_command("${RUNNER}" --resume "${w}/half.ckpt" --collisions ${rest} --json --quiet
  --checkpoint "${w}/resumed.ckpt" --trajectory "${w}/halves.xyz" --every 7000
  --fields "${w}/resumed.csv" OUTPUT resumed_json)
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${w}/reference.ckpt" "${w}/resumed.ckpt"
  RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "half a vibrated run resumed for the rest does not end in the whole run's state")
endif()
# The maps too: a 10 x 10 grid of bins of at most 2 sigma over the 19.5-sigma box, granlayer-soft's columns.
execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${w}/reference.csv" "${w}/resumed.csv"
  RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "half a vibrated run resumed for the rest writes other --fields maps")
endif()
file(STRINGS "${w}/reference.csv" map)
list(LENGTH map rows)
list(GET map 0 header)
if(NOT rows EQUAL 101 OR NOT header STREQUAL "x,y,number_density,temperature_horizontal,psi8,power_in")
  message(FATAL_ERROR "the --fields map has ${rows} lines, header '${header}'")
endif()
# The frames' headers name the run's own --collisions; everything else must agree.
file(READ "${w}/reference.xyz" reference)
file(READ "${w}/halves.xyz" halves)
string(REGEX REPLACE " collisions=[0-9]+" "" reference "${reference}")
string(REGEX REPLACE " collisions=[0-9]+" "" halves "${halves}")
if(NOT reference STREQUAL halves)
  message(FATAL_ERROR "half a vibrated run resumed for the rest writes another trajectory")
endif()
if(NOT resumed_json MATCHES "\"temperature_horizontal_si\": [0-9]")
  message(FATAL_ERROR "the resumed vibrated run reports no temperature:\n${resumed_json}")
endif()
if(ROUGH)
  if(NOT reference MATCHES "Properties=species:S:1:pos:R:3:velo:R:3:omega:R:3:")
    message(FATAL_ERROR "the rough run's frames carry no angular velocities (omega)")
  endif()
  if(NOT resumed_json MATCHES "\"temperature_rotational_si\": [0-9]")
    message(FATAL_ERROR "the resumed rough run reports no rotational temperature:\n${resumed_json}")
  endif()
endif()
