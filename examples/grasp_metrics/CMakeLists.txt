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
  codex_add_cli_test(NAME examples.grasp_metrics.tetrahedron PROGRAM codex-grasp-metrics
    INPUT ${data}/tetrahedron.csv ARGS --mu 0.5 --edges 8 EXPECT "\"force_closure\": true"
    LABELS unit examples)
  codex_add_cli_test(NAME examples.grasp_metrics.antipodal PROGRAM codex-grasp-metrics
    INPUT ${data}/antipodal.csv EXPECT "\"force_closure\": false" LABELS unit examples)
  codex_add_cli_test(NAME examples.grasp_metrics.bad_lines PROGRAM codex-grasp-metrics
    INPUT ${data}/bad_lines.csv EXPECT_ERR "line 3:" EXPECT_RC 1 NO_STDOUT LABELS unit examples)
  codex_add_cli_test(NAME examples.grasp_metrics.fractional_edges PROGRAM codex-grasp-metrics
    INPUT ${data}/tetrahedron.csv ARGS --edges 2.5 EXPECT_ERR "--edges needs an integer"
    EXPECT_RC 2 NO_STDOUT LABELS unit examples)
  codex_add_cli_test(NAME examples.grasp_metrics.help PROGRAM codex-grasp-metrics ARGS --help
    EXPECT "usage: codex-grasp-metrics" LABELS unit examples)
  if(TARGET codex::qhull)
    # 4 contacts x 1000 edges is more than the hull takes: refused, with the way out named; and
    # l* alone when Ferrari-Canny is skipped.
    codex_add_cli_test(NAME examples.grasp_metrics.too_many_wrenches PROGRAM codex-grasp-metrics
      INPUT ${data}/tetrahedron.csv ARGS --edges 1000
      EXPECT_ERR "4000 wrenches.*--no-ferrari-canny" EXPECT_RC 1 NO_STDOUT LABELS unit examples)
    codex_add_cli_test(NAME examples.grasp_metrics.skip_ferrari_canny PROGRAM codex-grasp-metrics
      INPUT ${data}/tetrahedron.csv ARGS --edges 1000 --no-ferrari-canny
      EXPECT "\"l_star\": [0-9.e-]+, \"l_bar\".*\"force_closure\": true" LABELS unit examples)
  endif()
endif()
