find_package(benchmark REQUIRED)

function(gofresh_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE gofresh_dev benchmark::benchmark)
endfunction()

gofresh_add_benchmark(nn_bench)
gofresh_add_benchmark(data_bench)
gofresh_add_benchmark(rnet_bench)
