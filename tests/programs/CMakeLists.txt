# The runners' tests (granlayer-hard, -soft, -sweep; label runner, and scripts for the scripts
# that run them). Added from the top-level CMakeLists.txt after examples/runners, only when both
# the tests and the runners are built.

# granlayer-hard: scenes of each kind, their power balances, and refusals.
add_test(NAME runner.hard.slab COMMAND granlayer-hard --n 300 --density 0.7 --collisions 20000 --json)
add_test(NAME runner.hard.periodic
  COMMAND granlayer-hard --geometry periodic --n 300 --density 0.5 --collisions 20000)
add_test(NAME runner.hard.list
  COMMAND granlayer-hard --neighbors list --skin 0.2 --n 300 --density 0.75 --collisions 20000 --json)
add_test(NAME runner.hard.refuses_bad_density COMMAND granlayer-hard --n 300 --density 1.3)
add_test(NAME runner.hard.refuses_unknown_flag COMMAND granlayer-hard --n 300 --density 0.5 --frobnicate)
set_tests_properties(runner.hard.refuses_bad_density runner.hard.refuses_unknown_flag
  PROPERTIES WILL_FAIL TRUE)
set_tests_properties(runner.hard.slab runner.hard.list PROPERTIES
  PASS_REGULAR_EXPRESSION "\"max_overlap\": 0[,.e]")
# 20000 collisions of 300 spheres are 67 per sphere: 16 samples at the default interval of
# four collisions per sphere, 266 at 0.25.
add_test(NAME runner.hard.sample_every
  COMMAND granlayer-hard --n 300 --density 0.7 --collisions 20000 --sample-every 0.25 --json)
set_tests_properties(runner.hard.sample_every PROPERTIES
  PASS_REGULAR_EXPRESSION "\"samples\": 2[0-9][0-9], \"sample_every\": 0.25," LABELS runner)
add_test(NAME runner.hard.sample_every_default
  COMMAND granlayer-hard --n 300 --density 0.7 --collisions 20000 --json)
set_tests_properties(runner.hard.sample_every_default PROPERTIES
  PASS_REGULAR_EXPRESSION "\"samples\": 1[0-9], \"sample_every\": 4," LABELS runner)
# A measurement shorter than the default interval (600 collisions: 2 per sphere) is sampled
# once, at its end, instead of refused: the default shrinks to the measurement.
add_test(NAME runner.hard.sample_every_default_short_run
  COMMAND granlayer-hard --n 300 --density 0.7 --collisions 600 --json)
set_tests_properties(runner.hard.sample_every_default_short_run PROPERTIES
  PASS_REGULAR_EXPRESSION "\"samples\": 1, \"sample_every\": 2," LABELS runner)
add_test(NAME runner.hard.refuses_zero_sample_interval
  COMMAND granlayer-hard --n 300 --density 0.7 --sample-every 0)
set_tests_properties(runner.hard.refuses_zero_sample_interval PROPERTIES
  PASS_REGULAR_EXPRESSION "--sample-every: value 0 is outside" LABELS runner)
# Driving and sinks: a run of each kind reports its power balance; contradictory settings
# are refused with the parameter named.
add_test(NAME runner.hard.global_kick
  COMMAND granlayer-hard --n 300 --density 0.7 --e 0.9 --forcing global-kick --collisions 20000 --json)
add_test(NAME runner.hard.local_kick_cells
  COMMAND granlayer-hard --n 300 --density 0.7 --e 0.9 --forcing local-kick --neighbors cells --collisions 20000 --json)
add_test(NAME runner.hard.hot_wall_sink
  COMMAND granlayer-hard --n 300 --density 0.7 --forcing hot-wall --dissipation global-sink --collisions 20000 --json)
set_tests_properties(runner.hard.global_kick runner.hard.local_kick_cells runner.hard.hot_wall_sink
  PROPERTIES PASS_REGULAR_EXPRESSION "\"power_out\": [0-9]")
add_test(NAME runner.hard.refuses_forcing_without_dissipation
  COMMAND granlayer-hard --n 300 --density 0.7 --forcing global-kick)
add_test(NAME runner.hard.refuses_sink_without_forcing
  COMMAND granlayer-hard --n 300 --density 0.7 --dissipation global-sink)
add_test(NAME runner.hard.refuses_hot_wall_without_plates
  COMMAND granlayer-hard --geometry periodic --n 300 --density 0.5 --e 0.9 --forcing hot-wall)
add_test(NAME runner.hard.refuses_zero_restitution COMMAND granlayer-hard --n 300 --density 0.7 --e 0)
set_tests_properties(runner.hard.refuses_zero_restitution PROPERTIES
  PASS_REGULAR_EXPRESSION "--e: value 0 is outside \\(0, 1\\]" LABELS runner)
set_tests_properties(runner.hard.refuses_forcing_without_dissipation PROPERTIES
  PASS_REGULAR_EXPRESSION "heats without bound")
set_tests_properties(runner.hard.refuses_sink_without_forcing PROPERTIES
  PASS_REGULAR_EXPRESSION "needs a --forcing")
set_tests_properties(runner.hard.refuses_hot_wall_without_plates PROPERTIES
  PASS_REGULAR_EXPRESSION "needs plates")
# Rough spheres: kicked in the slab (constant beta) and in the periodic box (Walton's model),
# reporting the spins' temperature and energy.
add_test(NAME runner.hard.rough_kicked COMMAND granlayer-hard --n 300 --density 0.7 --e 0.9
  --beta 0 --beta-wall 0.4 --forcing global-kick --collisions 20000 --json)
add_test(NAME runner.hard.rough_walton_periodic COMMAND granlayer-hard --n 300 --density 0.5
  --geometry periodic --e 0.9 --beta 0.5 --mu 0.2 --forcing local-kick --collisions 20000 --json)
set_tests_properties(runner.hard.rough_kicked runner.hard.rough_walton_periodic PROPERTIES
  PASS_REGULAR_EXPRESSION "\"max_overlap\": 0[,.e].*\"beta\": 0[.0-9]*, .*\"inertia\": 0\\.4, \"temperature_rotational\": [0-9][^,]*, \"energy_rotational\": [0-9]"
  LABELS runner)
# A run stops at its collision target, checked at every event, and samples from the rate where
# the measurement starts: free cooling from the first collision, and a layer heated by large
# kicks, both measure exactly what they were asked, with samples.
add_test(NAME runner.hard.free_cooling_target COMMAND granlayer-hard --geometry periodic --n 1000
  --density 0.190986 --e 0.95 --equilibrate 0 --collisions 3000 --json)
add_test(NAME runner.hard.heated_target COMMAND granlayer-hard --n 300 --density 0.7 --e 0.9
  --forcing global-kick --kick 100 --collisions 2000 --json)
set_tests_properties(runner.hard.free_cooling_target PROPERTIES
  PASS_REGULAR_EXPRESSION "\"collisions\": 3000, [^\n]*\"samples\": [1-9]" LABELS runner)
set_tests_properties(runner.hard.heated_target PROPERTIES
  PASS_REGULAR_EXPRESSION "\"collisions\": 2000, [^\n]*\"samples\": [1-9]" LABELS runner)
# Whole numbers are decimal whatever their leading zeros (the parser alone would read 010 as
# eight): the runs take N = 300, seed 10 and N = 150.
add_test(NAME runner.hard.decimal_numbers COMMAND granlayer-hard --n 0300 --density 0.7
  --collisions 02000 --seed 010 --json)
set_tests_properties(runner.hard.decimal_numbers PROPERTIES
  PASS_REGULAR_EXPRESSION "^{\"n\": 300, [^\n]*\"seed\": 10, [^\n]*\"collisions_target\": 2000, " LABELS runner)
# Threads that would mostly wait (more than the cores, or few spheres each) are said so.
add_test(NAME runner.soft.threads_warning COMMAND granlayer-soft --n 150 --l 16 --time 0.0005
  --settle 0 --threads 4 --json)
set_tests_properties(runner.soft.threads_warning PROPERTIES
  PASS_REGULAR_EXPRESSION "warning: --threads 4 for 150 spheres[^\n]*will mostly wait"
  ENVIRONMENT OMP_WAIT_POLICY=PASSIVE LABELS runner)
add_test(NAME runner.soft.decimal_numbers COMMAND granlayer-soft --n 0150 --l 16 --time 0.002
  --settle 0 --seed 010 --json)
set_tests_properties(runner.soft.decimal_numbers PROPERTIES
  PASS_REGULAR_EXPRESSION "^{\"n\": 150, [^\n]*\"seed\": 10," LABELS runner)
# The vibrated layer with hard spheres (both neighbour schemes): it runs, keeps the spheres
# apart and between the plates, and reports granlayer-soft's fields.
set(hard_vibrated --forcing vibrated --n 300 --density 0.6 --e 0.869 --e-wall 0.905
  --settle 0.05 --time 0.05 --json)
add_test(NAME runner.hard.vibrated COMMAND granlayer-hard ${hard_vibrated})
add_test(NAME runner.hard.vibrated_cells COMMAND granlayer-hard ${hard_vibrated} --neighbors cells)
set_tests_properties(runner.hard.vibrated runner.hard.vibrated_cells PROPERTIES
  PASS_REGULAR_EXPRESSION "\"max_overlap\": 0[,.e].*\"temperature_horizontal_si\": [0-9][^,]*, .*\"power_in_per_mass\": [0-9]"
  LABELS runner)
set_tests_properties(runner.hard.slab runner.hard.periodic runner.hard.list
  runner.hard.refuses_bad_density
  runner.hard.refuses_unknown_flag runner.hard.global_kick runner.hard.local_kick_cells
  runner.hard.hot_wall_sink runner.hard.refuses_forcing_without_dissipation
  runner.hard.refuses_sink_without_forcing runner.hard.refuses_hot_wall_without_plates
  PROPERTIES LABELS runner)

# granlayer-sweep: a restart after a kill, a failing point among good ones, shards; and refusals.
# Checkpoint, SIGINT and resume: the resumed run ends in the uninterrupted run's state, byte
# for byte; damaged, foreign and contradictory resumptions are refused.
add_test(NAME runner.hard.vibrated_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/vibrated_resume
    -P ${CMAKE_CURRENT_SOURCE_DIR}/vibrated_resume.cmake)
set_tests_properties(runner.hard.vibrated_resume PROPERTIES LABELS runner)
add_test(NAME runner.hard.stall_and_signal
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/stall_and_signal
    -P ${CMAKE_CURRENT_SOURCE_DIR}/stall_and_signal.cmake)
set_tests_properties(runner.hard.stall_and_signal PROPERTIES LABELS "runner;stability")
add_test(NAME runner.edited_checkpoints
  COMMAND ${CMAKE_COMMAND} -DHARD=$<TARGET_FILE:granlayer-hard> -DSOFT=$<TARGET_FILE:granlayer-soft>
    -DEDIT=$<TARGET_FILE:granlayer_edit_checkpoint>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/edited_checkpoints
    -P ${CMAKE_CURRENT_SOURCE_DIR}/edited_checkpoints.cmake)
set_tests_properties(runner.edited_checkpoints PROPERTIES LABELS runner)
add_test(NAME runner.hard.output_targets
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/output_targets
    -P ${CMAKE_CURRENT_SOURCE_DIR}/output_targets.cmake)
set_tests_properties(runner.hard.output_targets PROPERTIES LABELS runner)
# The same with rough spheres in Walton's model: the spins are in the checkpoint and the frames.
add_test(NAME runner.hard.vibrated_rough_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/vibrated_rough_resume "-DROUGH=--beta;0.2;--mu;0.3"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/vibrated_resume.cmake)
set_tests_properties(runner.hard.vibrated_rough_resume PROPERTIES LABELS runner)
add_test(NAME runner.hard.checkpoint_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard> -DKIND=hard
    -DOTHER_RUNNER=$<TARGET_FILE:granlayer-soft> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/checkpoint_hard
    -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_checks.cmake)
add_test(NAME runner.soft.checkpoint_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-soft> -DKIND=soft
    -DOTHER_RUNNER=$<TARGET_FILE:granlayer-hard> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/checkpoint_soft
    -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_checks.cmake)
# The same with friction: each contact's history is part of the state.
add_test(NAME runner.soft.friction_checkpoint_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-soft> -DKIND=soft
    "-DSCENE_FLAGS=--mu 0.5 --mu-wall 0.3"
    -DOTHER_RUNNER=$<TARGET_FILE:granlayer-hard>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/checkpoint_soft_friction
    -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_checks.cmake)
set_tests_properties(runner.hard.checkpoint_resume runner.soft.checkpoint_resume
  runner.soft.friction_checkpoint_resume PROPERTIES LABELS runner)
add_test(NAME runner.sweep.restart_failure_shards
  COMMAND ${CMAKE_COMMAND} -DSWEEP=$<TARGET_FILE:granlayer-sweep>
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/sweep_checks
    -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_checks.cmake)
# The sweep's parts (list flags, restart keys, how seeds combine) as Catch2 tests.
find_package(Catch2 2.13 REQUIRED)
include(Catch)
add_executable(granlayer_sweep_parts_tests sweep_parts_test.cpp)
target_link_libraries(granlayer_sweep_parts_tests PRIVATE granlayer_runner_parts granlayer_warnings
  granlayer_programs Catch2::Catch2WithMain)
catch_discover_tests(granlayer_sweep_parts_tests PROPERTIES LABELS unit)
add_test(NAME runner.sweep.dry_run
  COMMAND granlayer-sweep --density 0.70:0.80:0.05 --e 0.9,0.95 --forcing global-kick,hot-wall --dry-run)
# e outermost, density innermost; the point columns resolved (N from L = 40 and ρ, tc 1e-5
# for inelastic collisions, collision counts from the per-sphere defaults 20 and 100).
set_tests_properties(runner.sweep.dry_run PROPERTIES PASS_REGULAR_EXPRESSION
  "12 points[^\n]*\nslab,1960,40,1.75,0.7,0.9,0.9,global-kick,inelastic,0.1,1,1,list,0.3,1e-05,39200,196000\n.*\nslab,2240,40,1.75,0.8,0.95,0.95,hot-wall,inelastic,0.1,1,1,list,0.3,1e-05,44800,224000\n$")
# --points: rows cross the command line's lists (two forcings); a repeated point runs once.
add_test(NAME runner.sweep.points
  COMMAND granlayer-sweep --points ${CMAKE_CURRENT_SOURCE_DIR}/sweep_points_example.csv
    --forcing global-kick,hot-wall --dry-run)
set_tests_properties(runner.sweep.points PROPERTIES PASS_REGULAR_EXPRESSION
  "8 points[^\n]*\nslab,2016,40,1.75,0.72,0.95,0.95,global-kick,[^\n]*\n.*slab,2240,40,1.75,0.8,0.9,0.9,hot-wall,[^\n]*\n$")
add_test(NAME runner.sweep.refuses_bad_points
  COMMAND granlayer-sweep --points ${CMAKE_CURRENT_SOURCE_DIR}/sweep_points_example.csv
    --forcing global-kick --dissipation global-sink --dry-run)
add_test(NAME runner.sweep.refuses_contradiction
  COMMAND granlayer-sweep --density 0.7 --forcing none,global-kick --out unused.csv)
set_tests_properties(runner.sweep.refuses_contradiction PROPERTIES PASS_REGULAR_EXPRESSION
  "forcing=global-kick dissipation=inelastic is refused: [^\n]*heats without bound")
add_test(NAME runner.sweep.refuses_bad_range COMMAND granlayer-sweep --density 0.7:0.8:0.03 --out unused.csv)
set_tests_properties(runner.sweep.refuses_bad_range PROPERTIES PASS_REGULAR_EXPRESSION
  "--density: STOP - START must be a whole number of STEPs")
# Two ranks, as examples/runners/CMakeLists.txt starts them; only where granlayer-sweep has MPI.
get_property(mpi_launch GLOBAL PROPERTY GRANLAYER_SWEEP_MPI_LAUNCH)
if(mpi_launch)
  add_test(NAME runner.sweep.mpi
    COMMAND ${CMAKE_COMMAND} -DSWEEP=$<TARGET_FILE:granlayer-sweep> "-DMPIEXEC=${mpi_launch}"
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/sweep_mpi_checks
      -P ${CMAKE_CURRENT_SOURCE_DIR}/sweep_mpi_checks.cmake)
  # Open MPI refuses to start as root unless told twice (CI runs as root), and looks for ssh
  # even on one machine unless told that it is alone (plm isolated).
  set_tests_properties(runner.sweep.mpi PROPERTIES LABELS runner
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_plm=isolated")
endif()
# The sink keeps collisions elastic, and the file's first row has e = 0.95: refused, with the
# file and line named.
set_tests_properties(runner.sweep.refuses_bad_points PROPERTIES PASS_REGULAR_EXPRESSION
  "--points: [^\n]*sweep_points_example.csv, line 3: [^\n]*the global sink keeps collisions elastic")
set_tests_properties(runner.sweep.restart_failure_shards runner.sweep.dry_run runner.sweep.points
  runner.sweep.refuses_bad_points
  runner.sweep.refuses_contradiction runner.sweep.refuses_bad_range PROPERTIES LABELS runner)

# scripts/reproduce end to end, at a small fraction of its run lengths (the numbers mean nothing;
# the sweeps, fits and plots must all run). Only where /usr/bin/python3 has matplotlib and numpy.
execute_process(COMMAND /usr/bin/python3 -c "import matplotlib, numpy"
  RESULT_VARIABLE python_plots OUTPUT_QUIET ERROR_QUIET)
if(python_plots EQUAL 0)
  foreach(command quick all)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/reproduce_${command})
    add_test(NAME scripts.reproduce_${command}
      COMMAND bash -c "rm -rf '${dir}' && '${PROJECT_SOURCE_DIR}/scripts/reproduce' ${command} --length 0.005 --jobs 2 --out '${dir}' --bin '$<TARGET_FILE_DIR:granlayer-sweep>'")
    set_tests_properties(scripts.reproduce_${command} PROPERTIES LABELS scripts)
  endforeach()
  set_tests_properties(scripts.reproduce_quick PROPERTIES
    PASS_REGULAR_EXPRESSION "Psi8 rises[^\n]*\n  Psi8 bends[^\n]*\n[^\n]*P_xy/T flat[^\n]*\n.*wrote [^\n]*figure1_quick.png")
  set_tests_properties(scripts.reproduce_all PROPERTIES
    PASS_REGULAR_EXPRESSION "wrote [^\n]*figure1.png.*wrote [^\n]*figure2.png.*wrote [^\n]*figure3.png.*wrote [^\n]*figure4.png.*wrote [^\n]*figure5.png.*wrote [^\n]*figure6.png[^\n]*\n.*reproduce: all done")
  # scripts/mixtures end to end on tiny runs: every run, the table and the plot.
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/mixtures_tiny)
  add_test(NAME scripts.mixtures
    COMMAND bash -c "rm -rf '${dir}' && '${PROJECT_SOURCE_DIR}/scripts/mixtures' --length 0.005 --jobs 2 --out '${dir}' --bin '$<TARGET_FILE_DIR:granlayer-hard>'")
  set_tests_properties(scripts.mixtures PROPERTIES LABELS scripts
    PASS_REGULAR_EXPRESSION "mixtures: [^\n]*mixture_psi8.csv and [^\n]*mixture_psi8.png")
  # scripts/accuracy end to end on tiny runs: every measurement, table and plot. It runs the
  # benchmarks, so it needs them built.
  if(GRANLAYER_BUILD_BENCHMARKS)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/accuracy_quick)
    add_test(NAME scripts.accuracy_quick
      COMMAND bash -c "rm -rf '${dir}' && '${PROJECT_SOURCE_DIR}/scripts/accuracy' --quick --out '${dir}' --build '${PROJECT_BINARY_DIR}'")
    set_tests_properties(scripts.accuracy_quick PROPERTIES LABELS scripts
      FAIL_REGULAR_EXPRESSION "no data for the table"
      PASS_REGULAR_EXPRESSION "wrote [^\n]*accuracy_hard_skin.png\n[^\n]*wrote [^\n]*accuracy.md \\(12 tables\\)")
  endif()
endif()

# granlayer-soft: short runs of the vibrated layer (150 spheres, a few hundred steps each).
set(soft_small --n 150 --l 16 --time 0.02 --settle 0.01)
# The plates' work changes sign within a period: its mean is positive once the start's
# transient is over (settle 6 periods, average 3 whole ones).
add_test(NAME runner.soft.vibrated
  COMMAND granlayer-soft --n 150 --l 16 --settle 0.1 --time 0.05 --json)
set_tests_properties(runner.soft.vibrated PROPERTIES PASS_REGULAR_EXPRESSION "\"power_in\": [0-9]")
# The deepest contact of the run, in σ: the paper's scene reaches about 0.08 at the bottom
# plate, below the default limit 0.15 (which would have stopped the run).
# Random pair kicks between still plates: the kicks are counted and their power reported.
foreach(rule global-kick local-kick)
  add_test(NAME runner.soft.${rule} COMMAND granlayer-soft --n 200 --l 14 --time 0.02 --settle 0.01
    --forcing ${rule} --json)
  set_tests_properties(runner.soft.${rule} PROPERTIES
    PASS_REGULAR_EXPRESSION "\"forcing\": \"${rule}\".*\"kicks\": [1-9][0-9]*, \"power_kicks\": [0-9]"
    LABELS runner)
endforeach()
# Friction (--mu): the law's parameters, defaults included, in the JSON.
add_test(NAME runner.soft.friction COMMAND granlayer-soft ${soft_small} --mu 0.4 --json)
set_tests_properties(runner.soft.friction PROPERTIES LABELS runner PASS_REGULAR_EXPRESSION
  "\"mu\": 0.4, \"mu_wall\": 0.4, \"tangential_stiffness\": 2857142.857, \"wall_tangential_stiffness\": 2857142.857")
add_test(NAME runner.soft.max_overlap COMMAND granlayer-soft ${soft_small} --json)
set_tests_properties(runner.soft.max_overlap PROPERTIES
  PASS_REGULAR_EXPRESSION "\"overlap_limit\": 0.15, \"max_overlap\": 0\\.0[0-9]")
# Softer springs (Y = 4e6 s⁻²) let the plate drive contacts to about 0.12 σ: below the limit
# the run goes on, and the depth is reported on stderr.
add_test(NAME runner.soft.deep_overlap_warning COMMAND granlayer-soft ${soft_small} --young 4e6)
set_tests_properties(runner.soft.deep_overlap_warning PROPERTIES
  PASS_REGULAR_EXPRESSION "warning: the deepest contact reached 0\\.1[0-9]* sigma" LABELS runner)
add_test(NAME runner.soft.summary COMMAND granlayer-soft ${soft_small})
set_tests_properties(runner.soft.summary PROPERTIES PASS_REGULAR_EXPRESSION "power in = -?[0-9][^\n]*\nplate drive = [0-9]")
# Still plates without gravity (StillPlates, NoGravity): the plates supply nothing, and their
# dashpots can only take energy away.
add_test(NAME runner.soft.still COMMAND granlayer-soft ${soft_small} --gravity 0 --amplitude 0 --json)
set_tests_properties(runner.soft.still PROPERTIES
  PASS_REGULAR_EXPRESSION "\"power_in\": (0|-[0-9])[^}]*\"power_drive\": 0,")
# --fields: the CSV is written (after a stale one is removed) and no FILE.tmp is left behind.
set(soft_fields ${CMAKE_CURRENT_BINARY_DIR}/soft_fields.csv)
add_test(NAME runner.soft.fields_clean COMMAND ${CMAKE_COMMAND} -E rm -f ${soft_fields})
add_test(NAME runner.soft.fields COMMAND granlayer-soft ${soft_small} --bin 1 --fields ${soft_fields})
add_test(NAME runner.soft.fields_csv COMMAND ${CMAKE_COMMAND} -E cat ${soft_fields})
add_test(NAME runner.soft.fields_no_tmp COMMAND ${CMAKE_COMMAND} -E cat ${soft_fields}.tmp)
set_tests_properties(runner.soft.fields_clean PROPERTIES FIXTURES_SETUP soft_fields_clean)
set_tests_properties(runner.soft.fields PROPERTIES
  FIXTURES_REQUIRED soft_fields_clean FIXTURES_SETUP soft_fields)
set_tests_properties(runner.soft.fields_csv PROPERTIES FIXTURES_REQUIRED soft_fields
  PASS_REGULAR_EXPRESSION "x,y,number_density,temperature_horizontal,psi8,power_in\n[0-9][^\n]*,[-0-9.e+]+\n")
set_tests_properties(runner.soft.fields_no_tmp PROPERTIES FIXTURES_REQUIRED soft_fields WILL_FAIL TRUE)
# --positions: one row per sphere (150) of x, y, z in metres inside the box, and the time.
set(soft_positions ${CMAKE_CURRENT_BINARY_DIR}/soft_positions.csv)
add_test(NAME runner.soft.positions COMMAND granlayer-soft ${soft_small} --positions ${soft_positions})
add_test(NAME runner.soft.positions_csv
  COMMAND ${CMAKE_COMMAND} -DFILE=${soft_positions} -DROWS=150
    -P ${CMAKE_CURRENT_SOURCE_DIR}/count_rows.cmake)
set_tests_properties(runner.soft.positions PROPERTIES FIXTURES_SETUP soft_positions)
set_tests_properties(runner.soft.positions_csv PROPERTIES FIXTURES_REQUIRED soft_positions
  PASS_REGULAR_EXPRESSION "x,y,z,time: 150 rows")
set(soft_tests runner.soft.vibrated runner.soft.max_overlap runner.soft.summary runner.soft.still
  runner.soft.positions runner.soft.positions_csv
  runner.soft.fields_clean runner.soft.fields runner.soft.fields_csv runner.soft.fields_no_tmp)
if(OpenMP_CXX_FOUND)
  add_test(NAME runner.soft.threads COMMAND granlayer-soft ${soft_small} --threads 2 --json)
  # The engine opens a parallel region for every chunk of steps; with libgomp's default
  # spin-waiting between them a busy machine (other tests on every core) turns this 0.05 s
  # run into several seconds. (Inside a chunk the engine's own barriers yield after a while.)
  set_tests_properties(runner.soft.threads PROPERTIES PASS_REGULAR_EXPRESSION "\"threads\": 2,"
    ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
  list(APPEND soft_tests runner.soft.threads)
endif()
# Each refusal twice: the message names the flag, and the exit code is nonzero (a
# PASS_REGULAR_EXPRESSION test ignores the exit code, and WILL_FAIL would invert the match).
function(granlayer_soft_refusal name regex)
  # The small scene too, so a refusal that fails to happen still ends quickly.
  add_test(NAME runner.soft.refuses_${name} COMMAND granlayer-soft ${soft_small} ${ARGN})
  add_test(NAME runner.soft.refuses_${name}.exit COMMAND granlayer-soft ${soft_small} ${ARGN})
  set_tests_properties(runner.soft.refuses_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
  set_tests_properties(runner.soft.refuses_${name}.exit PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(runner.soft.refuses_${name} runner.soft.refuses_${name}.exit PROPERTIES
    LABELS runner)
endfunction()
granlayer_soft_refusal(one_step_per_contact "--steps-per-contact: value 1 is outside \\[2, "
  --steps-per-contact 1)
granlayer_soft_refusal(gamma_and_amplitude "--gamma-accel excludes --amplitude|--amplitude excludes --gamma-accel"
  --gamma-accel 3 --amplitude 1e-4)
granlayer_soft_refusal(restitution_and_young "--restitution excludes --young|--young excludes --restitution"
  --restitution 0.9 --young 1e7)
granlayer_soft_refusal(gamma_without_gravity "--gamma-accel .*--gravity 0" --gravity 0)
granlayer_soft_refusal(overdamped "--gamma-n: .*overdamps" --gamma-n 5000)
granlayer_soft_refusal(unknown_flag "frobnicate" --frobnicate)
granlayer_soft_refusal(zero_overlap_limit "--overlap-limit: value 0 is outside \\(0, 1\\]"
  --overlap-limit 0)
# A contact deeper than the limit stops the run, the sphere, the plate or the other sphere,
# the depth and the limit named (the small scene passes 0.001 σ in its first step).
granlayer_soft_refusal(overlap_beyond_limit
  "(sphere [0-9]+ overlaps the (bottom plate|lid)|spheres [0-9]+ and [0-9]+ overlap) by [0-9.e-]+ diameters at t = [0-9.e-]+, deeper than overlap_limit = 0.001"
  --overlap-limit 0.001)
set_tests_properties(${soft_tests} PROPERTIES LABELS runner)

# Scene files (--scene, --write-scene): the example scenes run; a flag overrides its key (and
# drops the keys it excludes); values from a file pass the flags' checks; unknown keys, tables and
# TOML syntax errors are refused with the file (and line) named; a written scene runs the same
# scene again; the JSON names the library version.
set(runners ${PROJECT_SOURCE_DIR}/examples/runners)
add_test(NAME runner.scene.hard_file COMMAND granlayer-hard --scene ${runners}/hard/scenes/slab_075.toml --json)
set_tests_properties(runner.scene.hard_file PROPERTIES PASS_REGULAR_EXPRESSION
  "^{\"n\": 2100, \"density\": 0.75, [^\n]*\"collisions_target\": 210000, [^\n]*\"version\": \"${PROJECT_VERSION}\", \"scene\": \"l = 40\\\\u000adensity = 0.75\\\\u000a")
add_test(NAME runner.scene.hard_override
  COMMAND granlayer-hard --scene ${runners}/hard/scenes/slab_075.toml --n 300 --density 0.7 --collisions 20000 --json)
set_tests_properties(runner.scene.hard_override PROPERTIES PASS_REGULAR_EXPRESSION
  "^{\"n\": 300, \"density\": 0.7, [^\n]*\"collisions_target\": 20000, [^\n]*\"scene\": \"n = 300\\\\u000adensity = 0.7\\\\u000aheight = 1.75\\\\u000ae = 1\\\\u000aequilibrate = 42000\\\\u000acollisions = 20000\\\\u000a")
add_test(NAME runner.scene.soft_file COMMAND granlayer-soft --scene ${runners}/soft/scenes/vibrated_layer.toml --json)
set_tests_properties(runner.scene.soft_file PROPERTIES PASS_REGULAR_EXPRESSION
  "^{\"n\": 150, \"l\": 16, [^\n]*\"seed\": 1,[^\n]*\"power_in\": [0-9][^\n]*\"version\": \"${PROJECT_VERSION}\", \"scene\": \"n = 150\\\\u000al = 16\\\\u000a")
# --amplitude excludes --gamma-accel: given on the command line, it drops the file's key.
add_test(NAME runner.scene.soft_override
  COMMAND granlayer-soft --scene ${runners}/soft/scenes/vibrated_layer.toml --amplitude 1e-4 --time 0.02 --settle 0.01 --json)
set_tests_properties(runner.scene.soft_override PROPERTIES PASS_REGULAR_EXPRESSION
  "\"amplitude\": 0.0001, [^\n]*\\\\u000afrequency = 60\\\\u000aamplitude = 1e-04\\\\u000agravity = 9.8\\\\u000a")
# A flag's value in a scene file, as a flag: the sweep lists its points (one seed: the command
# line's) and stops.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/scenes/sweep_dry_run.toml
  "density = \"0.70:0.80:0.05\"\nseed = \"1,2\"\ndry-run = true\n")
add_test(NAME runner.scene.sweep_flag
  COMMAND granlayer-sweep --scene ${CMAKE_CURRENT_BINARY_DIR}/scenes/sweep_dry_run.toml --seed 3)
set_tests_properties(runner.scene.sweep_flag PROPERTIES PASS_REGULAR_EXPRESSION
  "3 points[^\n]*\nslab,1960,40,1.75,0.7,1,1,none,inelastic,0,1,3,[^\n]*\n[^\n]*\nslab,2240,[^\n]*\n$")
# Each refusal twice, as granlayer-soft's: the message, and a nonzero exit code.
function(granlayer_scene_refusal name runner text regex)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/scenes/${name}.toml)
  file(WRITE ${file} "${text}")
  add_test(NAME runner.scene.refuses_${name} COMMAND ${runner} --scene ${file} ${ARGN})
  add_test(NAME runner.scene.refuses_${name}.exit COMMAND ${runner} --scene ${file} ${ARGN})
  set_tests_properties(runner.scene.refuses_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}")
  set_tests_properties(runner.scene.refuses_${name}.exit PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(runner.scene.refuses_${name} runner.scene.refuses_${name}.exit PROPERTIES
    LABELS runner)
endfunction()
set(hard_small "n = 300\ndensity = 0.7\ncollisions = 20000\n")
granlayer_scene_refusal(wall_restitution_range granlayer-hard "${hard_small}e-wall = 1.5\n"
  "--e-wall: value 1.5 is outside \\(0, 1\\]")
granlayer_scene_refusal(steps_per_contact_range granlayer-soft
  "n = 150\nl = 16\ntime = 0.02\nsettle = 0.01\nsteps_per_contact = 1\n"
  "--steps-per-contact: value 1 is outside \\[2, ")
granlayer_scene_refusal(unknown_key granlayer-hard "${hard_small}frobnicate = 1\n"
  "--scene [^\n]*/unknown_key.toml, line 4, column 1: unknown key 'frobnicate'")
granlayer_scene_refusal(syntax_error granlayer-soft "n = 150\nl = 16\ntime = = 0.02\n"
  "--scene [^\n]*/syntax_error.toml, line 3, column [0-9]+: ")
granlayer_scene_refusal(table granlayer-hard "${hard_small}[scene]\nseed = 2\n"
  "--scene [^\n]*/table.toml, line 4, column [0-9]+: \\[scene\\] is a table")
granlayer_scene_refusal(key_twice granlayer-hard "${hard_small}e-wall = 0.9\ne_wall = 0.8\n"
  "--scene [^\n]*/key_twice.toml, line 5, column 1: 'e_wall' sets --e-wall a second time")
# Flags chosen so that a scene written without one of them (the seed, a value that excludes
# another, the restitution instead of the spring constants) would run differently.
add_test(NAME runner.scene.hard_round_trip
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    "-DFLAGS=--l;12;--density;0.7;--e;0.95;--e-wall;0.9;--forcing;global-kick;--kick;0.05;--neighbors;cells;--seed;7;--collisions;20000"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scene_round_trip_hard
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_round_trip.cmake)
# A mixture: species, fractions, masses and the packing fraction make the round trip.
add_test(NAME runner.scene.hard_mixture_round_trip
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    "-DFLAGS=--n;300;--packing-fraction;0.33;--diameters;1,1.3;--fractions;0.3,0.7;--masses;1,3;--e;0.9;--forcing;global-kick;--seed;4;--collisions;20000"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scene_round_trip_hard_mixture
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_round_trip.cmake)
add_test(NAME runner.scene.hard_polydisperse_round_trip
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    "-DFLAGS=--l;14;--packing-fraction;0.35;--polydispersity;0.08;--size-distribution;normal;--beta;0.3;--e;0.9;--forcing;local-kick;--seed;4;--collisions;20000"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scene_round_trip_hard_polydisperse
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_round_trip.cmake)
set_tests_properties(runner.scene.hard_mixture_round_trip runner.scene.hard_polydisperse_round_trip
  PROPERTIES LABELS runner)
# A mixture's run reports its packing fraction and its species, each with its own temperature.
add_test(NAME runner.hard.mixture_species
  COMMAND granlayer-hard --n 400 --packing-fraction 0.3 --diameters 1,1.4 --fractions 0.25,0.75
    --e 0.9 --forcing global-kick --collisions 20000 --json)
set_tests_properties(runner.hard.mixture_species PROPERTIES LABELS runner PASS_REGULAR_EXPRESSION
  "\"pressure_normal_virial\": null.*\"packing_fraction\": 0\\.3, \"polydispersity\": null, \"size_distribution\": null, \"species\": \\[{\"diameter\": 1, \"mass\": 1, \"count\": 100, \"temperature\": [0-9.e-]+, [^]]*{\"diameter\": 1\\.4, \"mass\": 2\\.744, \"count\": 300, ")
# A mixture's frames carry each sphere's radius, the column OVITO and ASE read.
set(dir ${CMAKE_CURRENT_BINARY_DIR}/mixture_trajectory)
add_test(NAME runner.hard.mixture_trajectory_radius
  COMMAND bash -c "rm -rf '${dir}' && mkdir -p '${dir}' && '$<TARGET_FILE:granlayer-hard>' --n 300 --density 0.5 --diameters 1,0.8 --fractions 0.5,0.5 --collisions 3000 --trajectory '${dir}/t.xyz' --every 1000 --quiet && sed -n 2p '${dir}/t.xyz' && sort -u -k 8,8 '${dir}/t.xyz' | awk 'NF == 9 { print \"radius\", $8 }'")
set_tests_properties(runner.hard.mixture_trajectory_radius PROPERTIES LABELS runner
  PASS_REGULAR_EXPRESSION "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:psi8:R:1.*radius 0\\.4\nradius 0\\.5\n")
# Checkpoints of a mixture resume to the run in one piece.
add_test(NAME runner.hard.mixture_checkpoint_resume
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard> -DKIND=hard
    "-DSCENE_FLAGS=--diameters 1,0.9 --fractions 0.5,0.5"
    -DOTHER_RUNNER=$<TARGET_FILE:granlayer-soft> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/checkpoint_hard_mixture
    -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_checks.cmake)
set_tests_properties(runner.hard.mixture_checkpoint_resume PROPERTIES LABELS runner)
# Rough spheres: the tangential restitutions, the frictions and the inertia make the round trip.
add_test(NAME runner.scene.hard_rough_round_trip
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-hard>
    "-DFLAGS=--n;300;--density;0.7;--e;0.9;--beta;0.2;--beta-wall;-0.3;--mu;0.4;--mu-wall;0.1;--inertia;0.5;--forcing;global-kick;--collisions;20000"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scene_round_trip_hard_rough
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_round_trip.cmake)
add_test(NAME runner.scene.soft_round_trip
  COMMAND ${CMAKE_COMMAND} -DRUNNER=$<TARGET_FILE:granlayer-soft>
    "-DFLAGS=--n;150;--l;16;--time;0.02;--settle;0.01;--amplitude;1e-4;--restitution;0.9;--contact-time;7e-4;--seed;3"
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/scene_round_trip_soft
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scene_round_trip.cmake)
set_tests_properties(runner.scene.hard_file runner.scene.hard_override runner.scene.soft_file
  runner.scene.soft_override runner.scene.sweep_flag runner.scene.hard_round_trip
  runner.scene.hard_rough_round_trip runner.scene.soft_round_trip PROPERTIES LABELS runner)

# Every bad value and contradiction of the three runners refused before anything runs or is
# written, the message naming the flag, the value and the range; and every --help flag in
# docs/parameters.md.
add_test(NAME runner.refusals
  COMMAND ${CMAKE_COMMAND} -DHARD=$<TARGET_FILE:granlayer-hard> -DSOFT=$<TARGET_FILE:granlayer-soft>
    -DSWEEP=$<TARGET_FILE:granlayer-sweep> -DDOCS=${PROJECT_SOURCE_DIR}/docs/parameters.md
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/refusals
    -P ${CMAKE_CURRENT_SOURCE_DIR}/refusals.cmake)
set_tests_properties(runner.refusals PROPERTIES LABELS runner)

# docs/parameters.md holds each runner's flags: every flag of a --help has its row, and every row
# names a flag of that --help.
add_test(NAME runner.parameters_doc
  COMMAND ${CMAKE_COMMAND} -DHARD=$<TARGET_FILE:granlayer-hard> -DSOFT=$<TARGET_FILE:granlayer-soft>
    -DSWEEP=$<TARGET_FILE:granlayer-sweep> -DDOCS=${PROJECT_SOURCE_DIR}/docs/parameters.md
    -P ${CMAKE_CURRENT_SOURCE_DIR}/parameters_doc.cmake)
set_tests_properties(runner.parameters_doc PROPERTIES LABELS runner)
