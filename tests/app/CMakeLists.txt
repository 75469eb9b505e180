stride_add_test(NAME test_app SOURCES safety_layer_test.cc controller_config_test.cc control_loop_test.cc
                controller_runtime_test.cc locomotion_planner_test.cc map_service_test.cc
                map_terrain_query_test.cc realtime_test.cc tick_pacer_test.cc perception_pipeline_test.cc
                control_loop_estimator_test.cc
                LIBS stride_app stride_test_common pthread)
