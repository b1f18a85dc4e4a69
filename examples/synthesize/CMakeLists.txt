add_executable(codex-synthesize codex_synthesize.cpp)
target_link_libraries(codex-synthesize PRIVATE codex::codex codex_project_warnings)
install(TARGETS codex-synthesize RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
if(CODEX_BUILD_TESTS)
  add_test(NAME examples.synthesize.box_with_trigger
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-synthesize> -DINPUT=
            "-DARGS=--object;box:0.03,0.04,0.06;--p-act;0.03,0,0.02;--d-act;-1,0,0;--count;3;--seed;5;--threads;2"
            "-DEXPECT=\"actuation_finger\": \"index\"" -DEXPECT_RC=0
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  add_test(NAME examples.synthesize.bad_object
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-synthesize> -DINPUT=
            "-DARGS=--object;sphere:-1" "-DEXPECT_ERR=Sphere radius" -DEXPECT_RC=1 -DEXPECT_NO_STDOUT=ON
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  add_test(NAME examples.synthesize.top_button_held_by_the_others
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-synthesize> -DINPUT=
            "-DARGS=--object;cylinder:0.03,0.08;--p-act;0,0,0.08;--d-act;0,0,-1;--fingers;index;--hold-without-actuation-finger;--count;2;--seed;6;--threads;2"
            "-DEXPECT=\"actuation_finger\": \"index\"" -DEXPECT_RC=0
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  add_test(NAME examples.synthesize.hold_flag_needs_an_actuator
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-synthesize> -DINPUT=
            "-DARGS=--object;sphere:0.04;--hold-without-actuation-finger"
            "-DEXPECT_ERR=needs --p-act" -DEXPECT_RC=2 -DEXPECT_NO_STDOUT=ON
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  set_tests_properties(examples.synthesize.box_with_trigger examples.synthesize.bad_object
                       examples.synthesize.top_button_held_by_the_others
                       examples.synthesize.hold_flag_needs_an_actuator PROPERTIES LABELS "examples")
endif()
