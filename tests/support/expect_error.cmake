# Runs COMMAND (a ;-list) and passes only if it exits non-zero and its stderr matches PATTERN.
#   cmake -DCOMMAND="prog;arg" -DPATTERN="regex" -P expect_error.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a failure, the command succeeded:\n${out}")
endif()
if(NOT err MATCHES "${PATTERN}")
  message(FATAL_ERROR "exit code ${rc}, but stderr does not match '${PATTERN}':\n${err}")
endif()
message(STATUS "failed as expected (exit ${rc}): ${err}")
