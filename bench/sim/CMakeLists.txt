stride_add_bench(NAME bench_sim SOURCES bench_sim.cc LIBS stride_sim_core stride_runner yaml-cpp)
add_dependencies(bench_sim stride stride-sim stride-controller)
