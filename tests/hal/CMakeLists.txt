stride_add_test(NAME test_hal SOURCES shm_transport_test.cc robot_types_test.cc LIBS stride_hal)
stride_add_test(NAME test_ethercat
                SOURCES ethercat/frame_codec_test.cc ethercat/emulated_esc_test.cc ethercat/master_test.cc
                        ethercat/ethercat_robot_test.cc ethercat/drive_profile_test.cc
                LIBS stride_ethercat_emulator stride_test_common)
# over a veth pair in a private network namespace: runs as root (skips otherwise)
stride_add_test(NAME test_ethercat_veth SOURCES ethercat/raw_socket_link_veth_test.cc LIBS stride_ethercat_emulator
                LABELS "unit;root")
add_dependencies(test_ethercat_veth stride-controller stride-ethercat-emulator)
