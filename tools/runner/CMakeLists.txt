add_library(stride_runner scenario_runner.cc run_folders.cc interrupt.cc metrics.cc batch.cc sweep.cc batch_commands.cc
            preflight.cc batch_file.cc suite.cc)
target_include_directories(stride_runner PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_runner PUBLIC stride_app stride_scenario stride_terrain_scenes stride_hal stride_common stride_model stride_config yaml-cpp CLI11::CLI11)

add_executable(stride stride_main.cc)
target_link_libraries(stride PRIVATE stride_runner stride_command_client CLI11::CLI11)
target_compile_definitions(stride PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
