# The codex Python package (pybind11): build/python/codex/ holds __init__.py, mujoco.py and the
# extension _core, so that PYTHONPATH=build/python python3 -c "import codex" works after a build;
# cmake --install puts the package into the prefix's site-packages (CODEX_PYTHON_INSTALL_DIR).
# Needs Debian's pybind11-dev, python3-dev and python3-numpy; the tests python3-pytest.

# The interpreter: the one the user names (-DPython_EXECUTABLE=...), else the first python3 on PATH
# that has NumPy, else Debian's /usr/bin/python3 (a pyenv or venv interpreter without NumPy would
# build a module its tests cannot import).
if(NOT DEFINED Python_EXECUTABLE)
  find_program(codex_python_on_path NAMES python3 NO_CACHE)
  foreach(candidate ${codex_python_on_path} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(Python_EXECUTABLE "${candidate}" CACHE FILEPATH "Python interpreter for codex's bindings")
        break()
      endif()
    endif()
  endforeach()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND OR NOT TARGET codex::io)
  message(STATUS "codex: Python bindings skipped (need python3-dev, pybind11-dev, python3-numpy and nlohmann-json3-dev)")
  return()
endif()
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy" RESULT_VARIABLE codex_numpy_rc
                OUTPUT_QUIET ERROR_QUIET)
if(NOT codex_numpy_rc EQUAL 0)
  message(STATUS "codex: Python bindings skipped (${Python_EXECUTABLE} has no NumPy: install python3-numpy)")
  return()
endif()
message(STATUS "codex: Python bindings for ${Python_EXECUTABLE} (${Python_VERSION})")

set(codex_python_dir ${CMAKE_BINARY_DIR}/python/codex)
# One translation unit per part, so that both cores compile them.
set(codex_python_sources src/module.cpp src/metrics.cpp src/synthesis.cpp src/search.cpp)
if(TARGET codex::mujoco)
  list(APPEND codex_python_sources src/environment.cpp)
endif()
# NO_EXTRAS: no link-time optimisation (it made the link serial and took minutes).
pybind11_add_module(codex_python MODULE NO_EXTRAS ${codex_python_sources})
target_link_libraries(codex_python PRIVATE codex::codex codex::io codex::synthesis_instances
                      codex_project_warnings)
if(TARGET codex::assimp)
  target_link_libraries(codex_python PRIVATE codex::assimp)
endif()
if(TARGET codex::qhull)
  target_link_libraries(codex_python PRIVATE codex::qhull)
endif()
if(TARGET codex::mujoco)
  target_link_libraries(codex_python PRIVATE codex::mujoco)
  target_compile_definitions(codex_python PRIVATE CODEX_PYTHON_HAS_MUJOCO=1)
endif()
set_target_properties(codex_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${codex_python_dir})
configure_file(codex/__init__.py ${codex_python_dir}/__init__.py @ONLY)
configure_file(codex/mujoco.py ${codex_python_dir}/mujoco.py COPYONLY)

# Where cmake --install puts the package, relative to the prefix: Debian's interpreter reads
# PREFIX/lib/python3.X/dist-packages for a /usr/local prefix; others read their posix_prefix
# platlib.
if(NOT DEFINED CODEX_PYTHON_INSTALL_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c
    "import sysconfig as s; print('lib/python%d.%d/dist-packages' % __import__('sys').version_info[:2] if s.get_default_scheme() == 'posix_local' else s.get_path('platlib', 'posix_prefix', vars={'base': '.', 'platbase': '.'})[2:])"
    OUTPUT_VARIABLE codex_python_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(CODEX_PYTHON_INSTALL_DIR "${codex_python_site}" CACHE STRING
      "Where cmake --install puts the codex Python package (relative to the prefix)")
endif()
install(TARGETS codex_python LIBRARY DESTINATION ${CODEX_PYTHON_INSTALL_DIR}/codex COMPONENT python)
install(FILES ${codex_python_dir}/__init__.py ${codex_python_dir}/mujoco.py
        DESTINATION ${CODEX_PYTHON_INSTALL_DIR}/codex COMPONENT python)

if(CODEX_BUILD_TESTS)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE codex_pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT codex_pytest_rc EQUAL 0)
    message(STATUS "codex: Python tests skipped (install python3-pytest)")
    return()
  endif()
  set(codex_python_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
      "CODEX_GRASP_METRICS=$<$<TARGET_EXISTS:codex-grasp-metrics>:$<TARGET_FILE:codex-grasp-metrics>>"
      "CODEX_SYNTHESIZE=$<$<TARGET_EXISTS:codex-synthesize>:$<TARGET_FILE:codex-synthesize>>")
  foreach(part metrics synthesis search environment)
    add_test(NAME python.${part}
      COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider
              ${PROJECT_SOURCE_DIR}/tests/python/test_${part}.py)
    set_tests_properties(python.${part} PROPERTIES LABELS "python" ENVIRONMENT "${codex_python_env}")
  endforeach()
  # cmake --install of the python component into a scratch prefix, then import from there.
  add_test(NAME python.install
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_test
            -DPYTHON=${Python_EXECUTABLE} -DSITE=${CODEX_PYTHON_INSTALL_DIR}
            -P ${PROJECT_SOURCE_DIR}/tests/python/install_check.cmake)
  set_tests_properties(python.install PROPERTIES LABELS "python")
endif()
