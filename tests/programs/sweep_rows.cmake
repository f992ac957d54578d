# Helpers of the granlayer-sweep checks: a sweep file's rows compared across runs.

# The rows of a sweep file without the columns that depend on the machine's speed
# (wall_seconds and collisions_per_second are the 30th and 31st), sorted.
function(physics_rows file result)
  file(STRINGS "${file}" lines)
  set(rows "")
  foreach(line IN LISTS lines)
    string(REPLACE "," ";" fields "${line}")
    list(REMOVE_AT fields 29 30)
    list(JOIN fields "," line)
    list(APPEND rows "${line}")
  endforeach()
  list(SORT rows)
  set(${result} "${rows}" PARENT_SCOPE)
endfunction()
