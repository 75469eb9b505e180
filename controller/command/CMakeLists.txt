# stride_command: the operator's commands. The timeline (command_timeline.h), the text
# protocol and the Unix-socket server of the live command interface, and the types
# the server and the 400 Hz tick hand each other. Below the app: no controller wiring.
add_library(stride_command command_timeline.cc command_protocol.cc command_server.cc)
target_include_directories(stride_command PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_command PUBLIC stride_config stride_common stride_gait Threads::Threads)

# the client of the command socket (stride cmd, tests): plain POSIX, no controller code
add_library(stride_command_client command_client.cc)
target_include_directories(stride_command_client PUBLIC ${PROJECT_SOURCE_DIR}/controller)
