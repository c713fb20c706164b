# A results.json written by an earlier version, which lacks the settings added since, is the
# same run's and may be replaced; one with a setting of another value is not; and compare
# puts it in one row with the results of this version. Runs PROGRAM (the U-maze, tiny preset),
# removes graph.paths and graph.cached_targets from its results' config (as a version before
# them wrote it), and runs again; then changes a setting and expects the refusal; then compares
# the file with another seed's.
#   cmake -DPROGRAM=umaze -DWORK=dir -P older_results.cmake
file(REMOVE_RECURSE ${WORK})
set(results ${WORK}/gofresh/results.json)
function(run what expect_ok)
  execute_process(COMMAND ${PROGRAM} --preset tiny --seed 3 --out ${WORK} ${ARGN}
    RESULT_VARIABLE rc ERROR_VARIABLE e)
  if(expect_ok AND NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${e}")
  endif()
  if(NOT expect_ok AND rc EQUAL 0)
    message(FATAL_ERROR "${what} was not refused")
  endif()
  set(err "${e}" PARENT_SCOPE)
endfunction()
run("the first run" TRUE)
file(READ ${results} r)
string(JSON r REMOVE "${r}" config graph paths)
string(JSON r REMOVE "${r}" config graph cached_targets)
string(JSON r SET "${r}" config policy trainer epochs "1")
file(WRITE ${results} "${r}")
run("the run over an earlier version's results" FALSE)
if(NOT err MATCHES "other settings \\(config.policy.trainer.epochs\\)")
  message(FATAL_ERROR "the refusal does not name the one setting that differs:\n${err}")
endif()
string(JSON r SET "${r}" config policy trainer epochs "2")
file(WRITE ${results} "${r}")
run("the run over an earlier version's results of the same settings" TRUE)
execute_process(COMMAND ${PROGRAM} --preset tiny --seed 4 --out ${WORK}/other RESULT_VARIABLE rc
  OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run of seed 4 failed (${rc})")
endif()
file(READ ${results} r)
string(JSON r REMOVE "${r}" config graph paths)
string(JSON r REMOVE "${r}" config graph cached_targets)
file(WRITE ${results} "${r}")
execute_process(COMMAND ${PROGRAM} compare ${results} ${WORK}/other/gofresh/results.json
  RESULT_VARIABLE rc OUTPUT_VARIABLE table ERROR_VARIABLE e)
if(NOT rc EQUAL 0 OR NOT table MATCHES "\\| gofresh \\[planner=none\\] \\| 2 \\|")
  message(FATAL_ERROR "compare did not put both seeds in one row (${rc}):\n${table}${e}")
endif()
message(STATUS "an earlier version's results of the same settings were replaced and compared")
