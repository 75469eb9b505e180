// stride-ethercat-emulator: serves stride's emulated bus (12 drives + IMU, the
// identities of config/ethercat/anymal_bus.yaml) on a network interface, so that
// stride-controller --hal ethercat can be tried without a robot, e.g. on one end of a
// veth pair. The plant does not move (no physics; with physics behind the slaves:
// `stride run SCENARIO --hal ethercat`, stride-sim serving the bus). Needs CAP_NET_RAW.
// Stops on SIGINT / SIGTERM and prints its counters.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "hal/ethercat/emulator/emulated_bus.h"
#include "hal/ethercat/raw_socket_link.h"
#include "hal/shm_transport.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnStop(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stride-ethercat-emulator: emulated EtherCAT drives and IMU on a network interface"};
  std::string interface_name;
  double q0 = 0.0;
  app.add_option("--interface", interface_name, "network interface to serve the bus on")->required();
  app.add_option("--joint-position", q0, "rad, the position every drive reports")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  struct sigaction action {};
  action.sa_handler = OnStop;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  try {
    using namespace stride::hal::ethercat;
    auto bus = emulator::EmulatedBus::MakeStrideRobot();
    for (int j = 0; j < bus->drives(); ++j) bus->drive(j).set_plant(q0, 0.0);
    stride::hal::ImuReading imu;
    imu.accel_imu = {0.0, 0.0, 9.81};
    bus->imu().set_reading(imu);
    RawSocketLink link(interface_name);
    std::fprintf(stderr, "stride-ethercat-emulator: %d slaves on %s\n", bus->size(), interface_name.c_str());
    while (g_stop == 0) {
      if (!emulator::ServeOnce(*bus, link, stride::hal::MonotonicNowNs() + 10000000)) bus->Tick();
    }
    std::uint64_t trips = 0;
    for (int n = 0; n < bus->size(); ++n) trips += bus->esc(n).counters().watchdog_trips;
    std::printf("frames %llu watchdog_trips %llu\n", static_cast<unsigned long long>(bus->counters().frames),
                static_cast<unsigned long long>(trips));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stride-ethercat-emulator: %s\n", e.what());
    return 1;
  }
}
