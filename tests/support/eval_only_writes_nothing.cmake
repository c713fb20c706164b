# A refused --eval-only writes nothing: trains PROGRAM (tiny preset, seed 0) into WORK, then
# asks for an evaluation of seed 3 there, which has no trained policy, and expects it to fail
# with every file of WORK as it was (names and contents).
#   cmake -DPROGRAM=umaze -DWORK=dir -P eval_only_writes_nothing.cmake
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${PROGRAM} --preset tiny --seed 0 --out ${WORK}
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "training failed (${rc}):\n${err}")
endif()
function(snapshot var)
  file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE ${WORK} ${WORK}/*)
  list(SORT files)
  set(s "")
  foreach(f IN LISTS files)
    file(SHA256 ${WORK}/${f} h)
    string(APPEND s "${f} ${h}\n")
  endforeach()
  set(${var} "${s}" PARENT_SCOPE)
endfunction()
snapshot(before)
execute_process(COMMAND ${PROGRAM} --preset tiny --seed 3 --out ${WORK} --eval-only
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "the evaluation of an untrained seed succeeded:\n${err}")
endif()
if(NOT err MATCHES "rnet.bin: made from other inputs \\(they differ in [^)]*seed")
  message(FATAL_ERROR "the refusal does not name the seed:\n${err}")
endif()
snapshot(after)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "the refused evaluation changed files:\nbefore:\n${before}\nafter:\n${after}")
endif()
message(STATUS "refused, and nothing was written")
