stride_add_test(NAME test_integration SOURCES scenario_test.cc LIBS stride_runner yaml-cpp
                LABELS scenario TIMEOUT 900)
# the scenario tests run the real executables
add_dependencies(test_integration stride stride-sim stride-controller)

stride_add_test(NAME test_perception_scenarios SOURCES perception_scenario_test.cc
                LIBS stride_runner yaml-cpp LABELS scenario TIMEOUT 900)
add_dependencies(test_perception_scenarios stride stride-sim stride-controller)
