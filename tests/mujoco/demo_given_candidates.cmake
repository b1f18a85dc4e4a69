cmake_minimum_required(VERSION 3.20)
# codex-synthesize's output given to codex-demo (--candidates FILE): the two programs share one
# candidate schema. SYNTHESIZE and DEMO are the programs, WORK_DIR a scratch folder.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
execute_process(COMMAND ${SYNTHESIZE} --object box:0.03,0.04,0.06 --p-act 0.03,0,0.02 --d-act -1,0,0
                        --count 2 --seed 5 --threads 2 --out ${WORK_DIR}/candidates.json
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "codex-synthesize failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${DEMO} --task spray_plant --candidates ${WORK_DIR}/candidates.json
                        --budget 32 --trials 2 --envs 4 --no-render --out ${WORK_DIR}/out
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "grasp candidates: [12] from .*candidates.json")
  message(FATAL_ERROR "codex-demo --candidates FILE failed (${rc}):\n${err}")
endif()
file(READ "${WORK_DIR}/out/spray_plant/candidates.json" saved)
string(JSON n LENGTH "${saved}" candidates)
string(JSON source GET "${saved}" source)
message(STATUS "ok: ${n} candidates taken from ${source}")
