find_package(benchmark REQUIRED)

function(gofresh_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gofresh_dev benchmark::benchmark)
endfunction()

gofresh_add_benchmark(nn_bench)
gofresh_add_benchmark(data_bench)
gofresh_add_benchmark(rnet_bench)
gofresh_add_benchmark(graph_nodes_bench)
gofresh_add_benchmark(graph_nearest_bench)
gofresh_add_benchmark(graph_edges_bench)
gofresh_add_benchmark(graph_paths_bench)
gofresh_add_benchmark(planner_bench)
gofresh_add_benchmark(relabel_bench)
gofresh_add_benchmark(sac_bench)
gofresh_add_benchmark(gemm_bench)
# gemm_bench also times OpenBLAS's sgemm where a threaded OpenBLAS is installed (Debian's
# libopenblas0-openmp or -pthread, cblas.h from any libopenblas-*-dev): it is called from
# gofresh's own threads, which a serial OpenBLAS built without locking does not survive (it
# returns wrong products), and runs one thread of its own per call.
set(_arch_lib /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
set(_arch_inc /usr/include/${CMAKE_LIBRARY_ARCHITECTURE})
find_library(GOFRESH_OPENBLAS_THREADED NAMES libopenblas.so.0 openblas
  PATHS ${_arch_lib}/openblas-pthread ${_arch_lib}/openblas-openmp NO_DEFAULT_PATH)
find_path(GOFRESH_CBLAS_INCLUDE cblas.h PATHS ${_arch_inc}/openblas-pthread
  ${_arch_inc}/openblas-openmp ${_arch_inc}/openblas-serial NO_DEFAULT_PATH)
if(GOFRESH_OPENBLAS_THREADED AND GOFRESH_CBLAS_INCLUDE)
  target_compile_definitions(gemm_bench PRIVATE GOFRESH_BENCH_HAS_CBLAS)
  target_include_directories(gemm_bench SYSTEM PRIVATE ${GOFRESH_CBLAS_INCLUDE})
  target_link_libraries(gemm_bench PRIVATE ${GOFRESH_OPENBLAS_THREADED})
  message(STATUS "gofresh: gemm_bench times ${GOFRESH_OPENBLAS_THREADED} too")
endif()
if(GOFRESH_HAS_MUJOCO)
  gofresh_add_benchmark(mujoco_envs_bench)
  target_link_libraries(mujoco_envs_bench PRIVATE gofresh_mujoco)
endif()
