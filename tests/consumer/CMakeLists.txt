# A tiny downstream project: uses gofresh either installed or as a subdirectory.
cmake_minimum_required(VERSION 3.21)
project(gofresh_consumer LANGUAGES CXX)

if(CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory(${GOFRESH_SOURCE_DIR} gofresh)
else()
  find_package(gofresh 0.1 CONFIG REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gofresh::gofresh)

# Examples built from the installed package alone (CONSUMER_EXAMPLES: their sources).
foreach(example IN LISTS CONSUMER_EXAMPLES)
  get_filename_component(name ${example} NAME_WE)
  add_executable(${name} ${example})
  target_link_libraries(${name} PRIVATE gofresh::gofresh)
endforeach()

# The whole-pipeline example once more against the precompiled library, where gofresh has it.
if(TARGET gofresh::precompiled)
  foreach(example IN LISTS CONSUMER_EXAMPLES)
    get_filename_component(name ${example} NAME_WE)
    if(name STREQUAL "gofresh_minimal")
      add_executable(gofresh_minimal_precompiled ${example})
      target_link_libraries(gofresh_minimal_precompiled PRIVATE gofresh::precompiled)
    endif()
  endforeach()
endif()
