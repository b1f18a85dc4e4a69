cmake_minimum_required(VERSION 3.20)
# --resume with another --synthesis-solver than the run's candidates were made with: the run says
# it is not resuming, naming the solver, and (with --overwrite, since the folder holds a trained
# policy) synthesises with the one asked for (candidates.json says which); resumed again with that
# solver, it reuses them.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/out")
file(COPY "${SMOKE_RUN}" DESTINATION "${WORK_DIR}/out")
set(args --task spray_plant --resume --budget 16 --trials 2 --envs 4 --candidates 2 --no-render
         --synthesis-solver codex --out ${WORK_DIR}/out)
execute_process(COMMAND ${DEMO} ${args} --overwrite
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "codex-demo failed (${rc}):\n${err}")
endif()
if(NOT err MATCHES "not resuming: .*synthesis_solver.*is nlopt.*another solver than --synthesis-solver codex"
   OR err MATCHES "reused")
  message(FATAL_ERROR "candidates of the other solver were resumed, or it was not said:\n${err}")
endif()
file(READ "${WORK_DIR}/out/spray_plant/candidates.json" candidates)
string(JSON solver GET "${candidates}" synthesis_solver)
string(JSON seconds GET "${candidates}" synthesis_seconds)
if(NOT solver STREQUAL "codex" OR NOT seconds GREATER 0)
  message(FATAL_ERROR "candidates.json says synthesis_solver '${solver}', synthesis_seconds '${seconds}'")
endif()
execute_process(COMMAND ${DEMO} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "grasp candidates: 2 reused")
  message(FATAL_ERROR "the codex solver's own candidates were not reused (${rc}):\n${err}")
endif()
message(STATUS "ok: recomputed with the solver asked for, then reused")
