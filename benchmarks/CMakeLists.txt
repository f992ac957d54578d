find_package(benchmark REQUIRED)

# One executable per <topic>_benchmark.cpp. Each also runs as a test on its two smallest sizes
# with the shortest timing, so that a benchmark which no longer builds, throws or fails its own
# check is caught by the suite; the numbers of that run mean nothing. SkipWithError exits with
# status 0, hence the FAIL_REGULAR_EXPRESSION.
function(granlayer_benchmark topic)
  set(name ${topic}_benchmark)
  # An optional second argument replaces the smoke run's filter.
  set(filter "/(512|1024)$")
  if(ARGC GREATER 1)
    set(filter "${ARGV1}")
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE
    granlayer::granlayer granlayer_warnings granlayer_programs benchmark::benchmark)
  if(GRANLAYER_BUILD_TESTS)
    add_test(NAME benchmark.${topic}
      COMMAND ${name} --benchmark_min_time=0.001 "--benchmark_filter=${filter}")
    set_tests_properties(benchmark.${topic} PROPERTIES
      LABELS benchmark
      TIMEOUT 60
      FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
  endif()
endfunction()

granlayer_benchmark(cell_grid)
granlayer_benchmark(psi8)
granlayer_benchmark(event_queue)
granlayer_benchmark(prediction "FreeFlight|Candidates")
granlayer_benchmark(event_driven "SizeLadder.*/512/75$")
granlayer_benchmark(neighbor_update "/2048$")
granlayer_benchmark(soft_sphere "Step<Paper>/1|Forces|Rebuild|Integrator")
# granlayer-hard's measurement loop: runner code (examples/runners), there only with the runners.
if(GRANLAYER_BUILD_RUNNERS)
  granlayer_benchmark(runner "service:0/")
  target_link_libraries(runner_benchmark PRIVATE granlayer_runner_parts)
endif()
granlayer_benchmark(vibrated "PlateContact")

# Whole-program measurements of accuracy against cost (docs/accuracy.md, scripts/accuracy).
# Each prints CSV; the test runs its --quick form, to catch a program that no longer runs.
function(granlayer_accuracy_program topic)
  set(name accuracy_${topic})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE granlayer::granlayer granlayer_warnings granlayer_programs)
  if(GRANLAYER_BUILD_TESTS)
    add_test(NAME benchmark.accuracy_${topic} COMMAND ${name} --quick)
    set_tests_properties(benchmark.accuracy_${topic} PROPERTIES LABELS benchmark TIMEOUT 120)
  endif()
endfunction()

granlayer_accuracy_program(soft)
granlayer_accuracy_program(hard)
