cmake_minimum_required(VERSION 3.20)
# Copies the run folder SOURCE_RUN (goal.json, candidates.json, policy.json) to WORK_DIR, edits one
# value of one file with string(JSON ... SET), optionally writes an edited copy of TASK as
# WORK_DIR/task.json, and runs codex-run-policy on them through run_cli_test.cmake's checks.
#   FILE      the run file to edit (candidates.json, goal.json, policy.json), or empty for none
#   JSON_PATH the member path inside it, elements separated by '/' (candidates/1/q_motor_order)
#   VALUE     the JSON text to put there
#   TASK      the task file; TASK_PATH/TASK_VALUE edit a copy of it the same way
#   ARGS      codex-run-policy's arguments; @RUN@ and @TASK@ stand for the folder and the task file
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
foreach(f goal.json candidates.json policy.json)
  file(COPY "${SOURCE_RUN}/${f}" DESTINATION "${WORK_DIR}")
endforeach()
function(edit_json path member_path value out)
  file(READ "${path}" text)
  string(REPLACE "/" ";" elements "${member_path}")
  string(JSON text SET "${text}" ${elements} "${value}")
  file(WRITE "${out}" "${text}")
endfunction()
if(FILE)
  edit_json("${WORK_DIR}/${FILE}" "${JSON_PATH}" "${VALUE}" "${WORK_DIR}/${FILE}")
endif()
set(task_file "${TASK}")
if(DEFINED TASK_PATH)
  set(task_file "${WORK_DIR}/task.json")
  edit_json("${TASK}" "${TASK_PATH}" "${TASK_VALUE}" "${task_file}")
endif()
string(REPLACE "@RUN@" "${WORK_DIR}" ARGS "${ARGS}")
string(REPLACE "@TASK@" "${task_file}" ARGS "${ARGS}")
set(INPUT "")
include("${CMAKE_CURRENT_LIST_DIR}/../../examples/grasp_metrics/run_cli_test.cmake")
