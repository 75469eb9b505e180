stride_add_test(NAME test_config SOURCES strict_yaml_test.cc LIBS stride_config)
