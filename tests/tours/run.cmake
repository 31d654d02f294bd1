# Runs `occ play` with the given arguments and checks its exit status (CTest's own check only
# knows zero / non-zero). The output is echoed so that PASS_REGULAR_EXPRESSION can match what
# the command printed; a wrong exit status prints "play-test: exit status", which the tests
# list as FAIL_REGULAR_EXPRESSION.
#   cmake -DOCC=path/to/occ -DARGS="a|b|c" -DEXPECT_RC=1 -P run.cmake
if(NOT EXISTS "${OCC}")
  message(FATAL_ERROR "play-test: exit status: none, ${OCC} is missing (build the occ target)")
endif()
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${OCC} play ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "play-test: exit status ${rc}, expected ${EXPECT_RC}")
endif()
