# Example programs. Those that need optional packages are built when the package is found and skipped
# with one line otherwise.
include(${PROJECT_SOURCE_DIR}/cmake/CodexCliTest.cmake)
add_subdirectory(grasp_metrics)
add_subdirectory(synthesize)
add_subdirectory(mujoco)
add_subdirectory(franka_leap)
add_subdirectory(vlm)
