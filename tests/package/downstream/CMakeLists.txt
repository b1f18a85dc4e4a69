cmake_minimum_required(VERSION 3.20)
project(codex_downstream_app LANGUAGES CXX)

if(CODEX_CONSUME STREQUAL "find_package")
  find_package(codex 0.1 CONFIG REQUIRED)
elseif(CODEX_CONSUME STREQUAL "fetch_content")
  include(FetchContent)
  FetchContent_Declare(codex URL file://${CODEX_SOURCE_ARCHIVE})
  FetchContent_MakeAvailable(codex)
else()
  add_subdirectory(${CODEX_SOURCE_DIR} codex)
  if(TARGET geometry_tests OR CODEX_BUILD_TESTS)
    message(FATAL_ERROR "codex built its tests as a subproject; they should default to OFF")
  endif()
endif()

add_executable(codex_downstream_app main.cpp second_unit.cpp)
target_link_libraries(codex_downstream_app PRIVATE codex::codex)
# Whole library in both units (find_package: the install must carry every header, and a non-inline
# definition in any header would fail to link), or a small part of it (add_subdirectory and
# fetch_content consume the source tree itself, so one header found proves the include path; this
# saves four compilations of codex.hpp, about a minute each, in the CI run).
option(CODEX_DOWNSTREAM_WHOLE_LIBRARY "include codex/codex.hpp in both translation units" ON)
if(NOT CODEX_DOWNSTREAM_WHOLE_LIBRARY)
  target_compile_definitions(codex_downstream_app PRIVATE CODEX_DOWNSTREAM_SMALL=1)
endif()
