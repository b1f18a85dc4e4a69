cmake_minimum_required(VERSION 3.20)
# --resume after the task file changed: the run says it is not resuming, naming the fingerprints,
# and recomputes (it reuses neither the goal, the candidates nor the checkpoint).
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/out")
file(COPY "${SMOKE_RUN}" DESTINATION "${WORK_DIR}/out")
file(READ "${TASK}" text)
string(JSON text SET "${text}" start yaw_deg 3)
file(WRITE "${WORK_DIR}/spray_plant.json" "${text}")
execute_process(COMMAND ${DEMO} --task ${WORK_DIR}/spray_plant.json --resume --budget 32 --trials 2
                        --envs 4 --candidates 2 --no-render --out ${WORK_DIR}/out
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "codex-demo failed (${rc}):\n${err}")
endif()
if(NOT err MATCHES "not resuming: .*the task file changed" OR err MATCHES "reused" OR
   err MATCHES "resumed from")
  message(FATAL_ERROR "an edited task was resumed, or not said:\n${err}")
endif()
message(STATUS "ok: recomputed after the edit")
