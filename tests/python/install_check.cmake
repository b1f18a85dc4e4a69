# cmake --install of codex's python component into PREFIX, then `import codex` from PREFIX/SITE
# alone (run from PREFIX, so that neither the build tree nor the current folder is on the path) and one l* evaluation.
foreach(var BUILD_DIR PREFIX PYTHON SITE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_check.cmake needs -D${var}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}" --component python
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install --component python failed (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${PREFIX}/${SITE}" "${PYTHON}" -c
  "import codex, numpy as np; assert codex.__file__.startswith('${PREFIX}'), codex.__file__; r = codex.min_weight_metric(np.array([[0.0, 0, 0.05], [0, 0, -0.05]]), np.array([[0.0, 0, -1], [0, 0, 1]])); print(codex.__file__, r.l_star)"
  WORKING_DIRECTORY "${PREFIX}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import codex from the installed package failed (${rc}):\n${out}\n${err}")
endif()
message(STATUS "installed codex imports: ${out}")
