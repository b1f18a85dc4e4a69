# codex_add_cli_test(NAME <test> PROGRAM <target> [ARGS a;b;...] [INPUT file] [EXPECT regex]
#                    [EXPECT_ERR regex] [EXPECT_RC n] [NO_STDOUT] [LABELS ...])
# One CTest that runs a codex program and checks its exit code (default 0), what it prints on
# stdout (EXPECT) and stderr (EXPECT_ERR), and (NO_STDOUT) that stdout stays empty, through
# examples/grasp_metrics/run_cli_test.cmake. Label "examples" unless LABELS says otherwise.
function(codex_add_cli_test)
  cmake_parse_arguments(T "NO_STDOUT" "NAME;PROGRAM;INPUT;EXPECT;EXPECT_ERR;EXPECT_RC"
                        "ARGS;LABELS" ${ARGN})
  if(NOT DEFINED T_EXPECT_RC)
    set(T_EXPECT_RC 0)
  endif()
  set(checks -DEXPECT_RC=${T_EXPECT_RC})
  if(DEFINED T_EXPECT)
    list(APPEND checks "-DEXPECT=${T_EXPECT}")
  endif()
  if(DEFINED T_EXPECT_ERR)
    list(APPEND checks "-DEXPECT_ERR=${T_EXPECT_ERR}")
  endif()
  if(T_NO_STDOUT)
    list(APPEND checks -DEXPECT_NO_STDOUT=ON)
  endif()
  add_test(NAME ${T_NAME}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${T_PROGRAM}> -DINPUT=${T_INPUT}
            "-DARGS=${T_ARGS}" ${checks}
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  if(NOT T_LABELS)
    set(T_LABELS examples)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
endfunction()
