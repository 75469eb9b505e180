stride_add_test(NAME test_integration SOURCES scenario_test.cc LIBS stride_runner yaml-cpp
                LABELS scenario TIMEOUT 900)
# the scenario tests run the real executables
add_dependencies(test_integration stride stride-sim stride-controller)
