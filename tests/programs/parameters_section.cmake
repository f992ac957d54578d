# The section of docs/parameters.md for one program: from its heading "## <title>" to the next
# "## ", into the variable named by `out_var`; empty, with a line added to the variable named by
# `failures_var`, when the docs have no such section.
# Shared by refusals.cmake and parameters_doc.cmake.
function(parameters_section docs title out_var failures_var)
  string(FIND "${docs}" "\n## ${title}\n" start)
  if(start EQUAL -1)
    set(${failures_var} "${${failures_var}}\n${DOCS} has no section '## ${title}'" PARENT_SCOPE)
    set(${out_var} "" PARENT_SCOPE)
    return()
  endif()
  string(SUBSTRING "${docs}" ${start} -1 section)
  string(SUBSTRING "${section}" 1 -1 rest)
  string(FIND "${rest}" "\n## " end)
  if(NOT end EQUAL -1)
    string(SUBSTRING "${rest}" 0 ${end} section)
  endif()
  set(${out_var} "${section}" PARENT_SCOPE)
endfunction()
