# Example programs; each also runs as a small ctest smoke test.
function(gofresh_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gofresh_dev)
endfunction()

gofresh_add_example(quickstart quickstart.cpp)

if(GOFRESH_BUILD_TESTS)
  add_test(NAME example_quickstart COMMAND quickstart)
endif()
