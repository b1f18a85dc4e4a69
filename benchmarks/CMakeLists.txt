find_package(benchmark REQUIRED)

# codex_add_benchmark(<name> [LIBS ...]): benchmarks/<name>.cpp as executable <name>.
# codex is header-only, so the instruction set is the user's choice; the benchmarks are built
# without -march flags (SSE2 on x86-64) unless this is on, which measures what this machine's
# vector units give (AVX2/FMA GEMM in Eigen, for the PPO update).
option(CODEX_BENCHMARK_MARCH_NATIVE "Build the benchmarks with -march=native" OFF)

function(codex_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE codex::codex codex_project_warnings benchmark::benchmark
                        ${ARG_LIBS})
  if(CODEX_BENCHMARK_MARCH_NATIVE)
    target_compile_options(${name} PRIVATE -march=native)
  endif()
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
# The same PPO update in LibTorch, measured beside codex's in one run: optional, built only when
# CMake finds LibTorch (Debian libtorch-dev); nothing else needs it.
find_package(Torch QUIET)
if(Torch_FOUND)
  if(OpenMP_CXX_FOUND)
    codex_add_benchmark(ppo_update_libtorch_benchmark LIBS ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX)
  else()
    codex_add_benchmark(ppo_update_libtorch_benchmark LIBS ${TORCH_LIBRARIES})
  endif()
  message(STATUS "codex: LibTorch ${Torch_VERSION} found, building ppo_update_libtorch_benchmark")
endif()
codex_add_benchmark(kinematics_geometry_benchmark)
codex_add_benchmark(grasp_synthesis_benchmark LIBS codex::synthesis_instances)
# PPO over MPI ranks (mpirun -np K ppo_mpi_benchmark), when MPI is found.
if(TARGET codex::mpi)
  codex_add_benchmark(ppo_mpi_benchmark LIBS codex::mpi)
endif()
# Q2: the goal poses of Gaussian CEM and PIVOT, judged by each task's function (reads task files:
# codex::io; the mesh tasks also need codex::assimp and are reported as skipped without it).
if(TARGET codex::io)
  if(TARGET codex::assimp)
    codex_add_benchmark(goal_proposer_benchmark LIBS codex::io codex::assimp)
  else()
    codex_add_benchmark(goal_proposer_benchmark LIBS codex::io)
  endif()
  target_compile_definitions(goal_proposer_benchmark PRIVATE
    CODEX_BENCHMARK_TASKS_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/tasks")
endif()
# Simulation throughput of the MuJoCo adapter, floating hand and Panda (needs the MuJoCo example).
if(TARGET codex::mujoco)
  codex_add_benchmark(simulation_throughput_benchmark LIBS codex::mujoco)
  # Not a timing benchmark: where and why the simulated arm stops on a run's candidates.
  if(TARGET codex::ompl)
    add_executable(arm_reach_diagnosis arm_reach_diagnosis.cpp)
    target_link_libraries(arm_reach_diagnosis PRIVATE codex::mujoco codex::ompl
                          codex_project_warnings)
    add_executable(drop_diagnosis drop_diagnosis.cpp)
    target_link_libraries(drop_diagnosis PRIVATE codex::mujoco codex::ompl codex_project_warnings)
  endif()
endif()
