# Example programs: each is a narrated tutorial and is also run as a test. They need the library
# (and so Eigen) and nothing else.
function(granlayer_example name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE granlayer::granlayer granlayer_warnings granlayer_programs)
  if(GRANLAYER_BUILD_TESTS)
    add_test(NAME example.${name} COMMAND ${name} ${ARGN})
    set_tests_properties(example.${name} PROPERTIES LABELS example)
  endif()
endfunction()

granlayer_example(granlayer-demo 01_place_and_measure.cpp)
granlayer_example(granlayer-tutorial-02 02_soft_time_step.cpp --quick)
granlayer_example(granlayer-tutorial-03 03_compose_event_driven.cpp --quick)
granlayer_example(granlayer-tutorial-04 04_compose_soft.cpp --quick)
granlayer_example(granlayer-tutorial-05 05_vibrated_event_driven.cpp --quick)
granlayer_example(granlayer-tutorial-06 06_rough_cooling.cpp --quick)
granlayer_example(granlayer-tutorial-07 07_binary_mixture.cpp --quick)

# The runners (granlayer-hard, -soft, -sweep) and the dependencies only they need.
if(GRANLAYER_BUILD_RUNNERS)
  add_subdirectory(runners)
endif()
