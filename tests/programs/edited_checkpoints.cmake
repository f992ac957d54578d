# Checkpoints edited and summed again (the checksum passes) are refused by the runners' own
# checks, with the flag and the range named, before anything is sized from them. Run by ctest:
#   cmake -DHARD=<granlayer-hard> -DSOFT=<granlayer-soft> -DEDIT=<edit_checkpoint>
#         -DWORK_DIR=<dir> -P edited_checkpoints.cmake
# Each edit changes the first value where two checkpoints of runs that differ in one flag
# differ: that flag's value in the stored scene.
include("${CMAKE_CURRENT_LIST_DIR}/sweep_helpers.cmake")

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(w "${WORK_DIR}")

# edited(runner base flag value_a value_b width new expected): writes checkpoints of the run
# with `flag` at a and at b, edits the first's to `new`, and expects --resume to refuse it.
function(edited runner name width new expected)
  run_command("${runner}" ${ARGN} --checkpoint "${w}/${name}_a.ckpt" --quiet OUTPUT ignored)
  run_command("${runner}" ${like_${name}} --checkpoint "${w}/${name}_b.ckpt" --quiet OUTPUT ignored)
  run_command("${EDIT}" "${w}/${name}_a.ckpt" "${w}/${name}_b.ckpt" "${w}/${name}_edited.ckpt"
    ${width} ${new} OUTPUT ignored)
  run_command("${runner}" --resume "${w}/${name}_edited.ckpt" --quiet EXPECT_EXIT 2 OUTPUT refused)
  if(NOT refused MATCHES "${expected}")
    message(FATAL_ERROR "the edited checkpoint (${name} = ${new}) was not refused as expected:\n${refused}")
  endif()
  string(LENGTH "${refused}" length)
  if(length GREATER 2000)
    message(FATAL_ERROR "the refusal of ${name} = ${new} is ${length} characters long")
  endif()
endfunction()

set(hard_scene --density 0.5 --collisions 2000 --json)
set(like_hard_n ${hard_scene} --n 301)
edited("${HARD}" hard_n 8 1000000000000
  "refused: its scene's --n: value 1000000000000 is outside \\[1, 1e8\\]" ${hard_scene} --n 300)

set(soft_scene --l 16 --time 0.01 --settle 0.001 --json)
set(like_soft_n ${soft_scene} --n 151)
edited("${SOFT}" soft_n 8 1000000000000
  "refused: its scene's --n: value 1000000000000 is outside \\[1, 1e7\\]" ${soft_scene} --n 150)
set(like_soft_threads ${soft_scene} --n 150 --threads 2)
edited("${SOFT}" soft_threads 4 100000
  "refused: its scene's --threads: value 100000 is outside \\[1, 1024\\]" ${soft_scene} --n 150 --threads 1)
