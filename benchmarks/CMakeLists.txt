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
