stride_add_test(NAME test_app SOURCES safety_layer_test.cc controller_config_test.cc control_loop_test.cc
                gait_scheduler_test.cc triple_buffer_test.cc
                LIBS stride_app stride_test_common pthread)
stride_add_test(NAME test_command_interface SOURCES command_protocol_test.cc command_server_test.cc
                LIBS stride_app stride_command_client pthread)
