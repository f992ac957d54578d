# Every refusal of the runners' command lines, run by ctest (runner.refusals):
#   cmake -DHARD=<granlayer-hard> -DSOFT=<granlayer-soft> -DSWEEP=<granlayer-sweep>
#         -DDOCS=<docs/parameters.md> -DWORK_DIR=<dir> -P refusals.cmake
# A case is a bad command line and a regular expression. It passes when the program exits with a
# nonzero code of its own (no timeout), prints nothing on stdout (no --json object), leaves its
# working directory empty (no --checkpoint, --write-scene, --trajectory, --fields, --out or
# interrupted-run checkpoint written) and its message matches: the flag, the value and the range
# or the contradiction. Each command line asks for those outputs, in its own empty directory.
# Last, every flag of each program's --help must appear in that program's table of DOCS.
include("${CMAKE_CURRENT_LIST_DIR}/parameters_section.cmake")
foreach(program HARD SOFT SWEEP)
  if(NOT EXISTS "${${program}}")
    message(FATAL_ERROR "refusals.cmake: give -D${program}=<program>")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
set(inputs "${WORK_DIR}/inputs")
file(MAKE_DIRECTORY "${inputs}")

set(failures "")
set(cases 0)
# refusal(<name> HARD|SOFT|SWEEP <regex> <arguments>...)
function(refusal name program regex)
  set(dir "${WORK_DIR}/${name}")
  file(MAKE_DIRECTORY "${dir}")
  execute_process(COMMAND "${${program}}" ${ARGN} WORKING_DIRECTORY "${dir}" TIMEOUT 60
    RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(why "")
  if(NOT code MATCHES "^[0-9]+$")
    string(APPEND why "\n  it did not end by itself: ${code}")
  elseif(code EQUAL 0)
    string(APPEND why "\n  it exited with 0")
  endif()
  if(NOT out STREQUAL "")
    string(APPEND why "\n  it printed on stdout: ${out}")
  endif()
  file(GLOB written "${dir}/*")
  if(written)
    string(APPEND why "\n  it wrote: ${written}")
  endif()
  if(NOT err MATCHES "${regex}")
    string(APPEND why "\n  its message does not match '${regex}'")
  endif()
  if(why)
    string(REPLACE ";" " " command "${ARGN}")
    set(failures "${failures}\n${name}: ${program} ${command}${why}\n  stderr: ${err}" PARENT_SCOPE)
  endif()
  math(EXPR total "${cases} + 1")
  set(cases ${total} PARENT_SCOPE)
endfunction()

# Inputs: a checkpoint of each engine (a resumed run takes its scene from it), scene files with a
# nan, a points file whose first row the sink refuses (e = 0.95).
execute_process(COMMAND "${HARD}" --n 100 --density 0.5 --collisions 1000 --quiet
  --checkpoint "${inputs}/hard.ckpt" RESULT_VARIABLE code OUTPUT_QUIET)
execute_process(COMMAND "${SOFT}" --n 50 --l 8 --time 0.01 --settle 0 --quiet
  --checkpoint "${inputs}/soft.ckpt" RESULT_VARIABLE code_soft OUTPUT_QUIET)
if(NOT code EQUAL 0 OR NOT code_soft EQUAL 0)
  message(FATAL_ERROR "refusals.cmake: the checkpoints to resume were not written")
endif()
file(WRITE "${inputs}/hard_nan.toml" "n = 300\ndensity = nan\n")
file(WRITE "${inputs}/hard_empty_checkpoint.toml" "n = 300\ndensity = 0.7\ncheckpoint = \"\"\n")
file(WRITE "${inputs}/hard_resume.toml" "n = 300\ndensity = 0.7\nresume = \"run.ckpt\"\n")
file(WRITE "${inputs}/points_twice.csv" "e,density,e\n0.95,0.72,0.9\n")
# A 10 MB value and key: refusals quote their start and length, not all of them.
string(REPEAT "x" 10000000 ten_megabytes)
file(WRITE "${inputs}/long_value.toml" "n = 300\ndensity = 0.7\ngeometry = \"${ten_megabytes}\"\n")
file(WRITE "${inputs}/long_key.toml" "n = 300\ndensity = 0.7\n${ten_megabytes} = 1\n")
unset(ten_megabytes)
file(WRITE "${inputs}/soft_inf.toml" "n = 150\nl = 16\nfrequency = inf\n")
file(WRITE "${inputs}/points.csv" "e,density\n0.95,0.72:0.74:0.01\n0.9,0.80\n")

# granlayer-hard: a small scene that ends in a moment if a refusal fails to happen, with every
# output asked for.
set(h --n 300 --collisions 2000 --json --write-scene s.toml --checkpoint c.ckpt --snapshot p.csv)
set(hd ${h} --density 0.7)
set(h_range "is outside \\(0, 1\\.151891[0-9]*\\]: the close packing at --height 1\\.75")
refusal(hard_density_above_close_packing HARD "--density: value 1\\.3 ${h_range}" ${h} --density 1.3)
refusal(hard_density_close_packing_of_height HARD
  "--density: value 1\\.2 is outside \\(0, 1\\.154700[0-9]*\\]: the close packing at --height 1 "
  ${h} --density 1.2 --height 1)
refusal(hard_density_periodic_close_packing HARD
  "--density: value 1\\.5 is outside \\(0, 1\\.414213[0-9]*\\]: the close packing in the periodic box"
  ${h} --density 1.5 --geometry periodic)
refusal(hard_density_layered_start HARD
  "--density: 300 spheres at density 1\\.1 do not fit the layered start[^\n]*at most 288"
  ${h} --density 1.1)
refusal(hard_density_layered_start_l HARD
  "--density: 3206 spheres at density 1\\.145 do not fit the layered start[^\n]*at most 3200"
  --l 40 --density 1.145 --json --checkpoint c.ckpt)
refusal(hard_density_nan HARD "--density: value nan is outside \\(0, inf\\)" ${h} --density nan)
refusal(hard_density_inf HARD "--density: value inf is outside \\(0, inf\\)" ${h} --density inf)
refusal(hard_density_zero HARD "--density: value 0 is outside \\(0, inf\\)" ${h} --density 0)
refusal(hard_density_text HARD "--density: 'dense' is not a number" ${h} --density dense)
refusal(hard_density_missing HARD "give --density" ${h})
refusal(hard_density_nan_in_scene HARD "--density: value nan is outside \\(0, inf\\)"
  --scene "${inputs}/hard_nan.toml" --json --checkpoint c.ckpt)
# Mixtures: contradictory or impossible sizes, before anything is written (the compression's
# refusal too, though it comes from the start itself).
set(hm ${h} --diameters 1,1.4)
refusal(hard_mixture_fractions_sum HARD "parameter 'fractions' sums to 1\\.1" ${hm} --fractions 0.6,0.5 --density 0.4)
refusal(hard_mixture_fractions_count HARD "--fractions has 1 values; it needs one per --diameters value \\(2\\)"
  ${hm} --fractions 1 --density 0.4)
refusal(hard_mixture_wider_than_gap HARD "the largest diameter, 1\\.8 [^\n]*does not fit the gap --height 1\\.75"
  ${h} --diameters 1,1.8 --fractions 0.5,0.5 --density 0.4)
refusal(hard_mixture_fractions_alone HARD "--fractions describes a mixture" ${hd} --fractions 0.5,0.5)
refusal(hard_mixture_both_spreads HARD "give --diameters with --fractions \\(species\\) or --polydispersity"
  ${hm} --fractions 0.5,0.5 --polydispersity 0.1 --density 0.4)
refusal(hard_mixture_density_and_packing HARD "give --density or --packing-fraction, not both"
  ${hm} --fractions 0.5,0.5 --density 0.4 --packing-fraction 0.3)
refusal(hard_mixture_vibrated HARD "--forcing vibrated takes spheres of one size"
  ${hm} --fractions 0.5,0.5 --density 0.4 --forcing vibrated --e 0.9)
refusal(hard_mixture_cells HARD "mixtures run with --neighbors list" ${hm} --fractions 0.5,0.5 --density 0.4 --neighbors cells)
refusal(hard_mixture_jammed HARD "parameter 'packing_fraction'|compression stalled at packing fraction 0\\.[0-9]+ on its way to the 0\\.7"
  ${h} --diameters 1,1.2 --fractions 0.5,0.5 --packing-fraction 0.7)
refusal(hard_polydisperse_masses HARD "--masses are per species" ${h} --polydispersity 0.1 --masses 1 --density 0.7)
refusal(hard_polydispersity_range HARD "parameter 'polydispersity' = 0\\.45 is out of range; allowed: \\[0, 0\\.43\\) for a normal" ${h} --polydispersity 0.45 --size-distribution normal --density 0.7)
refusal(hard_no_size HARD "give --n or --l" --density 0.7 --json)
refusal(hard_n_and_l HARD "--n excludes --l|--l excludes --n" ${hd} --l 20)
refusal(hard_n_zero HARD "--n: value 0 is outside \\[1, 1e8\\]" --n 0 --density 0.7 --json)
refusal(hard_n_fraction HARD "--n: [^\n]*1\\.5" --n 1.5 --density 0.7 --json)
refusal(hard_box_from_n_too_small HARD
  "--n 1 with --density 0\\.5: box side 1\\.069[0-9]* is outside \\(4\\.8, inf\\)[^\n]*neighbour lists"
  --n 1 --density 0.5 --json --checkpoint c.ckpt)
refusal(hard_l_too_small HARD "--l: value 3 is outside \\(4\\.8, inf\\)" --l 3 --density 0.5 --json)
refusal(hard_l_too_small_cells HARD "--l: value 2 is outside \\(3, inf\\)[^\n]*cells"
  --l 2 --density 0.5 --neighbors cells --json)
refusal(hard_l_too_many_spheres HARD "--l 100000 with --density 0\\.5 makes [^\n]*outside --n's range \\[1, 1e8\\]"
  --l 1e5 --density 0.5 --json)
refusal(hard_l_nan HARD "--l: value nan is outside \\(0, inf\\)" --l nan --density 0.5 --json)
refusal(hard_height_below_one HARD "--height: value 0\\.9 is outside \\[1, 10\\]" ${hd} --height 0.9)
refusal(hard_height_nan HARD "--height: value nan is outside \\[1, 10\\]" ${hd} --height nan)
refusal(hard_e_zero HARD "--e: value 0 is outside \\(0, 1\\]" ${hd} --e 0)
refusal(hard_e_above_one HARD "--e: value 1\\.5 is outside \\(0, 1\\]" ${hd} --e 1.5)
refusal(hard_e_inf HARD "--e: value inf is outside \\(0, 1\\]" ${hd} --e inf)
refusal(hard_e_nan HARD "--e: value nan is outside \\(0, 1\\]" ${hd} --e nan)
refusal(hard_e_wall_zero HARD "--e-wall: value 0 is outside \\(0, 1\\]" ${hd} --e-wall 0)
refusal(hard_e_wall_above_one HARD "--e-wall: value 1\\.01 is outside \\(0, 1\\]" ${hd} --e-wall 1.01)
refusal(hard_e_wall_periodic HARD "--e-wall 0\\.8 needs plates[^\n]*--geometry slab"
  ${h} --density 0.5 --geometry periodic --e 0.9 --e-wall 0.8)
# Rough spheres: the tangential restitutions, frictions and inertia by range; the flags that
# describe spins without a rough --beta, wall values without plates, and a rough sink.
refusal(hard_beta_above_one HARD "--beta: value 1\\.5 is outside \\[-1, 1\\]" ${hd} --beta 1.5)
refusal(hard_beta_nan HARD "--beta: value nan is outside \\[-1, 1\\]" ${hd} --beta nan)
refusal(hard_beta_wall_below HARD "--beta-wall: value -1\\.2 is outside \\[-1, 1\\]" ${hd} --beta-wall -1.2)
refusal(hard_mu_negative HARD "--mu: value -0\\.1 is outside \\[0, 1e6\\]" ${hd} --beta 0 --mu -0.1)
refusal(hard_mu_wall_inf HARD "--mu-wall: value inf is outside \\[0, 1e6\\]" ${hd} --beta 0 --mu-wall inf)
refusal(hard_inertia_above HARD "--inertia: value 0\\.7 is outside \\(0, 0\\.666" ${hd} --beta 0 --inertia 0.7)
refusal(hard_inertia_zero HARD "--inertia: value 0 is outside \\(0, 0\\.666" ${hd} --beta 0 --inertia 0)
refusal(hard_mu_smooth HARD "--mu describes rough spheres; allowed only with --beta or --beta-wall above -1"
  ${hd} --mu 0.3)
refusal(hard_inertia_smooth HARD "--inertia describes rough spheres" ${hd} --inertia 0.5)
refusal(hard_beta_wall_periodic HARD "--beta-wall needs plates[^\n]*--geometry slab"
  ${h} --density 0.5 --geometry periodic --beta 0.2 --beta-wall 0)
refusal(hard_mu_wall_periodic HARD "--mu-wall needs plates[^\n]*--geometry slab"
  ${h} --density 0.5 --geometry periodic --beta 0.2 --mu 0.1 --mu-wall 0.3)
refusal(hard_rough_sink HARD "--beta 0\\.2, --beta-wall 0\\.2: the global sink keeps collisions elastic and smooth"
  ${hd} --beta 0.2 --forcing global-kick --dissipation global-sink)
refusal(hard_rough_elastic_forced HARD "--forcing global-kick with elastic collisions and no sink heats without bound"
  ${hd} --beta 1 --forcing global-kick)
refusal(hard_forcing_without_dissipation HARD
  "--forcing global-kick with elastic collisions and no sink heats without bound; give --e < 1"
  ${hd} --forcing global-kick)
refusal(hard_forcing_elastic_periodic HARD
  "--forcing local-kick with elastic collisions and no sink heats without bound"
  ${h} --density 0.5 --geometry periodic --forcing local-kick --e-wall 0.9)
refusal(hard_kick_without_forcing HARD "--kick 0\\.2 given without a --forcing" ${hd} --kick 0.2)
refusal(hard_kicks_per_collision_without_pair_kicks HARD
  "--kicks-per-collision 3 with --forcing hot-wall: pair kicks come only with --forcing global-kick"
  ${hd} --e 0.9 --forcing hot-wall --kicks-per-collision 3)
refusal(hard_sink_without_forcing HARD "--dissipation global-sink needs a --forcing"
  ${hd} --dissipation global-sink)
refusal(hard_sink_inelastic HARD
  "--e 0\\.9, --e-wall 0\\.9: the global sink keeps collisions elastic; allowed: --e 1 and --e-wall 1"
  ${hd} --e 0.9 --forcing global-kick --dissipation global-sink)
refusal(hard_sink_inelastic_wall HARD "--e 1, --e-wall 0\\.9: the global sink keeps collisions elastic"
  ${hd} --e-wall 0.9 --forcing global-kick --dissipation global-sink)
refusal(hard_hot_wall_periodic HARD "--forcing hot-wall needs plates; allowed only with --geometry slab"
  ${h} --density 0.5 --geometry periodic --e 0.9 --forcing hot-wall)
refusal(hard_forcing_unknown HARD "--forcing: [^\n]*sideways[^\n]*none,global-kick,local-kick,hot-wall,vibrated"
  ${hd} --forcing sideways)
# Vibrated plates: a small vibrated scene asking for every output, the maps included.
set(hv --n 300 --density 0.6 --json --write-scene s.toml --checkpoint c.ckpt --snapshot p.csv
  --fields f.csv --forcing vibrated --e 0.9)
refusal(hard_vibrated_elastic HARD "--forcing vibrated with elastic collisions heats without bound"
  ${h} --density 0.6 --forcing vibrated)
refusal(hard_vibrated_periodic HARD "--forcing vibrated needs plates; allowed only with --geometry slab"
  ${h} --density 0.5 --geometry periodic --e 0.9 --forcing vibrated)
refusal(hard_vibrated_sink HARD "--forcing vibrated loses energy in its collisions; allowed only with --dissipation inelastic"
  ${h} --density 0.6 --forcing vibrated --dissipation global-sink)
refusal(hard_vibrated_kick HARD "--kick 0\\.1 with --forcing vibrated: the plates are the drive" ${hv} --kick 0.1)
refusal(hard_vibrated_sample_every HARD "--sample-every with --forcing vibrated" ${hv} --sample-every 2)
refusal(hard_vibrated_tc_zero HARD "--tc 0 with --forcing vibrated; allowed: \\(0, inf\\)" ${hv} --tc 0)
refusal(hard_frequency_without_vibrated HARD
  "--frequency, --gamma-accel, --gravity, --diameter, --settle, --time and --bin describe vibrated plates; allowed only with --forcing vibrated"
  ${hd} --frequency 50)
refusal(hard_fields_without_vibrated HARD "--fields: the maps come with --forcing vibrated"
  ${hd} --fields f.csv)
refusal(hard_frequency_zero HARD "--frequency: value 0 is outside \\(0, 1e6\\]" ${hv} --frequency 0)
refusal(hard_gamma_accel_negative HARD "--gamma-accel: value -1 is outside \\[0, 1e3\\]"
  ${hv} --gamma-accel -1)
refusal(hard_gravity_zero HARD "--gravity: value 0 is outside \\(0, 1e6\\]" ${hv} --gravity 0)
refusal(hard_diameter_nan HARD "--diameter: value nan is outside \\(0, 1\\]" ${hv} --diameter nan)
refusal(hard_settle_negative HARD "--settle: value -1 is outside \\[0, 1e9\\]" ${hv} --settle -1)
refusal(hard_time_inf HARD "--time: value inf is outside \\(0, 1e9\\]" ${hv} --time inf)
refusal(hard_settle_and_equilibrate HARD "give --settle \\(seconds\\) or --equilibrate \\(collisions\\), not both"
  ${hv} --settle 0.1 --equilibrate 10)
refusal(hard_time_and_collisions HARD "give --time \\(seconds\\) or --collisions, not both"
  ${hv} --time 0.1 --collisions 10)
refusal(hard_bin_above_side HARD "--bin: value 1000 is outside \\[L/8192, L\\] = \\[0\\.00206[0-9]*, 16\\.9"
  ${hv} --bin 1000)
refusal(hard_bin_too_many HARD "--bin: value 1e-6 is outside \\[L/8192, L\\]" ${hv} --bin 1e-6)
refusal(hard_kicks_per_collision_above HARD "--kicks-per-collision: value 1e4 is outside \\(0, 100\\]"
  ${hd} --e 0.9 --forcing global-kick --kicks-per-collision 1e4)
refusal(hard_collisions_negative_range HARD "--collisions: value -1 is outside \\[0, 2\\^63\\)"
  ${hd} --collisions -1)
refusal(hard_bin_zero HARD "--bin: value 0 is outside \\(0, 1e9\\]" ${hv} --bin 0)
refusal(hard_dissipation_unknown HARD "--dissipation: [^\n]*friction[^\n]*inelastic,global-sink"
  ${hd} --dissipation friction)
refusal(hard_geometry_unknown HARD "--geometry: [^\n]*box[^\n]*slab,periodic" ${hd} --geometry box)
refusal(hard_neighbors_unknown HARD "--neighbors: [^\n]*verlet[^\n]*cells,list" ${hd} --neighbors verlet)
refusal(hard_skin_zero HARD "--skin: value 0 is outside \\(0, 1\\]" ${hd} --skin 0)
refusal(hard_skin_nan HARD "--skin: value nan is outside \\(0, 1\\]" ${hd} --skin nan)
refusal(hard_tc_negative HARD "--tc: value -1 is outside \\[0, inf\\)" ${hd} --tc -1)
refusal(hard_tc_nan HARD "--tc: value nan is outside \\[0, inf\\)" ${hd} --tc nan)
refusal(hard_kick_zero HARD "--kick: value 0 is outside \\(0, 1e6\\]"
  ${hd} --e 0.9 --forcing global-kick --kick 0)
refusal(hard_kick_nan HARD "--kick: value nan is outside \\(0, 1e6\\]"
  ${hd} --e 0.9 --forcing global-kick --kick nan)
refusal(hard_kicks_per_collision_inf HARD "--kicks-per-collision: value inf is outside \\(0, 100\\]"
  ${hd} --e 0.9 --forcing global-kick --kicks-per-collision inf)
refusal(hard_sample_every_zero HARD "--sample-every: value 0 is outside \\(0, 1e6\\]"
  ${hd} --sample-every 0)
refusal(hard_seed_negative HARD "--seed: value -1 is outside \\[0, " ${hd} --seed -1)
refusal(hard_seed_fraction HARD "--seed[^\n]*1\\.5" ${hd} --seed 1.5)
# Whole numbers are read in decimal and must fit their type: no 0x prefix, no silent clamp.
refusal(hard_seed_above_type HARD "--seed: value 18446744073709551616 is outside \\[0, 2\\^64\\)"
  ${hd} --seed 18446744073709551616)
refusal(hard_seed_hex HARD "--seed: '0x10' is not a whole number in \\[0, 2\\^64\\)" ${hd} --seed 0x10)
refusal(hard_n_hex HARD "--n: '0x12c' is not a whole number" --density 0.7 --json --n 0x12c)
refusal(hard_collisions_above_type HARD "--collisions: value 1e19 is outside \\[0, 2\\^63\\)"
  ${hd} --collisions 1e19)
# Outputs: an empty path, and two outputs naming one file (by two spellings), are refused first.
refusal(hard_checkpoint_empty HARD "--checkpoint: the path is empty"
  --scene "${inputs}/hard_empty_checkpoint.toml" --json)
refusal(hard_same_output HARD "--checkpoint and --trajectory name the same file"
  --n 300 --density 0.7 --json --checkpoint ./x.xyz --trajectory x.xyz)
refusal(soft_same_output SOFT "--fields and --positions name the same file"
  --n 150 --l 16 --json --fields f.csv --positions f.csv)
refusal(sweep_same_output SWEEP "--out and --fit-out name the same file"
  --density 0.7 --n 300 --out o.csv --fit-out o.csv)
refusal(hard_sample_every_beyond_run HARD
  "--sample-every 1000000: a sample every 300000000 collisions[^\n]*no sample would be taken"
  ${hd} --sample-every 1e6)
refusal(hard_scene_resume HARD "the key 'resume' cannot be set in a scene file"
  --scene "${inputs}/hard_resume.toml" --json --checkpoint c.ckpt)
refusal(hard_equilibrate_negative HARD "--equilibrate: value -1 is outside \\[0, 2\\^63\\)" ${hd} --equilibrate -1)
refusal(hard_collisions_fraction HARD "--collisions: [^\n]*1\\.5" --n 300 --density 0.7 --json
  --collisions 1.5)
refusal(hard_checkpoint_every_text HARD
  "--checkpoint-every: '5parsecs' is neither a number of collisions in \\(0, 1e15\\] nor a duration"
  ${hd} --checkpoint-every 5parsecs)
refusal(hard_checkpoint_every_zero HARD "--checkpoint-every: '0' is neither" ${hd} --checkpoint-every 0)
refusal(hard_checkpoint_every_alone HARD "--checkpoint-every needs --checkpoint FILE"
  --n 300 --density 0.7 --json --checkpoint-every 10)
refusal(hard_every_zero HARD "--every: [^\n]*0[^\n]*1" ${hd} --trajectory t.xyz --every 0)
refusal(hard_trajectory_extension HARD
  "parameter 'trajectory' = 't\\.foo' has no known extension; allowed: \\.xyz or \\.extxyz"
  ${hd} --trajectory t.foo)
refusal(hard_resume_with_scene_flag HARD "--resume excludes --density|--density excludes --resume"
  --resume "${inputs}/hard.ckpt" --density 0.7 --json --checkpoint c.ckpt)
refusal(hard_resume_missing HARD "checkpoint [^\n]*missing\\.ckpt refused: it cannot be opened"
  --resume "${inputs}/missing.ckpt" --json --checkpoint c.ckpt)
refusal(hard_resume_other_runner HARD "not written by granlayer-hard"
  --resume "${inputs}/soft.ckpt" --json --checkpoint c.ckpt)
refusal(hard_snapshot_directory HARD "--snapshot: [^\n]*inputs is a directory"
  --n 300 --density 0.7 --json --snapshot "${inputs}")
refusal(hard_quiet_and_progress HARD "--quiet excludes --progress|--progress excludes --quiet"
  ${hd} --quiet --progress)
refusal(hard_unknown_flag HARD "frobnicate" ${hd} --frobnicate)
refusal(hard_scene_long_value HARD "--geometry: x+\\.\\.\\. \\(10000000 characters\\) not in \\{slab,periodic\\}"
  --scene "${inputs}/long_value.toml" --json --checkpoint c.ckpt)
refusal(hard_scene_long_key HARD "unknown key 'x+\\.\\.\\. \\(10000002 characters\\)"
  --scene "${inputs}/long_key.toml" --json --checkpoint c.ckpt)

# granlayer-soft: 150 spheres for 0.03 s (a few seconds) if a refusal fails to happen.
set(s_out --json --write-scene s.toml --checkpoint c.ckpt --trajectory t.xyz --fields f.csv
  --positions p.csv)
set(st --time 0.02 --settle 0.01 ${s_out})
set(s --n 150 --l 16 ${st})
refusal(soft_too_many_spheres SOFT
  "--n, --l: density 4\\.464[0-9]* is outside \\(0, 1\\.151891[0-9]*\\]: the close packing at --gap 1\\.75"
  --n 2000 --l 16 ${st})
refusal(soft_close_packing_of_gap SOFT
  "--n, --l: density 1\\.171[0-9]* is outside \\(0, 1\\.154700[0-9]*\\]: the close packing at --gap 1 "
  --n 300 --l 16 --gap 1 ${st})
refusal(soft_layered_start SOFT
  "--n, --l: 515 spheres at density 1\\.1495[0-9]* do not fit the layered start[^\n]*at most 512"
  --n 515 --l 16 ${st})
refusal(soft_n_zero SOFT "--n: value 0 is outside \\[1, 1e7\\]" --n 0 --l 16 ${st})
refusal(soft_n_nan SOFT "--n: value nan is outside \\[1, 1e7\\]" --n nan --l 16 ${st})
refusal(soft_l_below_three SOFT "--l: value 2 is outside \\[3, 1e4\\]" --n 1 --l 2 ${st})
refusal(soft_l_nan SOFT "--l: value nan is outside \\[3, 1e4\\]" --n 1 --l nan ${st})
refusal(soft_gap_below_one SOFT "--gap: value 0\\.9 is outside \\[1, 10\\]" ${s} --gap 0.9)
refusal(soft_gap_inf SOFT "--gap: value inf is outside \\[1, 10\\]" ${s} --gap inf)
refusal(soft_diameter_zero SOFT "--diameter: value 0 is outside \\(0, 1\\]" ${s} --diameter 0)
refusal(soft_frequency_zero SOFT "--frequency: value 0 is outside \\(0, 1e6\\]" ${s} --frequency 0)
refusal(soft_frequency_nan SOFT "--frequency: value nan is outside \\(0, 1e6\\]" ${s} --frequency nan)
refusal(soft_frequency_inf_in_scene SOFT "--frequency: value inf is outside \\(0, 1e6\\]"
  --scene "${inputs}/soft_inf.toml" ${st})
refusal(soft_gamma_accel_negative SOFT "--gamma-accel: value -1 is outside \\[0, 1e3\\]"
  ${s} --gamma-accel -1)
refusal(soft_amplitude_negative SOFT "--amplitude: value -1e-4 is outside \\[0, 1\\]" ${s} --amplitude -1e-4)
refusal(soft_gamma_accel_and_amplitude SOFT "--gamma-accel excludes --amplitude|--amplitude excludes --gamma-accel"
  ${s} --gamma-accel 3 --amplitude 1e-4)
refusal(soft_gamma_accel_without_gravity SOFT
  "--gamma-accel 3 is the plate acceleration in units of g and means nothing with --gravity 0"
  ${s} --gravity 0)
refusal(soft_gravity_negative SOFT "--gravity: value -9\\.8 is outside \\[0, 1e4\\]" ${s} --gravity -9.8)
refusal(soft_gravity_nan SOFT "--gravity: value nan is outside \\[0, 1e4\\]" ${s} --gravity nan)
refusal(soft_young_zero SOFT "--young: value 0 is outside \\(0, 1e15\\]" ${s} --young 0)
refusal(soft_young_inf SOFT "--young: value inf is outside \\(0, 1e15\\]" ${s} --young inf)
refusal(soft_gamma_n_negative SOFT "--gamma-n: value -1 is outside \\[0, 1e9\\]" ${s} --gamma-n -1)
refusal(soft_gamma_n_overdamped SOFT "--gamma-n: [^\n]*overdamps" ${s} --gamma-n 5000)
refusal(soft_gamma_s_nan SOFT "--gamma-s: value nan is outside \\[0, 1e9\\]" ${s} --gamma-s nan)
refusal(soft_wall_young_zero SOFT "--wall-young: value 0 is outside \\(0, 1e15\\]" ${s} --wall-young 0)
refusal(soft_wall_gamma_n_negative SOFT "--wall-gamma-n: value -1 is outside \\[0, 1e9\\]"
  ${s} --wall-gamma-n -1)
refusal(soft_wall_gamma_s_inf SOFT "--wall-gamma-s: value inf is outside \\[0, 1e9\\]"
  ${s} --wall-gamma-s inf)
refusal(soft_mu_negative SOFT "--mu: value -0\\.1 is outside \\[0, 1e3\\]" ${s} --mu -0.1)
refusal(soft_mu_wall_nan SOFT "--mu-wall: value nan is outside \\[0, 1e3\\]" ${s} --mu 0.5 --mu-wall nan)
refusal(soft_mu_wall_without_mu SOFT "--mu-wall requires --mu" ${s} --mu-wall 0.5)
refusal(soft_tangential_stiffness_negative SOFT
  "--tangential-stiffness: value -1 is outside \\[0, 1e15\\]" ${s} --mu 0.5 --tangential-stiffness -1)
refusal(soft_wall_tangential_stiffness_without_mu SOFT "--wall-tangential-stiffness requires --mu"
  ${s} --wall-tangential-stiffness 1e6)
refusal(soft_mu_with_threads SOFT "--threads: value 2 with --mu is outside \\[1, 1\\]"
  ${s} --mu 0.5 --threads 2)
refusal(soft_tangential_stiffness_unstable SOFT
  "--steps-per-contact: [^\n]*stability limit[^\n]*tangential spring between spheres"
  ${s} --mu 0.5 --tangential-stiffness 1e13)
refusal(soft_restitution_zero SOFT "--restitution: value 0 is outside \\(0, 1\\]" ${s} --restitution 0)
refusal(soft_restitution_above_one SOFT "--restitution: value 1\\.1 is outside \\(0, 1\\]" ${s} --restitution 1.1)
refusal(soft_restitution_and_young SOFT "--restitution excludes --young|--young excludes --restitution"
  ${s} --restitution 0.9 --young 1e7)
refusal(soft_contact_time_and_gamma_n SOFT "--contact-time excludes --gamma-n|--gamma-n excludes --contact-time"
  ${s} --contact-time 1e-3 --gamma-n 100)
refusal(soft_contact_time_short SOFT "--contact-time: value 1e-8 is outside \\[1e-7, 1\\]"
  ${s} --contact-time 1e-8)
refusal(soft_steps_per_contact_one SOFT "--steps-per-contact: value 1 is outside \\[2, 1e6\\]"
  ${s} --steps-per-contact 1)
refusal(soft_skin_negative SOFT "--skin: value -0\\.1 is outside \\[0, 2\\]" ${s} --skin -0.1)
refusal(soft_overlap_limit_zero SOFT "--overlap-limit: value 0 is outside \\(0, 1\\]" ${s} --overlap-limit 0)
refusal(soft_time_zero SOFT "--time: value 0 is outside \\(0, 1e6\\]" --n 150 --l 16 --time 0 ${s_out})
refusal(soft_time_inf SOFT "--time: value inf is outside \\(0, 1e6\\]" --n 150 --l 16 --time inf ${s_out})
refusal(soft_settle_negative SOFT "--settle: value -1 is outside \\[0, 1e6\\]"
  --n 150 --l 16 --time 0.02 --settle -1 ${s_out})
refusal(soft_sample_every_zero SOFT "--sample-every: value 0 is outside \\(0, 1e6\\]"
  ${s} --sample-every 0)
refusal(soft_seed_negative SOFT "--seed: value -1 is outside \\[0, " ${s} --seed -1)
refusal(soft_threads_zero SOFT "--threads: value 0 is outside \\[1, 1024\\]" ${s} --threads 0)
refusal(soft_threads_hex SOFT "--threads: '0x2' is not a whole number" ${s} --threads 0x2)
refusal(soft_material_density_zero SOFT "--material-density: value 0 is outside \\(0, 1e5\\]"
  ${s} --material-density 0)
refusal(soft_bin_above_l SOFT "--bin: value 20 is outside \\[L/8192, L\\] = \\[0\\.001953125, 16\\] sigma"
  ${s} --bin 20)
refusal(soft_bin_too_many SOFT "--bin: value 1e-6 is outside \\[L/8192, L\\] = \\[0\\.001953125, 16\\] sigma"
  ${s} --bin 1e-6)
refusal(soft_bin_zero SOFT "--bin: value 0 is outside \\(0, 1e4\\]" ${s} --bin 0)
refusal(soft_checkpoint_every_text SOFT
  "--checkpoint-every: 'often' is neither a number of time steps in \\(0, 1e15\\] nor a duration"
  ${s} --checkpoint-every often)
refusal(soft_every_zero SOFT "--every: [^\n]*0[^\n]*1" ${s} --every 0)
refusal(soft_trajectory_extension SOFT
  "--trajectory: [^\n]*'t\\.csv' has no known extension; allowed: \\.xyz or \\.extxyz"
  --n 150 --l 16 --time 0.02 --settle 0.01 --json --checkpoint c.ckpt --trajectory t.csv)
refusal(soft_resume_with_scene_flag SOFT "--resume excludes --n|--n excludes --resume"
  --resume "${inputs}/soft.ckpt" --n 100 --json --checkpoint c.ckpt)
refusal(soft_resume_other_runner SOFT "not written by granlayer-soft"
  --resume "${inputs}/hard.ckpt" --json --checkpoint c.ckpt)
refusal(soft_fields_directory SOFT "--fields: [^\n]*inputs is a directory"
  --n 150 --l 16 --time 0.02 --settle 0.01 --json --fields "${inputs}")
refusal(soft_forcing_unknown SOFT "--forcing: shaken not in \\{vibrated,global-kick,local-kick\\}"
  ${s} --forcing shaken)
refusal(soft_kick_with_vibrated SOFT
  "--kick 0\\.02 given with --forcing vibrated; allowed only with --forcing global-kick or local-kick"
  ${s} --kick 0.02)
refusal(soft_kick_rate_with_vibrated SOFT "--kick-rate 50 given with --forcing vibrated; allowed only"
  ${s} --forcing vibrated --kick-rate 50)
refusal(soft_kick_zero SOFT "--kick: value 0 is outside \\(0, 1e3\\]" ${s} --forcing global-kick --kick 0)
refusal(soft_kick_nan SOFT "--kick: value nan is outside \\(0, 1e3\\]" ${s} --forcing local-kick --kick nan)
refusal(soft_kick_rate_zero SOFT "--kick-rate: value 0 is outside \\(0, 1e12\\]"
  ${s} --forcing global-kick --kick-rate 0)
refusal(soft_kick_rate_inf SOFT "--kick-rate: value inf is outside \\(0, 1e12\\]"
  ${s} --forcing global-kick --kick-rate inf)
refusal(soft_kick_rate_above_one_per_step SOFT
  "--kick-rate: [^\n]*'kick_rate' = 1000000 gives 14\\.06[0-9]* pair kicks per sphere per time step[^\n]*allowed: \\(0, 1/dt\\] = \\(0, 71105\\.0[0-9]*\\]"
  ${s} --forcing global-kick --kick-rate 1e6)
refusal(soft_amplitude_with_kicks SOFT
  "--amplitude 0\\.0001 with --forcing global-kick: the kicks drive the layer and the plates stand still; allowed only with --forcing vibrated"
  ${s} --forcing global-kick --amplitude 1e-4)
refusal(soft_gamma_accel_with_kicks SOFT "--gamma-accel 2 with --forcing local-kick: [^\n]*plates stand still"
  --n 300 --l 16 ${st} --forcing local-kick --gamma-accel 2)
refusal(soft_frequency_with_kicks SOFT "--frequency 50 with --forcing global-kick: [^\n]*plates stand still"
  ${s} --forcing global-kick --frequency 50)
refusal(soft_kicks_one_sphere SOFT "--n 1 with --forcing global-kick: pair kicks need at least 2 spheres"
  --n 1 --l 16 ${st} --forcing global-kick)
refusal(soft_local_kicks_spaced_start SOFT
  "--forcing local-kick: no two spheres of the layered start \\(--n 150 in --l 16\\) are within \\(1 \\+ --skin\\) sigma = 1\\.3 sigma[^\n]*allowed: --skin 0\\.47 or more"
  ${s} --forcing local-kick)
refusal(soft_resume_with_kick SOFT "--resume excludes --kick|--kick excludes --resume"
  --resume "${inputs}/soft.ckpt" --kick 0.1 --json --checkpoint c.ckpt)
refusal(soft_unknown_flag SOFT "frobnicate" ${s} --frobnicate)

# granlayer-sweep: one point of 300 spheres if a refusal fails to happen.
set(w --n 300 --collisions-per-sphere 5 --out o.csv --write-scene s.toml --fit-out f.csv)
set(w_range "is outside \\(0, 1\\.151891[0-9]*\\]: the close packing at --height 1\\.75")
refusal(sweep_density_above_close_packing SWEEP
  "the point density=1\\.3 [^\n]*is refused: --density: value 1\\.3 ${w_range}" ${w} --density 0.7,1.3)
refusal(sweep_density_above_list_range SWEEP "--density: value 1\\.6 is outside \\(0, 1\\.5\\]"
  ${w} --density 1.6)
refusal(sweep_density_nan SWEEP "--density: 'nan' is not a number" ${w} --density nan)
refusal(sweep_density_missing SWEEP "--density \\(or --points\\) is required" ${w})
refusal(sweep_range_steps SWEEP "--density: STOP - START must be a whole number of STEPs" ${w} --density 0.7:0.8:0.03)
refusal(sweep_range_reversed SWEEP "--density: a range START:STOP:STEP needs STEP > 0 and STOP >= START"
  ${w} --density 0.8:0.7:0.01)
refusal(sweep_range_form SWEEP "--density: a range is START:STOP:STEP, got '0\\.7:0\\.8'" ${w} --density 0.7:0.8)
refusal(sweep_e_zero SWEEP "--e: value 0 is outside \\(0, 1\\]" ${w} --density 0.7 --e 0.9,0)
refusal(sweep_e_wall_inf SWEEP "--e-wall: 'inf' is not a number" ${w} --density 0.7 --e-wall inf)
refusal(sweep_kick_zero SWEEP "--kick: value 0 is outside \\(0, 1e6\\]"
  ${w} --density 0.7 --e 0.9 --forcing global-kick --kick 0)
refusal(sweep_kick_without_forcing SWEEP "--kick 0\\.2 given without a --forcing" ${w} --density 0.7 --kick 0.2)
refusal(sweep_forcing_unknown SWEEP "--forcing: 'sideways' is not one of none, global-kick, local-kick, hot-wall"
  ${w} --density 0.7 --forcing sideways)
refusal(sweep_dissipation_unknown SWEEP "--dissipation: 'friction' is not one of inelastic, global-sink"
  ${w} --density 0.7 --dissipation friction)
refusal(sweep_forcing_without_dissipation SWEEP
  "forcing=global-kick dissipation=inelastic is refused: [^\n]*heats without bound"
  ${w} --density 0.7 --forcing none,global-kick)
refusal(sweep_sink_inelastic SWEEP "is refused: --e 0\\.9, --e-wall 0\\.9: the global sink keeps collisions elastic"
  ${w} --density 0.7 --e 0.9 --forcing global-kick --dissipation global-sink)
refusal(sweep_e_wall_periodic SWEEP "--e-wall 0\\.8 needs plates"
  ${w} --density 0.5 --geometry periodic --e 0.9 --e-wall 0.8)
refusal(sweep_seed_fraction SWEEP "--seed: 1\\.5 is not a whole number" ${w} --density 0.7 --seed 1,1.5)
refusal(sweep_seed_negative SWEEP "--seed: value -1 is outside \\[0, " ${w} --density 0.7 --seed -1)
refusal(sweep_shard_range SWEEP "--shard K/M needs M >= 1 and 0 <= K < M, got '2/2'" ${w} --density 0.7 --shard 2/2)
refusal(sweep_shard_text SWEEP "--shard: expected K/M \\(two whole numbers\\), got 'half'"
  ${w} --density 0.7 --shard half)
refusal(sweep_jobs_zero SWEEP "--jobs: value 0 is outside \\[1, 4096\\]" ${w} --density 0.7 --jobs 0)
refusal(sweep_jobs_above SWEEP "--jobs: value 1e5 is outside \\[1, 4096\\]" ${w} --density 0.7 --jobs 1e5)
refusal(sweep_seed_large SWEEP "--seed: value 18446744073709551616 is outside \\[0, 9e15\\]"
  ${w} --density 0.7 --seed 18446744073709551616)
refusal(sweep_out_directory SWEEP "--out: [^\n]*inputs is a directory; give a file name"
  --density 0.7 --out "${inputs}")
refusal(sweep_n_and_l SWEEP "--n excludes --l|--l excludes --n" ${w} --density 0.7 --l 20)
refusal(sweep_l_too_small SWEEP "--l: value 3 is outside \\(4\\.8, inf\\)"
  --l 3 --out o.csv --write-scene s.toml --density 0.5)
refusal(sweep_height_below_one SWEEP "--height: value 0\\.5 is outside \\[1, 10\\]" ${w} --density 0.7 --height 0.5)
refusal(sweep_equilibrate_nan SWEEP "--equilibrate-per-sphere: value nan is outside \\[0, inf\\)"
  ${w} --density 0.7 --equilibrate-per-sphere nan)
refusal(sweep_tc_negative SWEEP "--tc: value -1 is outside \\[0, inf\\)" ${w} --density 0.7 --tc -1)
refusal(sweep_out_missing SWEEP "--out is required" --n 300 --write-scene s.toml --density 0.7)
refusal(sweep_no_fit_and_fit_out SWEEP "--no-fit excludes --fit-out|--fit-out excludes --no-fit"
  ${w} --density 0.7 --no-fit)
refusal(sweep_fit_only_and_no_fit SWEEP "--no-fit excludes --fit-only|--fit-only excludes --no-fit"
  --fit-only "${inputs}/points.csv" --no-fit --write-scene s.toml)
refusal(sweep_fit_only_and_out SWEEP "--fit-only runs nothing: give no --out or --density with it"
  --fit-only "${inputs}/points.csv" --out o.csv --write-scene s.toml)
refusal(sweep_points_refused_row SWEEP
  "--points: [^\n]*points\\.csv, line 2: [^\n]*the global sink keeps collisions elastic"
  --points "${inputs}/points.csv" --forcing global-kick --dissipation global-sink ${w})
refusal(sweep_points_missing SWEEP "--points: [^\n]*missing\\.csv" ${w} --points "${inputs}/missing.csv")
refusal(sweep_unknown_flag SWEEP "frobnicate" ${w} --density 0.7 --frobnicate)
refusal(sweep_points_column_twice SWEEP "--points: [^\n]*points_twice\\.csv, line 1: the column 'e' appears twice"
  ${w} --points "${inputs}/points_twice.csv")
refusal(sweep_jobs_hex SWEEP "--jobs: '0x4' is not a whole number" ${w} --density 0.7 --jobs 0x4)

# Every flag of each --help is in that program's table (docs/parameters.md, "## granlayer-X").
if(NOT EXISTS "${DOCS}")
  message(FATAL_ERROR "refusals.cmake: give -DDOCS=<docs/parameters.md>")
endif()
file(READ "${DOCS}" docs)
foreach(pair "HARD;granlayer-hard" "SOFT;granlayer-soft" "SWEEP;granlayer-sweep")
  list(GET pair 0 program)
  list(GET pair 1 title)
  execute_process(COMMAND "${${program}}" --help OUTPUT_VARIABLE help RESULT_VARIABLE code)
  parameters_section("${docs}" "${title}" section failures)
  if(section STREQUAL "")
    continue()
  endif()
  string(REGEX MATCHALL "--[a-z][-a-z0-9]*" flags "${help}")
  list(REMOVE_DUPLICATES flags)
  foreach(flag ${flags})
    string(FIND "${section}" "`${flag}`" at)
    if(at EQUAL -1)
      string(APPEND failures "\n${title} ${flag} (in its --help) is not in the ${title} table of ${DOCS}")
    endif()
  endforeach()
endforeach()

if(failures)
  message(FATAL_ERROR "refusals: of ${cases} bad command lines, these were not refused as they should be:${failures}")
endif()
message(STATUS "refusals: ${cases} bad command lines refused, every --help flag documented")
