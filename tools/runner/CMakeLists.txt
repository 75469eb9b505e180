add_library(stride_runner scenario_runner.cc run_folders.cc interrupt.cc metrics.cc estimator_metrics.cc map_drift_metrics.cc batch.cc sweep.cc batch_commands.cc
            preflight.cc private_network.cc batch_file.cc suite.cc progress.cc report.cc slurm.cc)
target_include_directories(stride_runner PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_runner PUBLIC stride_sim_model stride_app stride_ethercat stride_scenario stride_terrain_scenes stride_hal stride_common stride_model stride_config yaml-cpp CLI11::CLI11)

add_executable(stride stride_main.cc)
target_link_libraries(stride PRIVATE stride_runner stride_command_client CLI11::CLI11)
target_compile_definitions(stride PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# stride report: Debian's interpreter (the one with python3-matplotlib), not whatever
# python3 comes first on PATH; the script is run from the source tree
if(EXISTS /usr/bin/python3)
  set(STRIDE_PYTHON_DEFAULT /usr/bin/python3)
else()
  find_program(STRIDE_PYTHON_DEFAULT python3)
endif()
set(STRIDE_PYTHON "${STRIDE_PYTHON_DEFAULT}" CACHE FILEPATH "python3 with matplotlib and numpy, for stride report")
set(STRIDE_REPORT_SCRIPT "${PROJECT_SOURCE_DIR}/tools/report/stride_report.py" CACHE FILEPATH
    "tools/report/stride_report.py, for stride report")
set_source_files_properties(report.cc PROPERTIES COMPILE_DEFINITIONS
                            "STRIDE_PYTHON=\"${STRIDE_PYTHON}\";STRIDE_REPORT_SCRIPT=\"${STRIDE_REPORT_SCRIPT}\"")
