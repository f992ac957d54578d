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
