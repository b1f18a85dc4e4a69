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
