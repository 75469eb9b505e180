# bench_app: the locomotion pipeline closed loop (lock-step scenarios through the real
# executables): whole tick, WBC and planner cycle timing per gait, sim s per wall s.
add_executable(bench_app bench_app.cc)
target_link_libraries(bench_app PRIVATE stride_runner yaml-cpp)
target_include_directories(bench_app PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_app PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             STRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")

# bench_realtime: tick period jitter of stride-controller in real-time mode (a stand
# against stride-sim), with and without --rt-priority / --cpu / --lock-memory
add_executable(bench_realtime bench_realtime.cc)
target_link_libraries(bench_realtime PRIVATE stride_runner)
target_include_directories(bench_realtime PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_realtime PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  STRIDE_BINARY_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(bench_realtime stride-sim stride-controller stride-ethercat-emulator)
