add_executable(codex-grasp-metrics codex_grasp_metrics.cpp)
target_link_libraries(codex-grasp-metrics PRIVATE codex::codex codex_project_warnings)
if(TARGET codex::qhull)
  target_link_libraries(codex-grasp-metrics PRIVATE codex::qhull)
else()
  message(STATUS "codex: codex-grasp-metrics built without ferrari_canny (qhull not found)")
endif()
install(TARGETS codex-grasp-metrics RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)

if(CODEX_BUILD_TESTS)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME examples.grasp_metrics.tetrahedron
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-grasp-metrics> -DINPUT=${data}/tetrahedron.csv
            "-DARGS=--mu;0.5;--edges;8" "-DEXPECT=\"force_closure\": true" -DEXPECT_RC=0
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_test.cmake)
  add_test(NAME examples.grasp_metrics.antipodal
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-grasp-metrics> -DINPUT=${data}/antipodal.csv
            "-DEXPECT=\"force_closure\": false" -DEXPECT_RC=0
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_test.cmake)
  add_test(NAME examples.grasp_metrics.bad_lines
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-grasp-metrics> -DINPUT=${data}/bad_lines.csv
            "-DEXPECT_ERR=line 3:" -DEXPECT_RC=1 -DEXPECT_NO_STDOUT=ON
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli_test.cmake)
  set_tests_properties(examples.grasp_metrics.tetrahedron examples.grasp_metrics.antipodal
                       examples.grasp_metrics.bad_lines PROPERTIES LABELS "unit;examples")
endif()
