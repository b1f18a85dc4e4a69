# Builds and runs tests/package/downstream against codex in one of two ways:
#   MODE=find_package     : configure codex alone, install it to WORK_DIR/prefix, then find_package(codex)
#   MODE=add_subdirectory : the downstream project adds the codex source tree itself
foreach(var CODEX_SOURCE_DIR WORK_DIR MODE GENERATOR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_package_test.cmake needs -D${var}=...")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

set(downstream "${CODEX_SOURCE_DIR}/tests/package/downstream")
if(MODE STREQUAL "find_package")
  run(${CMAKE_COMMAND} -S "${CODEX_SOURCE_DIR}" -B "${WORK_DIR}/codex-build" -G "${GENERATOR}"
      -DCODEX_BUILD_TESTS=OFF -DCODEX_BUILD_EXAMPLES=OFF -DCODEX_BUILD_BENCHMARKS=OFF -DCODEX_BUILD_PYTHON=OFF
      -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
  run(${CMAKE_COMMAND} --install "${WORK_DIR}/codex-build")
  if(NOT EXISTS "${WORK_DIR}/prefix/share/codex/cmake/codexConfigVersion.cmake")
    message(FATAL_ERROR "install did not put codexConfigVersion.cmake in place")
  endif()
  run(${CMAKE_COMMAND} -S "${downstream}" -B "${WORK_DIR}/app-build" -G "${GENERATOR}"
      -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCODEX_CONSUME=find_package)
elseif(MODE STREQUAL "add_subdirectory")
  run(${CMAKE_COMMAND} -S "${downstream}" -B "${WORK_DIR}/app-build" -G "${GENERATOR}"
      -DCODEX_CONSUME=add_subdirectory -DCODEX_SOURCE_DIR=${CODEX_SOURCE_DIR}
      -DCODEX_DOWNSTREAM_WHOLE_LIBRARY=OFF)
elseif(MODE STREQUAL "fetch_content")
  # FetchContent as a user would use it: from an archive of the source tree (without build folders).
  file(GLOB top_entries RELATIVE "${CODEX_SOURCE_DIR}" "${CODEX_SOURCE_DIR}/*")
  set(members "")
  foreach(entry ${top_entries})
    if(entry MATCHES "^(include|src|cmake|tests|examples|benchmarks|python|CMakeLists.txt|LICENSE)$")
      list(APPEND members "${entry}")
    endif()
  endforeach()
  execute_process(COMMAND ${CMAKE_COMMAND} -E tar czf "${WORK_DIR}/codex-src.tar.gz" ${members}
                  WORKING_DIRECTORY "${CODEX_SOURCE_DIR}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "could not archive the codex sources")
  endif()
  run(${CMAKE_COMMAND} -S "${downstream}" -B "${WORK_DIR}/app-build" -G "${GENERATOR}"
      -DCODEX_CONSUME=fetch_content -DCODEX_SOURCE_ARCHIVE=${WORK_DIR}/codex-src.tar.gz
      -DCODEX_DOWNSTREAM_WHOLE_LIBRARY=OFF)
else()
  message(FATAL_ERROR "unknown MODE '${MODE}'")
endif()
run(${CMAKE_COMMAND} --build "${WORK_DIR}/app-build" --parallel 2)
run("${WORK_DIR}/app-build/codex_downstream_app")
message(STATUS "downstream app built and ran through ${MODE}")
