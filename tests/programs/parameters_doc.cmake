# docs/parameters.md against the runners' --help, both ways (ctest -R runner.parameters_doc):
#   cmake -DHARD=<granlayer-hard> -DSOFT=<granlayer-soft> -DSWEEP=<granlayer-sweep>
#         -DDOCS=<docs/parameters.md> -P parameters_doc.cmake
# A runner's flags are the option lines of its --help ("  --flag TYPE ..." or "  -h,--help");
# the documented ones are the first cells of the table rows in its section ("## granlayer-X", up
# to the next "## "). Every flag of one list must be in the other: a flag added to a runner
# without its row fails, and so does a row left behind by a flag renamed or removed.
cmake_minimum_required(VERSION 3.25)  # IN_LIST, in script mode too
include("${CMAKE_CURRENT_LIST_DIR}/parameters_section.cmake")
if(NOT EXISTS "${DOCS}")
  message(FATAL_ERROR "parameters_doc.cmake: give -DDOCS=<docs/parameters.md>")
endif()
file(READ "${DOCS}" docs)

set(failures "")
foreach(pair "HARD;granlayer-hard" "SOFT;granlayer-soft" "SWEEP;granlayer-sweep")
  list(GET pair 0 program)
  list(GET pair 1 title)
  if(NOT EXISTS "${${program}}")
    message(FATAL_ERROR "parameters_doc.cmake: give -D${program}=<${title}>")
  endif()
  execute_process(COMMAND "${${program}}" --help OUTPUT_VARIABLE help RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    string(APPEND failures "\n${title} --help exited with ${code}")
    continue()
  endif()
  # Option lines start with two spaces and the flag; descriptions are indented further, so a
  # flag named inside a description is not taken for one of the program's own.
  string(REGEX MATCHALL "\n  (-[a-zA-Z],)?--[a-z0-9][-a-z0-9]*" lines "\n${help}")
  set(help_flags "")
  foreach(line IN LISTS lines)
    string(REGEX MATCH "--[a-z0-9][-a-z0-9]*$" flag "${line}")
    list(APPEND help_flags "${flag}")
  endforeach()
  if(NOT help_flags)
    string(APPEND failures "\n${title} --help lists no flags")
    continue()
  endif()

  parameters_section("${docs}" "${title}" section failures)
  if(section STREQUAL "")
    continue()
  endif()
  string(REGEX MATCHALL "\n\\| `--[a-z0-9][-a-z0-9]*` \\|" rows "${section}")
  set(doc_flags "")
  foreach(row IN LISTS rows)
    string(REGEX MATCH "--[a-z0-9][-a-z0-9]*" flag "${row}")
    if(flag IN_LIST doc_flags)
      string(APPEND failures "\n${title} ${flag} has two rows in ${DOCS}")
    endif()
    list(APPEND doc_flags "${flag}")
  endforeach()

  foreach(flag IN LISTS help_flags)
    if(NOT flag IN_LIST doc_flags)
      string(APPEND failures "\n${title} ${flag} (in its --help) has no row in the ${title} table of ${DOCS}")
    endif()
  endforeach()
  foreach(flag IN LISTS doc_flags)
    if(NOT flag IN_LIST help_flags)
      string(APPEND failures "\n${title} ${flag} (a row of the ${title} table of ${DOCS}) is not in its --help")
    endif()
  endforeach()
  list(LENGTH help_flags count)
  string(APPEND checked " ${title} ${count}")
endforeach()

if(failures)
  message(FATAL_ERROR "parameters_doc: docs/parameters.md and the runners' --help disagree:${failures}")
endif()
message(STATUS "parameters_doc: every flag documented and every documented flag there:${checked}")
