# The MuJoCo adapter, the example tasks and codex-demo. Needs Debian's libmujoco-dev (MuJoCo 2.2.2),
# nlohmann-json3-dev, libpng-dev and, for renders, EGL (libegl-dev with Mesa's libegl-mesa0 and
# libgl1-mesa-dri); trial videos need FFmpeg (codex::video). scripts/install_deps.sh installs them.
find_package(mujoco QUIET)
find_package(nlohmann_json 3 QUIET)
find_package(PNG QUIET)
find_library(CODEX_EGL_LIBRARY EGL)
find_path(CODEX_EGL_INCLUDE_DIR EGL/egl.h)
# The simulated Panda plans its free motions with OMPL (codex::ompl, libompl-dev).
if(NOT mujoco_FOUND OR NOT nlohmann_json_FOUND OR NOT PNG_FOUND OR NOT CODEX_EGL_LIBRARY
   OR NOT CODEX_EGL_INCLUDE_DIR OR NOT TARGET codex::ompl)
  message(STATUS "codex: MuJoCo example skipped (needs libmujoco-dev, nlohmann-json3-dev, libpng-dev, libegl-dev, libompl-dev)")
  return()
endif()

add_library(codex_mujoco INTERFACE)
target_include_directories(codex_mujoco INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CODEX_EGL_INCLUDE_DIR})
target_link_libraries(codex_mujoco INTERFACE codex::codex codex::io codex::ompl mujoco::mujoco
                      nlohmann_json::nlohmann_json PNG::PNG ${CODEX_EGL_LIBRARY})
target_compile_definitions(codex_mujoco INTERFACE
                           CODEX_MUJOCO_TASKS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tasks")
add_library(codex::mujoco ALIAS codex_mujoco)
# Task files may give object parts as mesh files (examples/mujoco/tasks/meshes), read by assimp.
if(TARGET codex::assimp)
  target_link_libraries(codex_mujoco INTERFACE codex::assimp)
endif()
# Evaluation trials filmed as MP4 (codex-demo --video N) when FFmpeg is found.
if(TARGET codex::video)
  target_link_libraries(codex_mujoco INTERFACE codex::video)
endif()

# The commit codex-demo was built from, for report.json: a one-line source CMake rewrites at every
# build when the commit (or whether tracked files differ from it) changed.
set(codex_source_commit_cpp ${CMAKE_CURRENT_BINARY_DIR}/codex_source_commit.cpp)
add_custom_target(codex_source_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${codex_source_commit_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/CodexSourceCommit.cmake
  BYPRODUCTS ${codex_source_commit_cpp} VERBATIM)
add_executable(codex-demo codex_demo.cpp ${codex_source_commit_cpp})
add_dependencies(codex-demo codex_source_commit)
target_link_libraries(codex-demo PRIVATE codex::mujoco codex::synthesis_instances codex_project_warnings)
# Multi-process training under mpirun when MPI is found.
if(TARGET codex::mpi)
  target_link_libraries(codex-demo PRIVATE codex::mpi)
endif()
install(TARGETS codex-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)

if(CODEX_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(mujoco_adapter_test ${PROJECT_SOURCE_DIR}/tests/mujoco/mujoco_adapter_test.cpp)
  target_link_libraries(mujoco_adapter_test PRIVATE codex::mujoco codex::synthesis_instances
                        codex_project_warnings GTest::gtest_main)
  # Label mujoco, not unit: the sanitized tree, which runs label unit, does not build the adapter.
  gtest_discover_tests(mujoco_adapter_test PROPERTIES LABELS mujoco DISCOVERY_TIMEOUT 60)
  # The whole pipeline with a tiny budget: goal pose, candidates, baseline, a few PPO updates,
  # evaluation, report.
  add_test(NAME examples.mujoco.demo_smoke
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;spray_plant;--budget;64;--fixed-budget;--trials;3;--envs;8;--candidates;2;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_smoke;--overwrite"
            "-DEXPECT=report.md" -DEXPECT_RC=0
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  # A task whose bottle is a mesh file: loaded, repaired and signed, decomposed into convex pieces
  # for MuJoCo, and run through the whole pipeline.
  if(TARGET codex::assimp)
    add_test(NAME examples.mujoco.demo_mesh_task
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
              "-DARGS=--task;spray_plant_mesh;--budget;64;--trials;3;--envs;8;--candidates;2;--no-render;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_mesh;--overwrite"
              "-DEXPECT=report.md" -DEXPECT_RC=0
              -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
    set_tests_properties(examples.mujoco.demo_mesh_task PROPERTIES LABELS "examples")
  endif()
  # The RL+PIVOT comparison's goal search: goal.json says which proposer found the goal
  # and whether it achieves the task's function.
  add_test(NAME examples.mujoco.demo_pivot
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;spray_plant;--proposer;pivot;--budget;16;--trials;2;--envs;4;--candidates;1;--no-render;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_pivot;--overwrite"
            "-DEXPECT=report.md" -DEXPECT_RC=0
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  # The smoke run's HTML report: every referenced file exists (renders, curves, videos), and the
  # curve has one row per update.
  if(TARGET codex::video)
    add_test(NAME examples.mujoco.demo_report_html
      COMMAND ${CMAKE_COMMAND} -DRUN_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke/spray_plant
              -P ${PROJECT_SOURCE_DIR}/tests/mujoco/check_report_html.cmake)
    # Before the resume test, which rewrites the folder without rendering.
    set_tests_properties(examples.mujoco.demo_report_html PROPERTIES LABELS "examples"
                         FIXTURES_REQUIRED codex_demo_output FIXTURES_SETUP codex_demo_html_checked)
  endif()
  add_test(NAME examples.mujoco.demo_bad_task
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;${PROJECT_SOURCE_DIR}/tests/mujoco/data/bad_task.json"
            "-DEXPECT_ERR=object.mechanism.stiffness" -DEXPECT_RC=1 -DEXPECT_NO_STDOUT=ON
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  # Resuming the smoke run with a larger budget reuses its goal pose and candidates and continues
  # training from its checkpoint.
  add_test(NAME examples.mujoco.demo_resume
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;spray_plant;--budget;128;--fixed-budget;--trials;3;--envs;8;--candidates;2;--no-render;--resume;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_smoke"
            "-DEXPECT=report.md" "-DEXPECT_ERR=grasp candidates: 2 reused.*resumed from .* at 64 episodes.*the policy tested is the one after update" -DEXPECT_RC=0
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  # A fresh run into a folder that holds a trained policy is refused before anything in it is
  # written (--resume continues it, --overwrite replaces it); a run into a folder another run holds
  # is refused too (the lock is held here by util-linux's flock around the second run).
  add_test(NAME examples.mujoco.demo_refuses_to_replace_a_trained_policy
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;spray_plant;--budget;16;--trials;2;--envs;4;--candidates;1;--no-render;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_smoke"
            "-DEXPECT_ERR=demo_smoke/spray_plant/policy.json' holds a trained policy: continue that run with --resume, replace it with --overwrite.*nothing was changed"
            -DEXPECT_RC=1 -DEXPECT_NO_STDOUT=ON
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  set_tests_properties(examples.mujoco.demo_refuses_to_replace_a_trained_policy PROPERTIES
                       LABELS "examples" FIXTURES_REQUIRED codex_demo_output
                       RESOURCE_LOCK codex_demo_smoke_folder)
  find_program(CODEX_FLOCK flock)
  if(CODEX_FLOCK)
    add_test(NAME examples.mujoco.demo_refuses_a_folder_another_run_holds
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=${CODEX_FLOCK} -DINPUT=
              "-DARGS=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke/spray_plant/.codex-run.lock;$<TARGET_FILE:codex-demo>;--task;spray_plant;--resume;--budget;16;--trials;2;--no-render;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_smoke"
              "-DEXPECT_ERR=another run is writing '.*demo_smoke/spray_plant'.*wait for it to finish or write to another folder"
              -DEXPECT_RC=1 -DEXPECT_NO_STDOUT=ON
              -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
    set_tests_properties(examples.mujoco.demo_refuses_a_folder_another_run_holds PROPERTIES
                         LABELS "examples" FIXTURES_REQUIRED codex_demo_output
                         RESOURCE_LOCK codex_demo_smoke_folder)
  endif()
  # Another task's run candidates, given with --candidates FILE, are refused by the task they record.
  add_test(NAME examples.mujoco.demo_refuses_candidates_of_another_task
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-demo> -DINPUT=
            "-DARGS=--task;glue_wood;--candidates;${CMAKE_CURRENT_BINARY_DIR}/demo_smoke/spray_plant/candidates.json;--budget;16;--trials;2;--no-render;--out;${CMAKE_CURRENT_BINARY_DIR}/demo_other_task"
            "-DEXPECT_ERR=spray_plant/candidates.json': field 'task.name' is 'spray_plant': .*another task than 'glue_wood'"
            -DEXPECT_RC=1
            -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
  set_tests_properties(examples.mujoco.demo_refuses_candidates_of_another_task PROPERTIES
                       LABELS "examples" FIXTURES_REQUIRED codex_demo_output)
  if(TARGET codex-synthesize)
    add_test(NAME examples.mujoco.demo_given_candidates
      COMMAND ${CMAKE_COMMAND} -DSYNTHESIZE=$<TARGET_FILE:codex-synthesize>
              -DDEMO=$<TARGET_FILE:codex-demo> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_given
              -P ${PROJECT_SOURCE_DIR}/tests/mujoco/demo_given_candidates.cmake)
    set_tests_properties(examples.mujoco.demo_given_candidates PROPERTIES LABELS "examples")
  endif()
  add_test(NAME examples.mujoco.demo_resume_edited_task
    COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:codex-demo>
            -DSMOKE_RUN=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke/spray_plant
            -DTASK=${CMAKE_CURRENT_SOURCE_DIR}/tasks/spray_plant.json
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_edited
            -P ${PROJECT_SOURCE_DIR}/tests/mujoco/demo_resume_edited_task.cmake)
  set_tests_properties(examples.mujoco.demo_resume_edited_task PROPERTIES LABELS "examples"
                       FIXTURES_REQUIRED codex_demo_output)
  add_test(NAME examples.mujoco.demo_resume_other_solver
    COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:codex-demo>
            -DSMOKE_RUN=${CMAKE_CURRENT_BINARY_DIR}/demo_smoke/spray_plant
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_other_solver
            -P ${PROJECT_SOURCE_DIR}/tests/mujoco/demo_resume_other_solver.cmake)
  set_tests_properties(examples.mujoco.demo_resume_other_solver PROPERTIES LABELS "examples"
                       FIXTURES_REQUIRED codex_demo_output)
  codex_add_cli_test(NAME examples.mujoco.demo_unknown_synthesis_solver PROGRAM codex-demo
                     ARGS --task spray_plant --synthesis-solver ipopt
                     EXPECT_ERR "synthesis solver 'ipopt' is not one of nlopt" EXPECT_RC 2
                     NO_STDOUT)
  # Two MPI ranks train one policy and resume it (when MPI is found).
  if(TARGET codex::mpi)
    string(REPLACE ";" "|" codex_demo_mpirun_arg "${CODEX_MPIRUN_2}")
    add_test(NAME examples.mujoco.demo_mpi_2_ranks
      COMMAND ${CMAKE_COMMAND} "-DMPIRUN=${codex_demo_mpirun_arg}" -DDEMO=$<TARGET_FILE:codex-demo>
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/demo_mpi
              -P ${PROJECT_SOURCE_DIR}/tests/mujoco/demo_mpi.cmake)
    set_tests_properties(examples.mujoco.demo_mpi_2_ranks PROPERTIES LABELS "examples;mpi"
      PROCESSORS 2 ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endif()
  codex_add_cli_test(NAME examples.mujoco.demo_help PROGRAM codex-demo ARGS --help
                     EXPECT "usage: codex-demo")
  codex_add_cli_test(NAME examples.mujoco.demo_budget_limit_below_budget PROGRAM codex-demo
                     ARGS --task spray_plant --budget 600 --budget-limit 300
                     EXPECT_ERR "--budget-limit 300 is below --budget 600" EXPECT_RC 2 NO_STDOUT)
  codex_add_cli_test(NAME examples.mujoco.demo_fractional_budget PROGRAM codex-demo
                     ARGS --task spray_plant --budget 2.9 EXPECT_ERR "--budget needs an integer"
                     EXPECT_RC 2 NO_STDOUT)
  set_tests_properties(examples.mujoco.demo_smoke examples.mujoco.demo_bad_task
                       examples.mujoco.demo_resume PROPERTIES LABELS "examples")
  set_tests_properties(examples.mujoco.demo_smoke PROPERTIES FIXTURES_SETUP codex_demo_output)
  set_tests_properties(examples.mujoco.demo_resume PROPERTIES
                       FIXTURES_REQUIRED "codex_demo_output;codex_demo_html_checked"
                       RESOURCE_LOCK codex_demo_smoke_folder)
endif()
