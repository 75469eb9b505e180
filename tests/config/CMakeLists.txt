stride_add_test(NAME test_config SOURCES strict_yaml_test.cc strict_field_test.cc LIBS stride_config)
