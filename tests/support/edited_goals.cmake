# A goal file edited in place is a new evaluation: runs PROGRAM (the U-maze, tiny preset) on a
# goal file of room 1, rewrites the file with goals of room 4 under the same name and with the
# same number of rows, runs again, and expects the results to be of room 4.
#   cmake -DPROGRAM=umaze -DWORK=dir -P edited_goals.cmake
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(goals ${WORK}/goals.csv)
set(results ${WORK}/out/gofresh/results.json)
# Writes `rows` into the goal file, runs, and leaves the results in `var` and stderr in `err`.
function(run_on rows what var)
  file(WRITE ${goals} "x,y\n${rows}")
  execute_process(COMMAND ${PROGRAM} --preset tiny --seed 3 --out ${WORK}/out
    --eval-goals ${goals} RESULT_VARIABLE rc ERROR_VARIABLE e)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${e}")
  endif()
  file(READ ${results} r)
  set(${var} "${r}" PARENT_SCOPE)
  set(err "${e}" PARENT_SCOPE)
endfunction()
run_on("2,0\n3,0\n" "the first run" first)
string(JSON room GET "${first}" eval rooms 1 episodes)
run_on("20,-4\n21,-4\n" "the run after the edit" second)
string(JSON rooms GET "${second}" eval rooms)
string(JSON first_room MEMBER "${rooms}" 0)
string(JSON count LENGTH "${rooms}")
if(NOT first_room STREQUAL "4" OR NOT count EQUAL 1)
  message(FATAL_ERROR "after the edit the results are of rooms ${rooms}, not of room 4 alone")
endif()
if(NOT err MATCHES "evaluation settings \\(eval[.][*], the goals\\) changed")
  message(FATAL_ERROR "the run after the edit did not say that the evaluation changed:\n${err}")
endif()
message(STATUS "the edited goals were evaluated (room 4)")
