stride_add_test(NAME test_command_interface SOURCES command_protocol_test.cc command_server_test.cc
                command_timeline_test.cc
                LIBS stride_command stride_command_client pthread)
