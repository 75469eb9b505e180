# libFuzzer targets (STRIDE_FUZZ=ON, the fuzz preset; tools/fuzz.sh builds and runs them).
# Seed corpora in corpus/<target>/: shipped configs, scenarios and protocol lines, plus
# every input that once crashed a target (each also has a GoogleTest regression test).
if(NOT STRIDE_FUZZ)
  return()
endif()

add_custom_target(stride_fuzz)
function(stride_add_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(stride_fuzz ${name})
endfunction()

stride_add_fuzzer(scenario_fuzzer stride_scenario)
stride_add_fuzzer(controller_config_fuzzer stride_app)
stride_add_fuzzer(command_protocol_fuzzer stride_command)
stride_add_fuzzer(shm_segment_fuzzer stride_hal)
