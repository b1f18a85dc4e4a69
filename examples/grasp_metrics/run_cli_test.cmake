# Runs PROGRAM on INPUT with ARGS; checks the exit code, that stdout contains EXPECT, that stderr
# contains EXPECT_ERR, and (EXPECT_NO_STDOUT) that nothing was printed on stdout.
execute_process(COMMAND ${PROGRAM} ${ARGS} ${INPUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED EXPECT AND NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "stdout lacks '${EXPECT}':\n${out}")
endif()
if(DEFINED EXPECT_ERR AND NOT err MATCHES "${EXPECT_ERR}")
  message(FATAL_ERROR "stderr lacks '${EXPECT_ERR}':\n${err}")
endif()
if(EXPECT_NO_STDOUT AND NOT out STREQUAL "")
  message(FATAL_ERROR "stdout should be empty on bad input:\n${out}")
endif()
message(STATUS "ok: ${out}${err}")
