# The Franka Panda + LEAP hand adapter: a Dynamixel Protocol 2.0 driver (no dependency beyond POSIX),
# the Panda over libfranka 0.9.x when CMake finds it, and codex-run-policy.
add_library(codex_franka_leap INTERFACE)
target_include_directories(codex_franka_leap INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(codex_franka_leap INTERFACE codex::codex)
# The arm's free motions planned as in simulation when OMPL is found (codex::ompl).
if(TARGET codex::ompl)
  target_link_libraries(codex_franka_leap INTERFACE codex::ompl)
endif()
find_package(Franka 0.9 QUIET)
if(Franka_FOUND AND Franka_VERSION VERSION_LESS 0.10)
  target_link_libraries(codex_franka_leap INTERFACE Franka::Franka)
  target_compile_definitions(codex_franka_leap INTERFACE CODEX_HAS_LIBFRANKA)
  message(STATUS "codex: libfranka ${Franka_VERSION} found: the Franka arm adapter is built")
else()
  message(STATUS "codex: libfranka 0.9.x not found: the Franka arm adapter is not compiled (codex-run-policy runs the arm dry)")
endif()

find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  add_executable(codex-run-policy codex_run_policy.cpp)
  target_link_libraries(codex-run-policy PRIVATE codex_franka_leap codex::io codex_project_warnings)
  install(TARGETS codex-run-policy RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
  if(CODEX_BUILD_TESTS AND TARGET codex-demo)
    # The policy codex-demo's smoke run saved, on the robot in dry run: every command logged.
    # Candidate 0 of the smoke run, with the bottle 5 cm forward and to the right of its nominal
    # start: at the nominal start the planned approach to that candidate's pre-grasp pose finds
    # no arm configuration clear of the plant by the planner's 1 cm (the palm approaches from the
    # plant's side), and candidate 1 needs a change of IK branch the arm cannot make in stage 1's
    # second within the palm's speed bound; codex-run-policy refuses both in its preflight.
    add_test(NAME examples.franka_leap.run_policy_dry_run
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-run-policy> -DINPUT=
              "-DARGS=--task;${PROJECT_SOURCE_DIR}/examples/mujoco/tasks/spray_plant.json;--run;${CMAKE_BINARY_DIR}/examples/mujoco/demo_smoke/spray_plant;--candidate;0;--dry-run;--object;0.05,-0.05,0,0"
              "-DEXPECT=arm target" "-DEXPECT_ERR=targets followed" -DEXPECT_RC=0
              -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
    set_tests_properties(examples.franka_leap.run_policy_dry_run PROPERTIES
                         LABELS "examples" FIXTURES_REQUIRED codex_demo_output)
    # Run folders that must never reach the hand or the arm: each is refused with the file and
    # field named, and nothing is logged (no target was produced).
    set(smoke_run ${CMAKE_BINARY_DIR}/examples/mujoco/demo_smoke/spray_plant)
    set(tasks ${PROJECT_SOURCE_DIR}/examples/mujoco/tasks)
    function(codex_bad_run name expect_rc expect_err)
      cmake_parse_arguments(B "" "FILE;JSON_PATH;VALUE;TASK;TASK_PATH;TASK_VALUE" "ARGS" ${ARGN})
      if(NOT B_TASK)
        set(B_TASK ${tasks}/spray_plant.json)
      endif()
      if(NOT B_ARGS)
        set(B_ARGS --task @TASK@ --run @RUN@ --dry-run)
      endif()
      set(task_edit "")
      if(B_TASK_PATH)
        set(task_edit "-DTASK_PATH=${B_TASK_PATH}" "-DTASK_VALUE=${B_TASK_VALUE}")
      endif()
      add_test(NAME examples.franka_leap.run_policy_refuses_${name}
        COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-run-policy>
                -DSOURCE_RUN=${smoke_run} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/bad_runs/${name}
                "-DFILE=${B_FILE}" "-DJSON_PATH=${B_JSON_PATH}" "-DVALUE=${B_VALUE}"
                -DTASK=${B_TASK} ${task_edit} "-DARGS=${B_ARGS}"
                -DEXPECT_RC=${expect_rc} "-DEXPECT_ERR=${expect_err}" -DEXPECT_NO_STDOUT=ON
                -P ${PROJECT_SOURCE_DIR}/tests/franka_leap/run_policy_corrupted_run.cmake)
      set_tests_properties(examples.franka_leap.run_policy_refuses_${name} PROPERTIES
                           LABELS "examples" FIXTURES_REQUIRED codex_demo_output)
    endfunction()
    codex_bad_run(short_joint_vector 1 "candidates\\[1\\]\\.q_motor_order' must have 16 values \\(it has 2\\)"
                  FILE candidates.json JSON_PATH candidates/1/q_motor_order VALUE "[0.1, 0.2]")
    codex_bad_run(empty_joint_vector 1 "q_motor_order' must have 16 values \\(it has 0\\)"
                  FILE candidates.json JSON_PATH candidates/1/q_motor_order VALUE "[]")
    codex_bad_run(joint_outside_limits 1 "q_motor_order\\[4\\]' = 7 rad is outside"
                  FILE candidates.json JSON_PATH candidates/1/q_motor_order/4 VALUE "7")
    codex_bad_run(zero_quaternion 1 "goal.json': field 'T_world_object_goal.quaternion_wxyz' must be a unit quaternion"
                  FILE goal.json JSON_PATH T_world_object_goal/quaternion_wxyz VALUE "[0,0,0,0]")
    codex_bad_run(unknown_finger 1 "actuation_finger' names no finger of the leap hand: 'pinky'"
                  FILE candidates.json JSON_PATH candidates/1/actuation_finger VALUE "\"pinky\"")
    codex_bad_run(short_action 1 "actions\\[1\\]\\.action' must have 38 values"
                  FILE policy.json JSON_PATH actions/1/action VALUE "[0.5]")
    codex_bad_run(string_in_pose 1 "T_object_palm.position\\[0\\]' must be a number \\(it is a string\\)"
                  FILE candidates.json JSON_PATH candidates/0/T_object_palm/position/0 VALUE "\"x\"")
    codex_bad_run(chosen_candidate_out_of_range 1 "chosen_candidate' must be in \\[0, 1\\]"
                  FILE policy.json JSON_PATH chosen_candidate VALUE "5")
    codex_bad_run(run_of_another_task 1 "made for another task than 'glue_wood'"
                  TASK ${tasks}/glue_wood.json)
    codex_bad_run(edited_task 1 "the task file changed after this run was made"
                  TASK_PATH start/yaw_deg TASK_VALUE "7")
    # A folder holding the files of two runs (the goal of one, the policy of another).
    codex_bad_run(files_of_two_runs 1 "goal.json' was written by run 00000000deadbeef.*candidates.json' by run [0-9a-f]+ \\(seed [0-9]+\\): the folder mixes the files of two runs"
                  FILE goal.json JSON_PATH task/run_id VALUE "\"00000000deadbeef\"")
    codex_bad_run(candidate_negative 2 "--candidate must be in \\[0,"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --candidate -1)
    codex_bad_run(candidate_huge 2 "--candidate needs an integer in \\[0,"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --candidate 1e10)
    codex_bad_run(candidate_beyond_the_run 1 "--candidate 7: the run has 2 candidates"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --candidate 7)
    # Poses outside the arm's workspace (codex/kinematics/arm_workspace.hpp) are refused before
    # anything is connected, in --dry-run too: nothing is logged.
    codex_bad_run(object_below_the_table 1
                  "the object's start pose \\(--object\\) \\(object at \\(0, 0, -0.3\\)\\) puts the object's lowest point 0.3 m below the table top.*nothing was sent to the robot"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --object 0,0,-0.3,0)
    codex_bad_run(object_out_of_reach 1 "the object's start pose \\(--object\\).* from the arm's shoulder; the arm reaches"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --object 100,0,0,0)
    codex_bad_run(goal_below_the_table 1 "the goal pose \\(goal.json\\).* below the table top"
                  FILE goal.json JSON_PATH T_world_object_goal/position VALUE "[0.05, 0.09, -0.15]")
    codex_bad_run(goal_a_metre_below_the_table 1 "the goal pose \\(goal.json\\).* below the table top"
                  FILE goal.json JSON_PATH T_world_object_goal/position VALUE "[0.05, 0.09, -1.0]")
    codex_bad_run(goal_upside_down 1 "the goal pose \\(goal.json\\).* tips the object's up axis 180 degrees"
                  FILE goal.json JSON_PATH T_world_object_goal/quaternion_wxyz VALUE "[0, 1, 0, 0]")
    codex_bad_run(goal_out_of_reach 1 "the goal pose \\(goal.json\\).* from the arm's shoulder; the arm reaches"
                  FILE goal.json JSON_PATH T_world_object_goal/position VALUE "[100, 0, 0.1]")
    # --log never replaces an input of the run, nor a device or a directory.
    codex_bad_run(log_over_the_policy 1 "--log '.*policy.json' is an input of the run"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --log @RUN@/policy.json)
    # (on a copy of the task file, rewritten with the same content: a regression must not
    # overwrite the source tree's task)
    codex_bad_run(log_over_the_task 1 "--log '.*task.json' is an input of the run"
                  TASK_PATH name TASK_VALUE "\"spray_plant\""
                  ARGS --task @TASK@ --run @RUN@ --dry-run --log @TASK@)
    codex_bad_run(log_to_a_device 1 "--log '/dev/full': it is a character device, not a regular file"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --log /dev/full)
    codex_bad_run(log_to_a_directory 1 "--log '.*': it is a directory, not a regular file"
                  ARGS --task @TASK@ --run @RUN@ --dry-run --log @RUN@)
    codex_add_cli_test(NAME examples.franka_leap.run_policy_help PROGRAM codex-run-policy
                       ARGS --help EXPECT "usage: codex-run-policy")
  endif()
else()
  message(STATUS "codex: codex-run-policy skipped (needs nlohmann-json3-dev)")
endif()

if(CODEX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  foreach(name dynamixel robot)
    add_executable(franka_leap_${name}_test ${PROJECT_SOURCE_DIR}/tests/franka_leap/${name}_test.cpp)
    target_link_libraries(franka_leap_${name}_test PRIVATE codex_franka_leap codex_project_warnings GTest::gtest_main)
    gtest_discover_tests(franka_leap_${name}_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endforeach()
endif()
