stride_add_bench(NAME bench_qp SOURCES bench_qp.cc LIBS stride_qp stride_qp_testing)
