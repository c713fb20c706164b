cmake_minimum_required(VERSION 3.21)

# The version lives in version.hpp alone.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/gofresh/version.hpp" _gofresh_version_hpp)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define GOFRESH_VERSION_${_part} ([0-9]+)" _ "${_gofresh_version_hpp}")
  set(_gofresh_${_part} "${CMAKE_MATCH_1}")
endforeach()

project(gofresh
  VERSION ${_gofresh_MAJOR}.${_gofresh_MINOR}.${_gofresh_PATCH}
  DESCRIPTION "Offline goal-conditioned RL with self-supervised reward shaping (GO-FRESH)"
  LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(GOFRESH_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(GOFRESH_BUILD_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
option(GOFRESH_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(GOFRESH_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
option(GOFRESH_USE_OPENMP "Multi-thread the hot loops with OpenMP" ON)
# gofresh's own programs (tests, examples, benchmarks) are built for the building machine's
# instruction set by default: with SSE2 only, the network code runs about 3x slower. Turn it
# off for binaries that must run on other machines. The exported targets impose no flags.
option(GOFRESH_NATIVE "Compile gofresh's own programs with -march=native" ON)
option(GOFRESH_SANITIZE "Build gofresh's own programs with AddressSanitizer and UBSan" OFF)
option(GOFRESH_FUZZ "Also build the libFuzzer target of the file readers (clang only)" OFF)
set(GOFRESH_WITH_MUJOCO AUTO CACHE STRING "Build gofresh::mujoco: ON, OFF or AUTO")
set_property(CACHE GOFRESH_WITH_MUJOCO PROPERTY STRINGS ON OFF AUTO)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
if(GOFRESH_USE_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()

# --- gofresh::gofresh: the header-only core --------------------------------------------------
add_library(gofresh INTERFACE)
add_library(gofresh::gofresh ALIAS gofresh)
target_include_directories(gofresh INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(gofresh INTERFACE cxx_std_20)
target_link_libraries(gofresh INTERFACE Eigen3::Eigen ZLIB::ZLIB)
if(OpenMP_CXX_FOUND)
  target_link_libraries(gofresh INTERFACE OpenMP::OpenMP_CXX)
endif()

# --- gofresh::mujoco: the MuJoCo environments (optional) ------------------------------------
set(GOFRESH_HAS_MUJOCO OFF)
if(NOT GOFRESH_WITH_MUJOCO STREQUAL "OFF")
  if(GOFRESH_WITH_MUJOCO STREQUAL "ON")
    find_package(mujoco 2.2 CONFIG REQUIRED)
  else()
    find_package(mujoco 2.2 CONFIG QUIET)
  endif()
  if(mujoco_FOUND)
    set(GOFRESH_HAS_MUJOCO ON)
    add_library(gofresh_mujoco INTERFACE)
    add_library(gofresh::mujoco ALIAS gofresh_mujoco)
    set_target_properties(gofresh_mujoco PROPERTIES EXPORT_NAME mujoco)
    target_link_libraries(gofresh_mujoco INTERFACE gofresh mujoco::mujoco)
    target_compile_definitions(gofresh_mujoco INTERFACE GOFRESH_HAS_MUJOCO=1)
  endif()
endif()
# --- gofresh::precompiled: the float pipeline's heaviest templates, compiled once (optional) --
# Linked in place of gofresh::gofresh, it defines GOFRESH_PRECOMPILED, and gofresh.hpp then
# declares those templates extern (include/gofresh/precompiled.hpp lists them). Its one source
# is generated, so the tree keeps no .cpp outside tests, examples and benchmarks.
option(GOFRESH_BUILD_PRECOMPILED
  "Build gofresh::precompiled: the float pipeline's heaviest templates compiled once" ON)
if(GOFRESH_BUILD_PRECOMPILED)
  set(_gofresh_precompiled_source ${CMAKE_CURRENT_BINARY_DIR}/gofresh_precompiled.cpp)
  file(CONFIGURE OUTPUT ${_gofresh_precompiled_source} CONTENT
    "#define GOFRESH_PRECOMPILE_DEFINITIONS\n#include <gofresh/precompiled.hpp>\n")
  add_library(gofresh_precompiled STATIC ${_gofresh_precompiled_source})
  add_library(gofresh::precompiled ALIAS gofresh_precompiled)
  set_target_properties(gofresh_precompiled PROPERTIES EXPORT_NAME precompiled
    POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(gofresh_precompiled PUBLIC gofresh)
  target_compile_definitions(gofresh_precompiled INTERFACE GOFRESH_PRECOMPILED=1)
  # Added as a subdirectory, it is built only for the targets that link it.
  if(NOT PROJECT_IS_TOP_LEVEL AND NOT GOFRESH_INSTALL)
    set_target_properties(gofresh_precompiled PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endif()

message(STATUS "gofresh ${PROJECT_VERSION}: OpenMP=${OpenMP_CXX_FOUND} MuJoCo=${GOFRESH_HAS_MUJOCO} "
  "native=${GOFRESH_NATIVE}")

# --- gofresh_dev: warnings and options for gofresh's own programs only ----------------------
if(GOFRESH_BUILD_TESTS OR GOFRESH_BUILD_EXAMPLES OR GOFRESH_BUILD_BENCHMARKS)
  add_library(gofresh_dev INTERFACE)
  target_link_libraries(gofresh_dev INTERFACE gofresh)
  target_compile_options(gofresh_dev INTERFACE
    -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
    -Wimplicit-fallthrough -Werror
    # GCC 12 reports false positives inside Eigen's AVX-512 kernels.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  if(GOFRESH_NATIVE)
    include(CheckCXXCompilerFlag)
    check_cxx_compiler_flag(-march=native GOFRESH_HAS_MARCH_NATIVE)
    if(GOFRESH_HAS_MARCH_NATIVE)
      target_compile_options(gofresh_dev INTERFACE -march=native)
    else()
      message(WARNING "gofresh: the compiler does not take -march=native; building portably")
    endif()
  endif()
  if(GOFRESH_SANITIZE)
    # With the sanitizers GCC 12 also flags the self-initialised `__Y = __Y` of its own
    # AVX-512 intrinsics headers as uninitialised.
    # Line tables only (-g1): reports keep file and line, and the build takes about 70% of
    # the time of RelWithDebInfo's full -g (-O1 would halve it again, but the training
    # examples then run three times as long).
    target_compile_options(gofresh_dev INTERFACE -fsanitize=address,undefined
      -fno-sanitize-recover=all -fno-omit-frame-pointer -g1
      $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
    target_link_options(gofresh_dev INTERFACE -fsanitize=address,undefined)
  endif()
  # The same library for gofresh's own programs, compiled with their flags. Its users get the
  # extern declarations first thing in every unit (-include), whatever the unit includes.
  if(GOFRESH_BUILD_PRECOMPILED)
    add_library(gofresh_precompiled_dev STATIC ${_gofresh_precompiled_source})
    target_link_libraries(gofresh_precompiled_dev PUBLIC gofresh_dev)
    target_compile_definitions(gofresh_precompiled_dev INTERFACE GOFRESH_PRECOMPILED=1)
    target_compile_options(gofresh_precompiled_dev INTERFACE -include gofresh/precompiled.hpp)
  endif()
endif()

# ctest -j runs several multi-threaded tests on the same cores: spinning OpenMP barriers would
# then starve each other (tens of times slower), so the tests' threads sleep when they wait.
# Each test directory calls this last.
function(gofresh_passive_omp_waits)
  get_property(_tests DIRECTORY PROPERTY TESTS)
  if(_tests)
    set_property(TEST ${_tests} APPEND PROPERTY ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
  endif()
endfunction()

if(GOFRESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GOFRESH_BUILD_EXAMPLES)
  if(GOFRESH_BUILD_TESTS)
    enable_testing()
  endif()
  add_subdirectory(examples)
endif()
if(GOFRESH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()


# --- install and package config -------------------------------------------------------------
if(GOFRESH_INSTALL)
  install(DIRECTORY include/gofresh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS gofresh EXPORT gofreshTargets)
  if(GOFRESH_BUILD_PRECOMPILED)
    install(TARGETS gofresh_precompiled EXPORT gofreshTargets)
  endif()
  set(_cmake_dir ${CMAKE_INSTALL_DATADIR}/cmake/gofresh)
  install(EXPORT gofreshTargets NAMESPACE gofresh:: DESTINATION ${_cmake_dir})
  if(GOFRESH_HAS_MUJOCO)
    install(TARGETS gofresh_mujoco EXPORT gofreshMujocoTargets)
    install(EXPORT gofreshMujocoTargets NAMESPACE gofresh:: DESTINATION ${_cmake_dir})
  endif()
  # The config template is generated here so the source tree needs no cmake/ folder.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gofreshConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 3.4 NO_MODULE)
find_dependency(ZLIB)
if(@OpenMP_CXX_FOUND@)
  find_dependency(OpenMP COMPONENTS CXX)
endif()
include("${CMAKE_CURRENT_LIST_DIR}/gofreshTargets.cmake")
# gofresh::mujoco is there only where gofresh was installed with MuJoCo and MuJoCo is found.
set(gofresh_mujoco_FOUND FALSE)
if(EXISTS "${CMAKE_CURRENT_LIST_DIR}/gofreshMujocoTargets.cmake")
  find_package(mujoco 2.2 CONFIG QUIET)
  if(mujoco_FOUND)
    include("${CMAKE_CURRENT_LIST_DIR}/gofreshMujocoTargets.cmake")
    set(gofresh_mujoco_FOUND TRUE)
  endif()
endif()
check_required_components(gofresh)
]=])
  configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/gofreshConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/gofreshConfig.cmake INSTALL_DESTINATION ${_cmake_dir})
  # Header-only: any architecture may use the package.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gofreshConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gofreshConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/gofreshConfigVersion.cmake DESTINATION ${_cmake_dir})
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gofresh)
endif()
