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
  set_tests_properties(runner.hard.slab runner.hard.periodic runner.hard.list
    runner.hard.refuses_bad_density
    runner.hard.refuses_unknown_flag PROPERTIES LABELS runner)
endif()
