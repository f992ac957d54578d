# Prints "HEADER: K rows" for a CSV file and fails unless it has ROWS rows after its header.
#   cmake -DFILE=table.csv -DROWS=150 -P count_rows.cmake
file(STRINGS "${FILE}" lines)
list(LENGTH lines count)
math(EXPR rows "${count} - 1")
list(GET lines 0 header)
message(STATUS "${header}: ${rows} rows")
if(NOT rows EQUAL ROWS)
  message(FATAL_ERROR "${FILE}: ${rows} rows, expected ${ROWS}")
endif()
