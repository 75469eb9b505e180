# stride_ethercat_emulator: emulated EtherCAT slave controllers (drives, IMU) and a
# bus of them, for tests, benchmarks and stride-sim (sim/ethercat_bridge.h). Not part of
# the deployed controller.
add_library(stride_ethercat_emulator emulated_esc.cc emulated_devices.cc emulated_bus.cc)
target_include_directories(stride_ethercat_emulator PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_ethercat_emulator PUBLIC stride_ethercat)

add_executable(stride-ethercat-emulator emulator_main.cc)
target_link_libraries(stride-ethercat-emulator PRIVATE stride_ethercat_emulator CLI11::CLI11)
