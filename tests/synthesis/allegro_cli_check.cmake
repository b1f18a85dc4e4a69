cmake_minimum_required(VERSION 3.20)
# codex-synthesize --hand allegro --object sphere:0.04 --count 5: five candidates, each with 16
# joints, 4 contacts and l_bar >= 0.3 (that the contacts lie on the sphere is the synthesiser
# test's independent check).
execute_process(COMMAND ${PROGRAM} --hand allegro --object sphere:0.04 --count 5 --seed 1 --threads 2
                        --avoid-finger-collisions
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit code ${rc}:\n${err}")
endif()
string(JSON hand GET "${out}" hand)
string(JSON n LENGTH "${out}" candidates)
if(NOT hand STREQUAL "allegro" OR NOT n EQUAL 5)
  message(FATAL_ERROR "hand '${hand}', ${n} candidates:\n${out}")
endif()
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON joints LENGTH "${out}" candidates ${i} q_motor_order)
  string(JSON l_bar GET "${out}" candidates ${i} l_bar)
  string(JSON contacts LENGTH "${out}" candidates ${i} contacts)
  if(NOT joints EQUAL 16 OR NOT contacts EQUAL 4 OR l_bar LESS 0.3)
    message(FATAL_ERROR "candidate ${i}: ${joints} joints, ${contacts} contacts, l_bar ${l_bar}")
  endif()
endforeach()
message(STATUS "ok: ${n} Allegro candidates")
