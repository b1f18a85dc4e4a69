cmake_minimum_required(VERSION 3.20)
project(codex VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Compositional dexterous functional manipulation without demonstrations")

# Tests, examples and benchmarks are built when codex is the top-level project and stay out of the
# way when a user pulls codex in with add_subdirectory or FetchContent.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(codex_is_top_level ON)
else()
  set(codex_is_top_level OFF)
endif()
option(CODEX_BUILD_TESTS "Build the codex unit tests" ${codex_is_top_level})
option(CODEX_BUILD_EXAMPLES "Build the codex example programs" ${codex_is_top_level})
option(CODEX_BUILD_BENCHMARKS "Build the codex benchmarks" ${codex_is_top_level})
option(CODEX_BUILD_PYTHON "Build the codex Python package (pybind11), when pybind11 and Python are found" ${codex_is_top_level})
option(CODEX_WARNINGS_AS_ERRORS "Treat warnings in codex's own targets as errors" ${codex_is_top_level})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(fcl REQUIRED)

include(GNUInstallDirs)

add_library(codex INTERFACE)
add_library(codex::codex ALIAS codex)
target_include_directories(codex INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(codex INTERFACE cxx_std_20)
target_link_libraries(codex INTERFACE Eigen3::Eigen NLopt::nlopt fcl)

# Optional: Ferrari–Canny through qhull's reentrant API. The target codex::qhull adds the define and the
# library so that only users who want the epsilon metric link qhull.
find_package(Qhull CONFIG QUIET)
if(TARGET Qhull::qhull_r)
  add_library(codex_qhull INTERFACE)
  add_library(codex::qhull ALIAS codex_qhull)
  target_link_libraries(codex_qhull INTERFACE codex Qhull::qhull_r)
  target_compile_definitions(codex_qhull INTERFACE CODEX_HAS_QHULL=1)
  set_target_properties(codex_qhull PROPERTIES EXPORT_NAME qhull)
  set(codex_export_targets codex codex_qhull)
  message(STATUS "codex: qhull found, Ferrari-Canny epsilon enabled (codex::qhull)")
else()
  set(codex_export_targets codex)
  message(STATUS "codex: qhull not found, Ferrari-Canny epsilon skipped (install libqhull-dev)")
endif()

# Optional: mesh files of any common format through assimp (codex/geometry/mesh_loading.hpp). The
# target codex::assimp adds the define and the library.
find_package(assimp CONFIG QUIET)
if(TARGET assimp::assimp)
  add_library(codex_assimp INTERFACE)
  add_library(codex::assimp ALIAS codex_assimp)
  target_link_libraries(codex_assimp INTERFACE codex assimp::assimp)
  target_compile_definitions(codex_assimp INTERFACE CODEX_HAS_ASSIMP=1)
  set_target_properties(codex_assimp PROPERTIES EXPORT_NAME assimp)
  list(APPEND codex_export_targets codex_assimp)
  message(STATUS "codex: assimp found, mesh loading enabled (codex::assimp)")
else()
  message(STATUS "codex: assimp not found, codex/geometry/mesh_loading.hpp unusable (install libassimp-dev)")
endif()

# Optional: planned arm motion through OMPL (codex/kinematics/arm_planner.hpp; Debian libompl-dev).
# OMPL's CMake file gives variables, not a target; codex::ompl carries them. Build tree only, not
# exported (an installed codex's users link OMPL themselves, as for codex::video).
find_package(ompl CONFIG QUIET)
if(OMPL_FOUND)
  add_library(codex_ompl INTERFACE)
  add_library(codex::ompl ALIAS codex_ompl)
  target_include_directories(codex_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  # OMPL_LIBRARIES's first entry is libompl itself; Debian's file then lists Boost's development
  # symlinks, which libompl-dev does not install. libompl names its own Boost libraries, and codex
  # calls no Boost library directly, so libompl alone is linked.
  list(GET OMPL_LIBRARIES 0 codex_ompl_library)
  target_link_libraries(codex_ompl INTERFACE codex ${codex_ompl_library})
  target_compile_definitions(codex_ompl INTERFACE CODEX_HAS_OMPL=1)
  message(STATUS "codex: OMPL ${OMPL_VERSION} found, planned arm motion enabled (codex::ompl)")
else()
  message(STATUS "codex: OMPL not found, codex/kinematics/arm_planner.hpp unusable (install libompl-dev)")
endif()

# Optional: H.264 MP4 videos through FFmpeg's libraries (codex/io/mp4_video.hpp; Debian:
# libavcodec-dev, libavformat-dev, libswscale-dev, libavutil-dev), found with pkg-config. The
# target codex::video links them; it is not exported (an installed codex's users link FFmpeg
# themselves: the header needs nothing else).
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(CODEX_FFMPEG QUIET IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
endif()
if(CODEX_FFMPEG_FOUND)
  add_library(codex_video INTERFACE)
  add_library(codex::video ALIAS codex_video)
  target_link_libraries(codex_video INTERFACE codex PkgConfig::CODEX_FFMPEG)
  target_compile_definitions(codex_video INTERFACE CODEX_HAS_VIDEO=1)
  message(STATUS "codex: FFmpeg found, MP4 videos enabled (codex::video)")
else()
  message(STATUS "codex: FFmpeg not found, codex/io/mp4_video.hpp unusable (install libavcodec-dev libavformat-dev libswscale-dev)")
endif()

# Optional: the run-file readers and writers (codex/run/run_files.hpp) through nlohmann/json. The
# target codex::io adds the library, so only users who read or write run files need it.
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND)
  add_library(codex_io INTERFACE)
  add_library(codex::io ALIAS codex_io)
  target_link_libraries(codex_io INTERFACE codex nlohmann_json::nlohmann_json)
  set_target_properties(codex_io PROPERTIES EXPORT_NAME io)
  list(APPEND codex_export_targets codex_io)
  message(STATUS "codex: nlohmann_json found, run-file readers enabled (codex::io)")
else()
  message(STATUS "codex: nlohmann_json not found, codex/run/run_files.hpp unusable (install nlohmann-json3-dev)")
endif()

# Optional: data-parallel training over processes and machines through MPI
# (codex/distributed/mpi_communicator.hpp; Debian: libopenmpi-dev openmpi-bin). The target codex::mpi
# adds MPI; without it everything runs in one process. CODEX_WITH_MPI=OFF ignores an installed MPI.
option(CODEX_WITH_MPI "Use MPI when it is found (codex::mpi, the 2-rank tests, codex-demo under mpirun)" ON)
if(CODEX_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  add_library(codex_mpi INTERFACE)
  add_library(codex::mpi ALIAS codex_mpi)
  target_link_libraries(codex_mpi INTERFACE codex MPI::MPI_CXX)
  target_compile_definitions(codex_mpi INTERFACE CODEX_HAS_MPI=1)
  set_target_properties(codex_mpi PROPERTIES EXPORT_NAME mpi)
  list(APPEND codex_export_targets codex_mpi)
  # How codex's tests start 2 ranks: Open MPI also wants --oversubscribe on a machine that reports
  # fewer than 2 slots.
  set(CODEX_MPIRUN_2 ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 ${MPIEXEC_PREFLAGS})
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE codex_mpiexec_version
                  ERROR_QUIET)
  if(codex_mpiexec_version MATCHES "Open MPI|OpenRTE")
    list(APPEND CODEX_MPIRUN_2 --oversubscribe)
  endif()
  string(REGEX MATCH "[^\n]*" codex_mpiexec_version "${codex_mpiexec_version}")
  message(STATUS "codex: MPI found (${codex_mpiexec_version}), multi-process training enabled (codex::mpi)")
else()
  message(STATUS "codex: MPI not found or CODEX_WITH_MPI=OFF, codex/distributed/mpi_communicator.hpp unusable (install libopenmpi-dev openmpi-bin)")
endif()

# Warning flags for codex's own tests, examples and benchmarks (never forced on users).
add_library(codex_project_warnings INTERFACE)
target_compile_options(codex_project_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CODEX_WARNINGS_AS_ERRORS}>:-Werror>)
# GCC 12's -Wrestrict fires on std::string concatenation inside libstdc++ at -O3 (GCC bug 105329,
# fixed in 13): a false positive in the standard library's code, not ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(codex_project_warnings INTERFACE -Wno-restrict)
endif()

# The synthesizer's common instantiations compiled once (codex/synthesis/synthesizer_instances.hpp):
# codex's programs, benchmarks and Python package link it, so that each does not instantiate the
# synthesizer again for every hand and object kind. Built only when a target links it, and not
# installed: the library itself stays header-only.
add_library(codex_synthesis_instances STATIC EXCLUDE_FROM_ALL
  src/synthesis/synthesizer_instances_leap_primitives.cpp
  src/synthesis/synthesizer_instances_leap_fields.cpp
  src/synthesis/synthesizer_instances_allegro.cpp)
add_library(codex::synthesis_instances ALIAS codex_synthesis_instances)
target_link_libraries(codex_synthesis_instances PUBLIC codex)
target_compile_definitions(codex_synthesis_instances INTERFACE CODEX_SYNTHESIS_INSTANCES=1)
# The Python package is a shared module.
set_target_properties(codex_synthesis_instances PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(codex_synthesis_instances PRIVATE codex_project_warnings)

include(CMakePackageConfigHelpers)
install(DIRECTORY include/codex DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${codex_export_targets} EXPORT codexTargets)
install(EXPORT codexTargets NAMESPACE codex:: DESTINATION ${CMAKE_INSTALL_DATADIR}/codex/cmake)
configure_package_config_file(cmake/codexConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/codexConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/codex/cmake)
# Header-only: the version file does not pin the architecture.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/codexConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/codexConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/codexConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/codex/cmake)

if(CODEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CODEX_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(CODEX_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# After the examples: the bindings' environment uses the MuJoCo adapter (codex::mujoco) when built.
if(CODEX_BUILD_PYTHON)
  add_subdirectory(python)
endif()
