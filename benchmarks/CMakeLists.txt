find_package(benchmark REQUIRED)

# codex_add_benchmark(<name> [LIBS ...]): benchmarks/<name>.cpp as executable <name>.
function(codex_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE codex::codex codex_project_warnings benchmark::benchmark
                        ${ARG_LIBS})
endfunction()

if(TARGET codex::qhull)
  codex_add_benchmark(force_closure_benchmark LIBS codex::qhull)
else()
  codex_add_benchmark(force_closure_benchmark)
endif()
codex_add_benchmark(cem_benchmark)
codex_add_benchmark(ppo_pendulum_benchmark)
# Eigen parallelises large matrix products with OpenMP; the update benchmark measures 1 and 2 threads.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  codex_add_benchmark(ppo_update_benchmark LIBS OpenMP::OpenMP_CXX)
else()
  codex_add_benchmark(ppo_update_benchmark)
endif()
codex_add_benchmark(kinematics_geometry_benchmark)
codex_add_benchmark(grasp_synthesis_benchmark)
