# Example programs. Those that need optional packages are built when the package is found and skipped
# with one line otherwise.
add_subdirectory(grasp_metrics)
add_subdirectory(synthesize)
add_subdirectory(mujoco)
add_subdirectory(franka_leap)
add_subdirectory(vlm)
