# Checkpoint, interrupt and resume of a runner (granlayer-hard or granlayer-soft), run by ctest:
#   cmake -DRUNNER=<program> -DKIND=hard|soft -DOTHER_RUNNER=<the other> -DWORK_DIR=<dir>
#         [-DSCENE_FLAGS="<more scene flags>"] -P checkpoint_checks.cmake
# 1. A reference run to its end writes its final checkpoint.
# 2. The same run, interrupted by SIGINT after a second, exits with 130, writes a checkpoint and
#    says how to resume; the resumed run ends in a checkpoint byte-identical to the reference's,
#    with the same trajectory file (granlayer-hard) or --fields map (granlayer-soft).
# 3. Killed by SIGKILL after periodic checkpoints, resumed: the same end, the same trajectory.
# 4. (hard) A run of half the collisions, resumed with --collisions for the rest, ends there too.
# 5. Damaged, foreign and contradictory resumptions are refused with the reason named.
include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

# Fails with `why` unless files `a` and `b` hold the same bytes.
function(require_same_files a b why)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${a}" "${b}" RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "${why} (${a} and ${b} differ)")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(w "${WORK_DIR}")

# Scenes that run for several seconds here, so that the interrupt lands mid-run.
if(KIND STREQUAL "hard")
  set(collisions 3000000)
  # Samples 300 000 collisions apart: the interrupt lands inside an interval, which the resumed
  # run continues.
  set(scene_without_length --n 500 --density 0.72 --e 0.95 --forcing global-kick --sample-every 600)
  set(scene ${scene_without_length} --collisions ${collisions})
  # The resumed run continues the interrupted run's trajectory file.
  set(outputs_ref --trajectory "${w}/reference.xyz" --every 250000)
  set(outputs_int --trajectory "${w}/interrupted.xyz" --every 250000)
  set(outputs_res ${outputs_int})
else()
  separate_arguments(scene_flags UNIX_COMMAND "${SCENE_FLAGS}")
  # Snapshots half a second apart (35 000 steps, several pieces): the interrupt lands inside
  # an interval, which the resumed run finishes.
  set(scene --n 1000 --l 32 --time 4 --settle 0.1 --sample-every 0.5 ${scene_flags})
  set(outputs_ref --fields "${w}/reference.csv" --trajectory "${w}/reference.xyz")
  set(outputs_int --fields "${w}/interrupted.csv" --trajectory "${w}/interrupted.xyz")
  set(outputs_res --fields "${w}/resumed.csv" --trajectory "${w}/interrupted.xyz")
endif()

run_command("${RUNNER}" ${scene} --json --quiet --checkpoint "${w}/reference.ckpt" ${outputs_ref}
  OUTPUT reference)

# SIGINT after one second, between samples.
run_command(timeout --preserve-status -s INT 1 "${RUNNER}" ${scene} --json --quiet
  --checkpoint "${w}/interrupted.ckpt" ${outputs_int} EXPECT_EXIT 130 OUTPUT interrupted)
if(NOT interrupted MATCHES "stopped by SIGINT" OR NOT interrupted MATCHES "--resume ${w}/interrupted.ckpt")
  message(FATAL_ERROR "the interrupted run does not say how to resume:\n${interrupted}")
endif()
if(NOT interrupted MATCHES "^{")
  message(FATAL_ERROR "the interrupted run printed no results so far:\n${interrupted}")
endif()
run_command("${RUNNER}" --resume "${w}/interrupted.ckpt" --json --quiet
  --checkpoint "${w}/resumed.ckpt" ${outputs_res})
require_same_files("${w}/reference.ckpt" "${w}/resumed.ckpt"
  "interrupted and resumed, the run does not end in the reference's state")
if(KIND STREQUAL "soft")
  require_same_files("${w}/reference.csv" "${w}/resumed.csv"
    "the resumed run's --fields map differs from the reference's")
endif()

require_same_files("${w}/reference.xyz" "${w}/interrupted.xyz"
  "the resumed run's trajectory does not continue as the reference's")

# Killed outright (SIGKILL: nothing is written at the end) after periodic checkpoints: the
# resumed run cuts the trajectory back to the last checkpoint's length and still ends as the
# reference.
string(REPLACE "interrupted" "killed" outputs_killed "${outputs_int}")
string(REPLACE "interrupted" "killed" outputs_killed_res "${outputs_res}")
string(REPLACE "resumed.csv" "killed_resumed.csv" outputs_killed_res "${outputs_killed_res}")
execute_process(COMMAND timeout --preserve-status -s KILL 1.3 "${RUNNER}" ${scene} --quiet
  --checkpoint "${w}/killed.ckpt" --checkpoint-every 0.25s ${outputs_killed}
  RESULT_VARIABLE code OUTPUT_QUIET ERROR_QUIET)
if(NOT code MATCHES "killed|137")
  message(FATAL_ERROR "the run to be killed ended otherwise: ${code}")
endif()
run_command("${RUNNER}" --resume "${w}/killed.ckpt" --quiet --checkpoint "${w}/killed.ckpt"
  ${outputs_killed_res})
foreach(pair "reference.ckpt;killed.ckpt" "reference.xyz;killed.xyz")
  list(GET pair 0 expected)
  list(GET pair 1 got)
  require_same_files("${w}/${expected}" "${w}/${got}"
    "killed and resumed, ${got} differs from ${expected}")
endforeach()

if(KIND STREQUAL "hard")
  # Half the collisions, then --resume with --collisions counting the rest.
  math(EXPR half "${collisions} / 2")
  set(first_half ${scene_without_length} --collisions ${half})
  set(half_outputs --trajectory "${w}/halves.xyz" --every 250000)
  run_command("${RUNNER}" ${first_half} --json --quiet --checkpoint "${w}/half.ckpt" ${half_outputs}
    OUTPUT half_json)
  string(JSON done GET "${half_json}" collisions)
  math(EXPR rest "${collisions} - ${done}")
  run_command("${RUNNER}" --resume "${w}/half.ckpt" --collisions ${rest} --json --quiet
    --checkpoint "${w}/second_half.ckpt" ${half_outputs})
  require_same_files("${w}/reference.ckpt" "${w}/second_half.ckpt"
    "half a run resumed for the other half does not end as the whole run")
endif()

# Refusals.
execute_process(COMMAND head -c 5000 "${w}/reference.ckpt" OUTPUT_FILE "${w}/truncated.ckpt")
run_command("${RUNNER}" --resume "${w}/truncated.ckpt" EXPECT_EXIT 2 OUTPUT out)
if(NOT out MATCHES "checksum")
  message(FATAL_ERROR "a truncated checkpoint is not refused for its checksum:\n${out}")
endif()
run_command("${RUNNER}" --resume "${w}/reference.ckpt" --seed 3 EXPECT_EXIT 108 OUTPUT out)
if(NOT out MATCHES "excludes")
  message(FATAL_ERROR "a scene flag given with --resume is not refused:\n${out}")
endif()
file(WRITE "${w}/not_a_checkpoint.ckpt" "x,y,z\n1,2,3\n")
run_command("${RUNNER}" --resume "${w}/not_a_checkpoint.ckpt" EXPECT_EXIT 2 OUTPUT out)
if(NOT out MATCHES "not a granlayer checkpoint")
  message(FATAL_ERROR "a file that is no checkpoint is not refused as such:\n${out}")
endif()
run_command("${RUNNER}" ${scene} --checkpoint-every 10 EXPECT_EXIT 2 OUTPUT out)
if(NOT out MATCHES "needs --checkpoint")
  message(FATAL_ERROR "--checkpoint-every without --checkpoint is not refused:\n${out}")
endif()
run_command("${RUNNER}" ${scene} --checkpoint "${w}/x.ckpt" --checkpoint-every 5parsecs
  EXPECT_EXIT 2 OUTPUT out)
if(NOT out MATCHES "checkpoint-every.*neither a number")
  message(FATAL_ERROR "a bad --checkpoint-every is not refused with its name:\n${out}")
endif()
# A checkpoint of the other runner (OTHER_RUNNER), of a tiny scene.
if(DEFINED OTHER_RUNNER)
  if(KIND STREQUAL "hard")
    set(other_scene --n 50 --l 8 --time 0.001 --settle 0)
  else()
    set(other_scene --n 100 --density 0.5 --collisions 100)
  endif()
  run_command("${OTHER_RUNNER}" ${other_scene} --quiet --checkpoint "${w}/other.ckpt")
  run_command("${RUNNER}" --resume "${w}/other.ckpt" EXPECT_EXIT 2 OUTPUT out)
  if(NOT out MATCHES "not written by")
    message(FATAL_ERROR "another runner's checkpoint is not refused:\n${out}")
  endif()
endif()
message(STATUS "checkpoint checks of ${RUNNER} passed")
