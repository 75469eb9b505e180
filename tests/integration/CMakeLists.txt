stride_add_test(NAME test_integration SOURCES scenario_test.cc LIBS stride_runner
                LABELS scenario TIMEOUT 900)
# the scenario tests run the real executables
add_dependencies(test_integration stride stride-sim stride-controller)

stride_add_test(NAME test_perception_scenarios SOURCES perception_scenario_test.cc
                LIBS stride_runner LABELS scenario TIMEOUT 900)
add_dependencies(test_perception_scenarios stride stride-sim stride-controller)

add_test(NAME deploy_install COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/deploy_test.sh
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_install PROPERTIES LABELS unit TIMEOUT 120)

# tools/package.sh: the .deb's contents, its unit and the installed binary's --check-config
add_test(NAME package_deb COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/package_test.sh
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(package_deb PROPERTIES LABELS package TIMEOUT 120)

stride_add_test(NAME test_locomotion_scenarios SOURCES locomotion_scenario_test.cc
                LIBS stride_runner LABELS scenario TIMEOUT 1200)
add_dependencies(test_locomotion_scenarios stride stride-sim stride-controller)

stride_add_test(NAME test_batch_sweep SOURCES batch_sweep_test.cc LIBS stride_runner
                LABELS scenario TIMEOUT 600)
add_dependencies(test_batch_sweep stride stride-sim stride-controller)

stride_add_test(NAME test_command_interface_scenario SOURCES command_interface_test.cc
                LIBS stride_runner stride_command_client LABELS scenario TIMEOUT 180)
add_dependencies(test_command_interface_scenario stride stride-sim stride-controller)

stride_add_test(NAME test_stall_scenario SOURCES stall_test.cc
                LIBS stride_runner stride_command_client LABELS scenario TIMEOUT 180)
add_dependencies(test_stall_scenario stride stride-sim stride-controller)

# names, run folders, signals and injected faults of the stride CLI (about 30 s)
stride_add_test(NAME test_runner_safety SOURCES runner_safety_test.cc LIBS stride_runner
                LABELS scenario TIMEOUT 300)
add_dependencies(test_runner_safety stride stride-sim stride-controller)

# load-time validation through the real executables (no simulation runs: seconds)
stride_add_test(NAME test_config_validation SOURCES config_validation_test.cc LIBS stride_runner yaml-cpp
                LABELS integration TIMEOUT 120)
add_dependencies(test_config_validation stride stride-sim stride-controller)

# stride run --blind and stride batch --with-blind (short stands, about 15 s)
stride_add_test(NAME test_runner_blind SOURCES runner_blind_test.cc LIBS stride_runner
                LABELS scenario TIMEOUT 300)
add_dependencies(test_runner_blind stride stride-sim stride-controller)

# stride-controller's real-time options: a real-time stand against stride-sim with
# --rt-priority / --cpu / --lock-memory (status and summary timing, the threads' scheduling
# in /proc) and the option errors (about 10 s; the scheduling part needs root)
stride_add_test(NAME test_realtime_mode SOURCES realtime_mode_test.cc LIBS stride_runner stride_command_client
                LABELS scenario TIMEOUT 180)
add_dependencies(test_realtime_mode stride-sim stride-controller)
# stride run --hal ethercat over a veth pair in a private network namespace: a stand, a
# trot on both transports, two identical lock-step runs, depth over the side channel
# (about 1-2 min; root, skipped with the reason otherwise)
stride_add_test(NAME test_ethercat_scenarios SOURCES ethercat_scenario_test.cc LIBS stride_runner
                LABELS "scenario;root" TIMEOUT 600)
add_dependencies(test_ethercat_scenarios stride stride-sim stride-controller)

# the robustness suite (scenarios/robustness/, about 14 runs of 25 s): label robustness, out
# of the default run (`ctest --preset release -L robustness`); its fixed subset (two cases
# and a determinism check, about 1 min) is in the default run
stride_add_test(NAME test_robustness_scenarios SOURCES robustness_scenario_test.cc LIBS stride_runner
                LABELS robustness TIMEOUT 1800)
add_dependencies(test_robustness_scenarios stride stride-sim stride-controller)
set_tests_properties(test_robustness_scenarios PROPERTIES ENVIRONMENT "GTEST_FILTER=Robustness/All.*")
add_test(NAME test_robustness_subset COMMAND test_robustness_scenarios --gtest_brief=1
         "--gtest_filter=Robustness/Subset.*:Determinism.*")
set_tests_properties(test_robustness_subset PROPERTIES LABELS scenario TIMEOUT 600 WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
