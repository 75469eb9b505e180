# The shipped terrain scenarios (issue 11, item 8): one CTest test per file, each
# `stride run` of the scenario with the map (exit 0: every criterion held). Labelled
# `terrain` and left out of `ctest --preset release` (and debug-asan), except the fixed
# subset below that passes today; `ctest --preset terrain` runs the terrain-labelled ones, `ctest --preset
# terrain -R step_up` a subset. Results: <build>/test_scratch/terrain/<scenario>/ctest/.
set(STRIDE_TERRAIN_SCENARIOS
    trot_step_up static_walk_step_up trot_step_down static_walk_step_down lateral_walk_step
    trot_slanted_step trot_rubble static_walk_rubble static_walk_stairs_up static_walk_stairs_down)
foreach(scenario IN LISTS STRIDE_TERRAIN_SCENARIOS)
  add_test(NAME terrain_${scenario}
           COMMAND $<TARGET_FILE:stride> run ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.yaml
                   --results ${CMAKE_BINARY_DIR}/test_scratch/terrain --run ctest)
  set_tests_properties(terrain_${scenario} PROPERTIES LABELS terrain TIMEOUT 900
                       WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
endforeach()
# the same on realistic sensors (issue 12; every run is on the EKF, the default estimator):
# the variants that pass (label terrain)
foreach(scenario IN ITEMS static_walk_step_up_realistic trot_step_down_realistic static_walk_step_down_realistic
                          trot_rubble_realistic static_walk_rubble_realistic lateral_walk_step_realistic)
  add_test(NAME terrain_${scenario}
           COMMAND $<TARGET_FILE:stride> run ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.yaml
                   --results ${CMAKE_BINARY_DIR}/test_scratch/terrain --run ctest)
  set_tests_properties(terrain_${scenario} PROPERTIES LABELS terrain TIMEOUT 900
                       WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
endforeach()
# map against blind on the same scene, seed and commands (label terrain)
foreach(scenario IN LISTS STRIDE_TERRAIN_SCENARIOS)
  add_test(NAME terrain_map_beats_blind_${scenario}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/map_beats_blind.sh $<TARGET_FILE:stride>
                   ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.yaml ${CMAKE_BINARY_DIR}/test_scratch/terrain_compare)
  set_tests_properties(terrain_map_beats_blind_${scenario} PROPERTIES LABELS terrain TIMEOUT 1800
                       WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
endforeach()

# the fixed subset of the default run: perceptive traversals that pass (label scenario)
foreach(scenario IN ITEMS static_walk_step_up trot_step_down)
  set_tests_properties(terrain_${scenario} PROPERTIES LABELS scenario)
endforeach()

# the files themselves (no simulation: a second): in the default run
stride_add_test(NAME test_terrain_scenario_files SOURCES terrain_scenario_files_test.cc
                LIBS stride_runner mujoco::mujoco)

# the map's drift (issue 12, item 4): the estimator's height drift (HFE encoders 0.75 deg
# off) with and without the map's drift correction, the same scene, seed and commands;
# passes when the corrected run passes every criterion with a smaller map error under the
# stance feet and foothold height error than the uncorrected one (label terrain)
add_test(NAME terrain_drift_correction_helps
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/drift_correction_helps.sh $<TARGET_FILE:stride>
                 ${PROJECT_SOURCE_DIR}/scenarios/static_walk_step_up_drift.yaml
                 ${PROJECT_SOURCE_DIR}/scenarios/static_walk_step_up_drift_uncorrected.yaml
                 ${CMAKE_BINARY_DIR}/test_scratch/terrain_drift)
set_tests_properties(terrain_drift_correction_helps PROPERTIES LABELS terrain TIMEOUT 1800
                     WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
