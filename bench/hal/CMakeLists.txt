stride_add_bench(NAME bench_hal SOURCES bench_hal.cc LIBS stride_hal)
