find_package(Catch2 2.13 REQUIRED)
include(Catch)

# One executable per test folder; Catch2's prebuilt main keeps each rebuild short.
function(granlayer_test_executable name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE granlayer::granlayer granlayer_warnings granlayer_programs
    Catch2::Catch2WithMain)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  # Threads that wait by spinning starve each other when tests run side by side on few cores.
  # `--warn NoTests` fails a test whose name Catch cannot match (a ';' in a name splits it
  # for CTest), instead of passing it with nothing run.
  catch_discover_tests(${name} EXTRA_ARGS --warn NoTests
    PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
endfunction()

file(GLOB unit_sources CONFIGURE_DEPENDS unit/*.cpp)
granlayer_test_executable(granlayer_unit_tests unit ${unit_sources})
# The spinning barrier's test starts its own threads.
find_package(Threads REQUIRED)
target_link_libraries(granlayer_unit_tests PRIVATE Threads::Threads)

file(GLOB static_sources CONFIGURE_DEPENDS static/*.cpp)
granlayer_test_executable(granlayer_static_tests static ${static_sources})

file(GLOB physics_sources CONFIGURE_DEPENDS physics/*.cpp)
granlayer_test_executable(granlayer_physics_tests physics ${physics_sources})

# Hard cases (collapse, jamming, grazing and simultaneous contacts, long runs, stiff springs,
# randomised scenes): `ctest -L stability`. Part of the default suite.
file(GLOB stability_sources CONFIGURE_DEPENDS stability/*.cpp)
# The runners' command-line helpers (examples/runners/common, included as "common/...") are
# fuzzed here too. They need only CLI11 (Debian libcli11-dev, header only), found here because
# the sanitize preset builds no runners; without CLI11 their test is left out.
find_package(CLI11 2.1 QUIET)
if(NOT CLI11_FOUND)
  list(FILTER stability_sources EXCLUDE REGEX "/runner_input_fuzz_test\\.cpp$")
endif()
if(stability_sources)
  granlayer_test_executable(granlayer_stability_tests stability ${stability_sources})
  if(CLI11_FOUND)
    target_link_libraries(granlayer_stability_tests PRIVATE CLI11::CLI11)
    target_include_directories(granlayer_stability_tests PRIVATE
      "${PROJECT_SOURCE_DIR}/examples/runners")
  endif()
endif()

# What must not compile, with the reason the library gives: the compiler's message is checked.
add_test(NAME static.frictional_needs_spin
  COMMAND "${CMAKE_CXX_COMPILER}" -std=c++20 -fsyntax-only "-I${PROJECT_SOURCE_DIR}/include"
    "-I$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,;-I>"
    "${CMAKE_CURRENT_SOURCE_DIR}/static/refused/frictional_without_spin.cpp"
  COMMAND_EXPAND_LISTS)
set_tests_properties(static.frictional_needs_spin PROPERTIES LABELS static
  PASS_REGULAR_EXPRESSION "needs spheres that spin")

# Long physics validations: their own label, left out of the default suite (ctest --preset long).
file(GLOB long_sources CONFIGURE_DEPENDS long/*.cpp)
granlayer_test_executable(granlayer_long_tests long ${long_sources})

# Every public header compiles on its own: one generated translation unit per header.
set(header_check_sources "")
foreach(header IN LISTS granlayer_headers)
  file(RELATIVE_PATH relative "${PROJECT_SOURCE_DIR}/include" "${header}")
  string(MAKE_C_IDENTIFIER "${relative}" stem)
  set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
  file(CONFIGURE OUTPUT "${source}" CONTENT "#include \"${relative}\"\n#include \"${relative}\"\n")
  list(APPEND header_check_sources "${source}")
endforeach()
add_library(granlayer_header_check OBJECT ${header_check_sources})
target_link_libraries(granlayer_header_check PRIVATE granlayer::granlayer granlayer_warnings)

# The installed package works for a separate project (find_package), and the source tree works
# through add_subdirectory. Both configure, build and run a small consumer.
add_test(NAME package.find_package
  COMMAND "${CMAKE_COMMAND}"
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_find -DMODE=find_package
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
    -P "${PROJECT_SOURCE_DIR}/test_package/run.cmake")
add_test(NAME package.add_subdirectory
  COMMAND "${CMAKE_COMMAND}"
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_subdir -DMODE=add_subdirectory
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
    -P "${PROJECT_SOURCE_DIR}/test_package/run.cmake")
set_tests_properties(package.find_package package.add_subdirectory PROPERTIES LABELS package)

# ASE itself reads the trajectories the writers produce: Debian's python3-ase, so the system
# interpreter (/usr/bin/python3), not whichever python3 comes first on PATH. Skipped when ASE is
# not installed (the script exits 77).
# Edits a checkpoint's value and sums the file again (runner.edited_checkpoints).
add_executable(granlayer_edit_checkpoint programs/edit_checkpoint.cpp)
target_link_libraries(granlayer_edit_checkpoint PRIVATE granlayer::granlayer granlayer_warnings)
add_executable(granlayer_trajectory_sample programs/write_trajectory_sample.cpp)
target_link_libraries(granlayer_trajectory_sample PRIVATE granlayer::granlayer granlayer_warnings
  granlayer_programs)
add_test(NAME trajectory.ase_reads_files
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/programs/read_trajectory_ase.py"
    $<TARGET_FILE:granlayer_trajectory_sample> "${CMAKE_CURRENT_BINARY_DIR}/trajectory_ase")
set_tests_properties(trajectory.ase_reads_files PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
