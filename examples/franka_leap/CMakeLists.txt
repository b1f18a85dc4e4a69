# The Franka Panda + LEAP hand adapter: a Dynamixel Protocol 2.0 driver (no dependency beyond POSIX),
# the Panda over libfranka 0.9.x when CMake finds it, and codex-run-policy.
add_library(codex_franka_leap INTERFACE)
target_include_directories(codex_franka_leap INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(codex_franka_leap INTERFACE codex::codex)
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
  target_link_libraries(codex-run-policy PRIVATE codex_franka_leap nlohmann_json::nlohmann_json codex_project_warnings)
  install(TARGETS codex-run-policy RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
  if(CODEX_BUILD_TESTS AND TARGET codex-demo)
    # The policy codex-demo's smoke run saved, on the robot in dry run: every command logged.
    add_test(NAME examples.franka_leap.run_policy_dry_run
      COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:codex-run-policy> -DINPUT=
              "-DARGS=--task;${PROJECT_SOURCE_DIR}/examples/mujoco/tasks/spray_plant.json;--run;${CMAKE_BINARY_DIR}/examples/mujoco/demo_smoke/spray_plant;--candidate;1;--dry-run"
              "-DEXPECT=arm target" "-DEXPECT_ERR=targets followed" -DEXPECT_RC=0
              -P ${PROJECT_SOURCE_DIR}/examples/grasp_metrics/run_cli_test.cmake)
    set_tests_properties(examples.franka_leap.run_policy_dry_run PROPERTIES
                         LABELS "examples" FIXTURES_REQUIRED codex_demo_output)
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
    gtest_discover_tests(franka_leap_${name}_test PROPERTIES LABELS "unit;franka_leap" DISCOVERY_TIMEOUT 60)
  endforeach()
endif()
