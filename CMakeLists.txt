cmake_minimum_required(VERSION 3.25)
project(granlayer
  VERSION 0.1.0
  DESCRIPTION "Header-only C++20 library for simulating thin granular layers"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(granlayer INTERFACE)
add_library(granlayer::granlayer ALIAS granlayer)
target_compile_features(granlayer INTERFACE cxx_std_20)
target_link_libraries(granlayer INTERFACE Eigen3::Eigen)
file(GLOB_RECURSE granlayer_headers CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/include/granlayer/*.hpp")
target_sources(granlayer INTERFACE
  FILE_SET HEADERS
  BASE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}/include"
  FILES ${granlayer_headers})

# --- install and package -------------------------------------------------------------------
install(TARGETS granlayer EXPORT granlayerTargets FILE_SET HEADERS)
install(EXPORT granlayerTargets
  NAMESPACE granlayer::
  DESTINATION "${CMAKE_INSTALL_DATADIR}/cmake/granlayer")
configure_package_config_file(cmake/granlayerConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/granlayerConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_DATADIR}/cmake/granlayer")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/granlayerConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion
  ARCH_INDEPENDENT)
install(FILES
  "${CMAKE_CURRENT_BINARY_DIR}/granlayerConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/granlayerConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/cmake/granlayer")

# --- tests, benchmarks, examples: only when granlayer is the top-level project ----------------
if(PROJECT_IS_TOP_LEVEL)
  option(GRANLAYER_BUILD_TESTS "Build the granlayer tests" ON)
  option(GRANLAYER_BUILD_BENCHMARKS "Build the granlayer benchmarks" ON)
  option(GRANLAYER_BUILD_EXAMPLES "Build the granlayer examples" ON)
  # The runners (examples/runners) bring CLI11, toml++ and MPI; without them the tutorials still
  # build, and the benchmarks and tests that need runner code are left out.
  include(CMakeDependentOption)
  cmake_dependent_option(GRANLAYER_BUILD_RUNNERS
    "Build the runners granlayer-hard, -soft and -sweep (with the examples)" ON
    "GRANLAYER_BUILD_EXAMPLES" OFF)

  # Warnings for our own targets only; consumers of the INTERFACE target get none of this.
  add_library(granlayer_warnings INTERFACE)
  target_compile_options(granlayer_warnings INTERFACE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

  # What our own programs (tests, benchmarks, examples) link on top of the library. The
  # soft-sphere engine uses OpenMP threads where the compiler offers them; the library itself
  # never requires it (consumers link OpenMP::OpenMP_CXX to get threads).
  option(GRANLAYER_WITH_OPENMP "Build tests, benchmarks and examples with OpenMP threads" ON)
  add_library(granlayer_programs INTERFACE)
  # Our own programs may be tuned for the CPU they are built on (the `native` preset); the
  # library target never carries such flags, so consumers choose their own.
  option(GRANLAYER_NATIVE "Build tests, benchmarks and examples with -march=native" OFF)
  if(GRANLAYER_NATIVE)
    target_compile_options(granlayer_programs INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-march=native>)
  endif()
  # AddressSanitizer and UndefinedBehaviorSanitizer in our own programs (the `sanitize` preset):
  # any error found stops the program. The library target never carries the flags.
  option(GRANLAYER_SANITIZE "Build tests, benchmarks and examples with ASan and UBSan" OFF)
  if(GRANLAYER_SANITIZE)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      message(FATAL_ERROR "GRANLAYER_SANITIZE needs GCC or Clang (-fsanitize=address,undefined)")
    endif()
    set(granlayer_sanitize_flags
      -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_compile_options(granlayer_programs INTERFACE ${granlayer_sanitize_flags})
    target_link_options(granlayer_programs INTERFACE ${granlayer_sanitize_flags})
  endif()
  if(GRANLAYER_WITH_OPENMP)
    find_package(OpenMP COMPONENTS CXX)
    if(OpenMP_CXX_FOUND)
      target_link_libraries(granlayer_programs INTERFACE OpenMP::OpenMP_CXX)
    endif()
  endif()

  if(GRANLAYER_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  if(GRANLAYER_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()
  if(GRANLAYER_BUILD_EXAMPLES)
    add_subdirectory(examples)
  endif()
  # The runners' tests, after the runners: they ask how the runners were built (MPI or not).
  if(GRANLAYER_BUILD_TESTS AND GRANLAYER_BUILD_RUNNERS)
    add_subdirectory(tests/programs)
  endif()

  # API reference (optional): with Doxygen installed, `cmake --build <dir> --target docs` writes
  # HTML from the headers to <dir>/docs/html. The target is not part of `all`; without Doxygen
  # there is no target and nothing else changes.
  option(GRANLAYER_DOCS "Add the docs target (Doxygen API reference) when Doxygen is found" ON)
  if(GRANLAYER_DOCS)
    find_package(Doxygen QUIET)
    if(DOXYGEN_FOUND)
      set(GRANLAYER_DOXYGEN_OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/docs")
      configure_file(docs/Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)
      add_custom_target(docs
        COMMAND "${CMAKE_COMMAND}" -E make_directory "${GRANLAYER_DOXYGEN_OUTPUT}"
        COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
        WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
        COMMENT "API reference: ${GRANLAYER_DOXYGEN_OUTPUT}/html/index.html (warnings: doxygen-warnings.log)"
        VERBATIM)
    endif()
  endif()
endif()
