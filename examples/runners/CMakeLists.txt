# Runners: command-line programs installed with the library. Their options are parsed by CLI11
# (Debian libcli11-dev), which only the runners need.
find_package(CLI11 2.1 REQUIRED)
# Scene files (--scene, --write-scene) are TOML, parsed by toml++ (Debian libtomlplusplus-dev, a
# compiled library there: its CMake package links libtomlplusplus.so).
find_package(tomlplusplus 3 REQUIRED)

# The runners' parts (common/: shared by the programs; hard/, soft/, sweep/: each program's own),
# included as "common/scene_file.hpp", "hard/hard_scene.hpp". The benchmarks and the program tests
# link this too.
add_library(granlayer_runner_parts INTERFACE)
target_include_directories(granlayer_runner_parts INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(granlayer_runner_parts INTERFACE
  granlayer::granlayer CLI11::CLI11 tomlplusplus::tomlplusplus)

# The programs land beside the tutorials (<build>/examples/), where the scripts and the guides
# look for them, all three in one directory.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/examples")

function(granlayer_runner name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE granlayer_runner_parts granlayer_warnings granlayer_programs)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

granlayer_runner(granlayer-hard hard/granlayer_hard.cpp)
granlayer_runner(granlayer-soft soft/granlayer_soft.cpp)
granlayer_runner(granlayer-sweep sweep/granlayer_sweep.cpp)
# granlayer-sweep runs its points on threads of its own (one engine each, no OpenMP).
find_package(Threads REQUIRED)
target_link_libraries(granlayer-sweep PRIVATE Threads::Threads)
# With MPI (Debian libopenmpi-dev) the ranks of one mpirun share a sweep's points.
option(GRANLAYER_WITH_MPI "build granlayer-sweep with MPI when an MPI library is found" ON)
if(GRANLAYER_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  target_link_libraries(granlayer-sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(granlayer-sweep PRIVATE GRANLAYER_SWEEP_MPI)
  # How the program tests start two ranks (tests/programs), kept here with the MPI look-up.
  set(mpi_launch ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS})
  if(MPI_CXX_LIBRARY_VERSION_STRING MATCHES "Open MPI")
    list(APPEND mpi_launch --oversubscribe)  # two ranks even where fewer cores are free
  endif()
  set_property(GLOBAL PROPERTY GRANLAYER_SWEEP_MPI_LAUNCH "${mpi_launch}")
endif()
