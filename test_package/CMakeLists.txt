# A separate project that uses granlayer the way a user's project does: through the installed
# package (find_package) or through the source tree (add_subdirectory).
cmake_minimum_required(VERSION 3.25)
project(granlayer_consumer LANGUAGES CXX)

set(GRANLAYER_CONSUME "find_package" CACHE STRING "find_package or add_subdirectory")
if(GRANLAYER_CONSUME STREQUAL "add_subdirectory")
  add_subdirectory("${GRANLAYER_SOURCE_DIR}" granlayer)
else()
  find_package(granlayer 0.1 CONFIG REQUIRED)
endif()

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE granlayer::granlayer)
