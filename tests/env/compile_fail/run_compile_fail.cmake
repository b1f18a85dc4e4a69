# Compiles SOURCE expecting failure, and checks that the diagnostics contain EXPECT.
execute_process(COMMAND ${COMPILER} -std=c++20 -fsyntax-only ${INCLUDES} ${SOURCE}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "${SOURCE} compiled, but it must not")
endif()
if(NOT err MATCHES "${EXPECT}")
  message(FATAL_ERROR "the error does not name the missing member ('${EXPECT}'):\n${err}")
endif()
message(STATUS "failed to compile as expected, naming '${EXPECT}'")
