cmake_minimum_required(VERSION 3.20)
# codex-demo under `mpirun -np 2`: one policy trained by two ranks (training.json says 2 ranks and
# counts both ranks' episodes), then resumed by two ranks from the two-rank checkpoint; resuming it
# without mpirun is refused with the command that would resume it.
# Inputs: MPIRUN (the launcher and its flags, separated by |), DEMO, WORK_DIR.
string(REPLACE "|" ";" MPIRUN "${MPIRUN}")
file(REMOVE_RECURSE "${WORK_DIR}")
set(common --task spray_plant --fixed-budget --trials 2 --envs 4 --candidates 1 --no-render --out ${WORK_DIR})
execute_process(COMMAND ${MPIRUN} ${DEMO} ${common} --budget 32
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "mpirun codex-demo failed (${rc}):\n${out}\n${err}")
endif()
file(READ "${WORK_DIR}/spray_plant/training.json" record)
string(JSON ranks GET "${record}" ranks)
string(JSON episodes GET "${record}" episodes)
if(NOT ranks EQUAL 2 OR NOT episodes EQUAL 32)
  message(FATAL_ERROR "training.json: ranks ${ranks}, episodes ${episodes} (want 2 and 32):\n${record}")
endif()
if(NOT EXISTS "${WORK_DIR}/spray_plant/report.md" OR NOT EXISTS "${WORK_DIR}/spray_plant/policy.json")
  message(FATAL_ERROR "rank 0 wrote no report or policy")
endif()
# 2 ranks x 4 environments x 4 steps = 32 episodes per update: 64 means one more update.
execute_process(COMMAND ${MPIRUN} ${DEMO} ${common} --budget 64 --resume
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "resumed from .* at 32 episodes")
  message(FATAL_ERROR "the two-rank resume failed or did not resume (${rc}):\n${err}")
endif()
file(READ "${WORK_DIR}/spray_plant/training.json" record)
string(JSON episodes GET "${record}" episodes)
if(NOT episodes EQUAL 64)
  message(FATAL_ERROR "after the resume training.json counts ${episodes} episodes, not 64")
endif()
execute_process(COMMAND ${DEMO} ${common} --budget 96 --resume
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "2 rank\\(s\\); this run has 1 \\(resume with mpirun -np 2")
  message(FATAL_ERROR "one process resumed a two-rank checkpoint, or did not say why not (${rc}):\n${err}")
endif()
message(STATUS "ok: two ranks trained, resumed, and one process was refused")
