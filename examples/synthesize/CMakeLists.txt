# codex-synthesize writes its candidates with nlohmann_json (codex::io), in the candidate schema
# every codex program reads.
if(NOT TARGET codex::io)
  message(STATUS "codex: codex-synthesize skipped (needs nlohmann-json3-dev)")
  return()
endif()
add_executable(codex-synthesize codex_synthesize.cpp)
target_link_libraries(codex-synthesize PRIVATE codex::io codex::synthesis_instances
                      codex_project_warnings)
if(TARGET codex::assimp)
  target_link_libraries(codex-synthesize PRIVATE codex::assimp)
endif()
install(TARGETS codex-synthesize RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
if(CODEX_BUILD_TESTS)
  set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
  codex_add_cli_test(NAME examples.synthesize.box_with_trigger PROGRAM codex-synthesize
    ARGS --object box:0.03,0.04,0.06 --p-act 0.03,0,0.02 --d-act -1,0,0 --count 3 --seed 5 --threads 2
    EXPECT "\"actuation_finger\": \"index\".*\"q_motor_order\"")
  # codex's SQP in its fast setting by name; the JSON says which solver ran.
  codex_add_cli_test(NAME examples.synthesize.codex_solver PROGRAM codex-synthesize
    ARGS --object box:0.03,0.04,0.06 --p-act 0.03,0,0.02 --d-act -1,0,0 --count 2 --seed 5
         --threads 2 --synthesis-solver codex
    EXPECT "\"actuation_finger\": \"index\".*\"solver\": \"codex_sqp\",.*\"step_regularisation\": true")
  codex_add_cli_test(NAME examples.synthesize.unknown_solver PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --synthesis-solver ipopt
    EXPECT_ERR "synthesis solver 'ipopt' is not one of nlopt" EXPECT_RC 2 NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.bad_object PROGRAM codex-synthesize
    ARGS --object sphere:-1 EXPECT_ERR "Sphere radius" EXPECT_RC 1 NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.top_button_held_by_the_others PROGRAM codex-synthesize
    ARGS --object cylinder:0.03,0.08 --p-act 0,0,0.08 --d-act 0,0,-1 --fingers index
         --hold-without-actuation-finger --count 2 --seed 6 --threads 2
    EXPECT "\"actuation_finger\": \"index\"")
  codex_add_cli_test(NAME examples.synthesize.hold_flag_needs_an_actuator PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --hold-without-actuation-finger
    EXPECT_ERR "needs --p-act" EXPECT_RC 2 NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.mesh PROGRAM codex-synthesize
    ARGS --object mesh:${data}/box.obj --count 1 --seed 3 --threads 2
    EXPECT "\"T_object_palm\"")
  # The second hand model: 5 candidates on a sphere, 16 joints each (checked by the script).
  add_test(NAME examples.synthesize.allegro_sphere
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-synthesize>
            -P ${PROJECT_SOURCE_DIR}/tests/synthesis/allegro_cli_check.cmake)
  set_tests_properties(examples.synthesize.allegro_sphere PROPERTIES LABELS "examples")
  codex_add_cli_test(NAME examples.synthesize.unknown_hand PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --hand shadow EXPECT_ERR "--hand must be one of leap, allegro"
    EXPECT_RC 2 NO_STDOUT)
  # Bad input: each refused by name, nothing on stdout.
  codex_add_cli_test(NAME examples.synthesize.help PROGRAM codex-synthesize ARGS --help
    EXPECT "usage: codex-synthesize")
  codex_add_cli_test(NAME examples.synthesize.fractional_count PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --count 2.9 EXPECT_ERR "--count needs an integer.*'2.9'" EXPECT_RC 2
    NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.huge_count PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --count 1e10 EXPECT_ERR "--count needs an integer" EXPECT_RC 2 NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.out_is_a_directory PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --out ${CMAKE_CURRENT_BINARY_DIR}
    EXPECT_ERR "is a directory" EXPECT_RC 2 NO_STDOUT)
  codex_add_cli_test(NAME examples.synthesize.speck PROGRAM codex-synthesize
    ARGS --object mesh:${data}/box.obj,1e-6 EXPECT_ERR "min_object_size_m" EXPECT_RC 1 NO_STDOUT)
  # An open mesh (a cup without a lid) is signed by its winding number and gets candidates.
  codex_add_cli_test(NAME examples.synthesize.open_mesh PROGRAM codex-synthesize
    ARGS --object mesh:${data}/open_cup.obj --count 1 --seed 3 --threads 2
    EXPECT "\"T_object_palm\".*\"boundary_edges\": 48.*\"sign\": \"winding number\"")
  # An inside-out mesh is turned round by the repair, and the JSON says so.
  codex_add_cli_test(NAME examples.synthesize.inside_out_mesh PROGRAM codex-synthesize
    ARGS --object mesh:${data}/box_inside_out.obj --count 1 --seed 3 --threads 2
    EXPECT "\"flipped_faces\": 12.*\"sign\": \"pseudonormal\"")
  codex_add_cli_test(NAME examples.synthesize.actuator_off_the_surface PROGRAM codex-synthesize
    ARGS --object sphere:0.04 --p-act 1,0,0 --d-act -1,0,0
    EXPECT "\"candidates\": \\[\\]" EXPECT_ERR "no candidate found: p_act is" EXPECT_RC 3)
endif()
