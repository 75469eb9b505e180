stride_add_test(NAME test_runner_sweep SOURCES sweep_test.cc
                LIBS stride_runner stride_app stride_motion yaml-cpp)

stride_add_test(NAME test_runner_metrics SOURCES metrics_test.cc estimator_metrics_test.cc LIBS stride_runner)

stride_add_test(NAME test_runner_run_folders SOURCES run_folders_test.cc LIBS stride_runner)

stride_add_test(NAME test_runner_batch_file SOURCES batch_file_test.cc LIBS stride_runner)

# stride suite generate: determinism, ranges, every case a valid scenario
stride_add_test(NAME test_runner_suite SOURCES suite_test.cc LIBS stride_runner)

# progress lines of stride run / batch / sweep
stride_add_test(NAME test_runner_progress SOURCES progress_test.cc LIBS stride_runner LABELS "unit;report")
