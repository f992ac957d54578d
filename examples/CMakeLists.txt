# Example programs: each is a narrated tutorial and is also run as a test.
function(granlayer_example name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE granlayer::granlayer granlayer_warnings)
  if(GRANLAYER_BUILD_TESTS)
    add_test(NAME example.${name} COMMAND ${name} ${ARGN})
    set_tests_properties(example.${name} PROPERTIES LABELS example)
  endif()
endfunction()

granlayer_example(granlayer-demo 01_place_and_measure.cpp)

# Runners: command-line programs installed with the library. Their options are parsed by CLI11
# (Debian libcli11-dev), which only the runners need.
find_package(CLI11 2.1 REQUIRED)
add_executable(granlayer-hard granlayer_hard.cpp)
target_link_libraries(granlayer-hard PRIVATE granlayer::granlayer granlayer_warnings CLI11::CLI11)
install(TARGETS granlayer-hard RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(GRANLAYER_BUILD_TESTS)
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
  set_tests_properties(runner.hard.slab runner.hard.periodic runner.hard.list
    runner.hard.refuses_bad_density
    runner.hard.refuses_unknown_flag runner.hard.global_kick runner.hard.local_kick_cells
    runner.hard.hot_wall_sink runner.hard.refuses_forcing_without_dissipation
    runner.hard.refuses_sink_without_forcing runner.hard.refuses_hot_wall_without_plates
    PROPERTIES LABELS runner)
endif()
