stride_add_test(NAME test_foothold
                SOURCES virtual_plane_test.cc lip_foothold_test.cc terrain_correction_test.cc
                        foothold_generator_test.cc foothold_config_test.cc terrain_placement_test.cc
                LIBS stride_foothold stride_test_common)
