find_package(GTest REQUIRED)
include(GoogleTest)

# codex_add_test(<module> <name> [LIBS ...] [OWN_EXECUTABLE]): tests/<module>/<name>_test.cpp, whose
# cases are registered with CTest individually (label unit; gtest_discover_tests keeps only the first
# label of a list, so there is one). The files of one module build into
# one executable, <module>_tests, compiled as unity sources (several test files per translation unit,
# CODEX_UNIT_TEST_BATCH of them): the headers they share are parsed and their templates instantiated
# once per batch instead of once per file (the saving is in benchmarks/README.md, "Where the test
# command's time goes"). A test that changes how a library is
# compiled (the allocation counter redefines Eigen's assertion and replaces operator new) is
# OWN_EXECUTABLE: <module>_<name>_test, alone.
# CODEX_BUILD_UNIT_TESTS=OFF leaves these out and keeps the rest (the examples', Python, packaging,
# compile-fail, header and MPI tests): scripts/test.sh builds the unit tests once, under ASan + UBSan
# (scripts/sanitizers.sh), instead of twice.
option(CODEX_BUILD_UNIT_TESTS "Build the library's unit tests (tests/<module>/, label unit)" ON)
set(CODEX_UNIT_TEST_BATCH 6 CACHE STRING
    "Unit test files per translation unit (1: each file alone, as a compiler error is easiest to read)")
function(codex_add_test module name)
  if(NOT CODEX_BUILD_UNIT_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "OWN_EXECUTABLE" "" "LIBS" ${ARGN})
  if(ARG_OWN_EXECUTABLE)
    set(target ${module}_${name}_test)
  else()
    set(target ${module}_tests)
  endif()
  if(NOT TARGET ${target})
    add_executable(${target})
    set_property(GLOBAL APPEND PROPERTY CODEX_UNIT_TEST_TARGETS ${target})
    target_link_libraries(${target} PRIVATE codex::codex codex_project_warnings GTest::gtest_main)
    if(NOT ARG_OWN_EXECUTABLE)
      set_target_properties(${target} PROPERTIES UNITY_BUILD ON
                            UNITY_BUILD_BATCH_SIZE ${CODEX_UNIT_TEST_BATCH})
    endif()
    gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
  target_sources(${target} PRIVATE ${module}/${name}_test.cpp)
  if(ARG_LIBS)
    target_link_libraries(${target} PRIVATE ${ARG_LIBS})
  endif()
endfunction()

codex_add_test(geometry se3)
codex_add_test(geometry so3_sampling)
codex_add_test(geometry frames)
codex_add_test(geometry mesh_repair)
codex_add_test(geometry convex_decomposition)
if(TARGET codex::assimp)
  codex_add_test(geometry mesh_loading LIBS codex::assimp)
  if(TARGET codex::io AND TARGET geometry_tests)
    # The formats through the whole synthesis request (mesh_object, synthesis_json).
    target_link_libraries(geometry_tests PRIVATE codex::io)
    set_source_files_properties(geometry/mesh_loading_test.cpp PROPERTIES
                                COMPILE_DEFINITIONS CODEX_TEST_SYNTHESIS_JSON=1)
  endif()
endif()


# Packaging: install to a temporary prefix and build a downstream project with find_package(codex), and
# consume the source tree with add_subdirectory. These configure whole projects, so they are labelled
# "package" and left out of the sanitizer run.
add_test(NAME package.find_package
  COMMAND ${CMAKE_COMMAND} -DCODEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_find -DMODE=find_package
          -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
add_test(NAME package.add_subdirectory
  COMMAND ${CMAKE_COMMAND} -DCODEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_subdir -DMODE=add_subdirectory
          -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
add_test(NAME package.fetch_content
  COMMAND ${CMAKE_COMMAND} -DCODEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_fetch -DMODE=fetch_content
          -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
set_tests_properties(package.find_package package.add_subdirectory package.fetch_content
                     PROPERTIES LABELS package)

# The headline tables of README.md and benchmarks/README.md against the committed result files
# (benchmarks/tables.py --check), and the generator's own tests. Standard-library Python only.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME documents.tables_check
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/benchmarks/tables.py --check
            --root ${PROJECT_SOURCE_DIR})
  add_test(NAME documents.tables_test
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/documents/tables_test.py)
  set_tests_properties(documents.tables_check documents.tables_test PROPERTIES LABELS documents)
endif()

codex_add_test(grasp wrench_matrix)
codex_add_test(grasp min_weight_lp)
codex_add_test(grasp min_weight)
codex_add_test(grasp smoothed_min_weight)
codex_add_test(grasp batch)
codex_add_test(grasp no_allocation OWN_EXECUTABLE)
if(TARGET codex::qhull)
  codex_add_test(grasp ferrari_canny LIBS codex::qhull)
endif()

codex_add_test(cem search)
codex_add_test(cem cem_proposer)
codex_add_test(cem spaces)
codex_add_test(cem space_properties)
codex_add_test(cem pivot_proposer)
codex_add_test(cem anchor)
codex_add_test(cem geometric_scorer)

codex_add_test(rl mlp)
codex_add_test(rl adam)
codex_add_test(rl normalizer)
codex_add_test(rl gae)
codex_add_test(rl gaussian_policy)
codex_add_test(rl ppo)
codex_add_test(rl training_log)
codex_add_test(rl adaptive_budget)

codex_add_test(distributed communicator)
# Data-parallel PPO over MPI, under `mpirun -np 2` (label "mpi", not "unit": the sanitizer run leaves
# it out). Root may run it (Open MPI refuses root unless told), and Open MPI may place 2 ranks on a
# machine that reports fewer slots.
if(TARGET codex::mpi)
  add_executable(distributed_mpi_ppo_test distributed/mpi_ppo_test.cpp)
  target_link_libraries(distributed_mpi_ppo_test PRIVATE codex::mpi codex_project_warnings GTest::gtest)
  add_test(NAME distributed.mpi_2_ranks.collectives
    COMMAND ${CODEX_MPIRUN_2} $<TARGET_FILE:distributed_mpi_ppo_test> ${MPIEXEC_POSTFLAGS}
            --gtest_filter=-*Learn*)
  add_test(NAME distributed.mpi_2_ranks.pendulum_learns
    COMMAND ${CODEX_MPIRUN_2} $<TARGET_FILE:distributed_mpi_ppo_test> ${MPIEXEC_POSTFLAGS}
            --gtest_filter=*Learn*)
  set_tests_properties(distributed.mpi_2_ranks.collectives distributed.mpi_2_ranks.pendulum_learns
    PROPERTIES LABELS "mpi;distributed" PROCESSORS 2 TIMEOUT 600
               ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
codex_add_test(io html_report)
codex_add_test(io command_line)
codex_add_test(run run_folder_lock)
codex_add_test(run mechanism_force)
codex_add_test(core callbacks)
codex_add_test(core atomic_file)

codex_add_test(kinematics kinematic_tree)
codex_add_test(kinematics leap_hand)
codex_add_test(kinematics hand_model)
codex_add_test(kinematics panda)
codex_add_test(kinematics arm_motion)
codex_add_test(kinematics arm_workspace)
if(TARGET codex::ompl)
  codex_add_test(kinematics arm_planner LIBS codex::ompl)
endif()
codex_add_test(kinematics hand_collision)
codex_add_test(kinematics fingertip_force)
codex_add_test(geometry signed_distance)
codex_add_test(geometry mesh_sdf)
codex_add_test(geometry segment_distance)
codex_add_test(geometry sdf_properties)

codex_add_test(optim dual_active_set_qp OWN_EXECUTABLE)
codex_add_test(optim sqp OWN_EXECUTABLE)
codex_add_test(synthesis functional_grasp_problem)
codex_add_test(synthesis synthesizer)

codex_add_test(primitive action)
codex_add_test(primitive primitive)
codex_add_test(primitive reward)
codex_add_test(primitive squeeze)
codex_add_test(env primitive_env)
codex_add_test(env learning_signal)
codex_add_test(env hand_generic)
codex_add_test(env simulator_conformance)
codex_add_test(env domain_randomisation)
codex_add_test(eval evaluation)
codex_add_test(eval grasp_reach)
# A backend missing a member must fail to compile with a message naming it.
get_target_property(codex_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(codex_compile_fail_includes -I${PROJECT_SOURCE_DIR}/include)
foreach(dir ${codex_eigen_includes})
  list(APPEND codex_compile_fail_includes -I${dir})
endforeach()
# codex_add_compile_fail_test(<name> <source> <regex>): <source> must fail to compile, and the
# diagnostics must match <regex> (the guiding message of the check the user's path goes through).
function(codex_add_compile_fail_test name source expect)
  add_test(NAME compile_fail.${name}
    COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} "-DINCLUDES=${codex_compile_fail_includes}"
            -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/env/compile_fail/${source}
            "-DEXPECT=${expect}" -P ${CMAKE_CURRENT_SOURCE_DIR}/env/compile_fail/run_compile_fail.cmake)
  set_tests_properties(compile_fail.${name} PROPERTIES LABELS "compile_fail")
endfunction()
codex_add_compile_fail_test(check_simulator_missing_object_pose missing_object_pose.cpp
                            "needs object_pose\\(\\)")
codex_add_compile_fail_test(primitive_env_missing_object_pose primitive_env_bad_sim.cpp
                            "codex backend: needs object_pose\\(\\)")
codex_add_compile_fail_test(primitive_hand_missing_reference_posture primitive_bad_hand.cpp
                            "codex HandModel: the hand needs .Eigen::VectorXd reference_posture")
codex_add_compile_fail_test(search_scorer_missing_concurrent search_bad_scorer.cpp
                            "codex Scorer: needs .bool concurrent\\(\\) const")
codex_add_compile_fail_test(search_proposer_wrong_propose search_bad_proposer.cpp
                            "codex Proposer: needs")
codex_add_compile_fail_test(synthesis_field_missing_hessian synthesis_bad_sdf.cpp
                            "codex SignedDistanceField: needs .Matrix3 hessian")

if(TARGET codex::io)
  codex_add_test(run run_files LIBS codex::io)
  codex_add_test(run task_run LIBS codex::io)
  codex_add_test(run hand_list LIBS codex::io)
  codex_add_test(io utf8 LIBS codex::io)
  if(TARGET codex::video)
    codex_add_test(io mp4_video LIBS codex::video)
  endif()
  codex_add_test(task task_file LIBS codex::io)
  # The shipped task files, for the check that they use only known keys.
  set_source_files_properties(task/task_file_test.cpp PROPERTIES COMPILE_DEFINITIONS
                              CODEX_TASKS_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/tasks")
  if(TARGET codex::assimp AND TARGET task_tests)
    target_link_libraries(task_tests PRIVATE codex::assimp)
  endif()
endif()

# Every public header compiles on its own, and twice in one translation unit (its include guard
# works): one generated translation unit per header, built with the tests. Headers that need an
# optional dependency are built with the target that provides it, when it exists. (scripts/test.sh
# builds them once, with Clang, in the sanitizer tree, and turns them off in its GCC Release tree,
# which compiles the headers through the examples, benchmarks and Python package.)
option(CODEX_CHECK_HEADERS "compile every public header on its own" ON)
if(CODEX_CHECK_HEADERS)
file(GLOB_RECURSE codex_public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/include/codex/*.hpp)
# Every header of the run layer but the folder lock reads or writes JSON.
set(codex_headers_needing_io ${codex_public_headers})
list(FILTER codex_headers_needing_io INCLUDE REGEX "^codex/run/")
list(REMOVE_ITEM codex_headers_needing_io codex/run/run_folder_lock.hpp)
list(APPEND codex_headers_needing_io codex/task/task_file.hpp)
set(codex_headers_needing_qhull codex/grasp/ferrari_canny.hpp)
set(codex_headers_needing_assimp codex/geometry/mesh_loading.hpp)
set(codex_headers_needing_video codex/io/mp4_video.hpp)
set(codex_headers_needing_mpi codex/distributed/mpi_communicator.hpp)
set(codex_headers_needing_ompl codex/kinematics/arm_planner.hpp codex/env/planned_arm_motion.hpp)
set(codex_header_units_mpi "")
set(codex_header_units_ompl "")
set(codex_header_units_video "")
set(codex_header_units_assimp "")
set(codex_header_units_plain "")
set(codex_header_units_io "")
set(codex_header_units_qhull "")
# codex/codex.hpp, which only includes the others, is compiled (twice, in two units) by the
# package.find_package test; leaving it out here saves a minute of the build.
list(REMOVE_ITEM codex_public_headers codex/codex.hpp)
foreach(header ${codex_public_headers})
  string(MAKE_C_IDENTIFIER ${header} unit)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/header_units/${unit}.cpp)
  file(CONFIGURE OUTPUT ${source} CONTENT "#include <${header}>\n#include <${header}>\n")
  if(header IN_LIST codex_headers_needing_io)
    list(APPEND codex_header_units_io ${source})
  elseif(header IN_LIST codex_headers_needing_qhull)
    list(APPEND codex_header_units_qhull ${source})
  elseif(header IN_LIST codex_headers_needing_assimp)
    list(APPEND codex_header_units_assimp ${source})
  elseif(header IN_LIST codex_headers_needing_video)
    list(APPEND codex_header_units_video ${source})
  elseif(header IN_LIST codex_headers_needing_mpi)
    list(APPEND codex_header_units_mpi ${source})
  elseif(header IN_LIST codex_headers_needing_ompl)
    list(APPEND codex_header_units_ompl ${source})
  else()
    list(APPEND codex_header_units_plain ${source})
  endif()
endforeach()
add_library(codex_header_units OBJECT ${codex_header_units_plain})
target_link_libraries(codex_header_units PRIVATE codex::codex codex_project_warnings)
if(TARGET codex::io)
  add_library(codex_header_units_io OBJECT ${codex_header_units_io})
  target_link_libraries(codex_header_units_io PRIVATE codex::io codex_project_warnings)
endif()
if(TARGET codex::assimp)
  add_library(codex_header_units_assimp OBJECT ${codex_header_units_assimp})
  target_link_libraries(codex_header_units_assimp PRIVATE codex::assimp codex_project_warnings)
endif()
if(TARGET codex::video)
  add_library(codex_header_units_video OBJECT ${codex_header_units_video})
  target_link_libraries(codex_header_units_video PRIVATE codex::video codex_project_warnings)
endif()
if(TARGET codex::mpi)
  add_library(codex_header_units_mpi OBJECT ${codex_header_units_mpi})
  target_link_libraries(codex_header_units_mpi PRIVATE codex::mpi codex_project_warnings)
endif()
if(TARGET codex::ompl)
  add_library(codex_header_units_ompl OBJECT ${codex_header_units_ompl})
  target_link_libraries(codex_header_units_ompl PRIVATE codex::ompl codex_project_warnings)
endif()
if(TARGET codex::qhull)
  add_library(codex_header_units_qhull OBJECT ${codex_header_units_qhull})
  target_link_libraries(codex_header_units_qhull PRIVATE codex::qhull codex_project_warnings)
endif()
# codex_header_checks builds them all (scripts/sanitizers.sh names it).
add_custom_target(codex_header_checks)
foreach(units codex_header_units codex_header_units_io codex_header_units_assimp
        codex_header_units_video codex_header_units_mpi codex_header_units_ompl
        codex_header_units_qhull)
  if(TARGET ${units})
    add_dependencies(codex_header_checks ${units})
  endif()
endforeach()
endif()

# codex_unit_tests builds every unit-test executable above and nothing else (scripts/sanitizers.sh
# builds it in a tree configured with the examples, whose other targets it leaves alone).
get_property(codex_unit_test_targets GLOBAL PROPERTY CODEX_UNIT_TEST_TARGETS)
if(codex_unit_test_targets)
  add_custom_target(codex_unit_tests)
  add_dependencies(codex_unit_tests ${codex_unit_test_targets})
endif()
