# An RNet file swapped in from another run is not used: runs PROGRAM (tiny preset, RNet stage)
# with seeds 1 and 2 in two directories, copies seed 2's rnet.bin over seed 1's, and expects
# the next seed-1 run to say it makes the RNet again.
#   cmake -DPROGRAM=umaze -DWORK=dir -P swapped_artifact.cmake
foreach(seed 1 2)
  execute_process(COMMAND ${PROGRAM} --preset tiny --seed ${seed} --stop-after rnet
    --out ${WORK}/s${seed} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "seed ${seed} failed (${rc}):\n${err}")
  endif()
endforeach()
file(COPY_FILE ${WORK}/s2/rnet.bin ${WORK}/s1/rnet.bin)
execute_process(COMMAND ${PROGRAM} --preset tiny --seed 1 --stop-after rnet --out ${WORK}/s1
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err MATCHES "rnet.bin was made from other inputs; making it again")
  message(FATAL_ERROR "the swapped RNet was not refused (exit ${rc}):\n${err}")
endif()
message(STATUS "refused as expected")
