// HAL round trip over the shared-memory transport: the server publishes a state,
// a controller thread answers with a command, the server receives it. Reports the
// median and p99 round trip (goal: median under 20 us).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <thread>
#include <vector>

#include "hal/shm_transport.h"

namespace {

using namespace stride::hal;

void BM_HalRoundTrip(benchmark::State& st) {
  const std::string name = "/stride-bench-" + std::to_string(getpid());
  auto server = ShmServer::Create(name, SyncMode::kLockstep);
  std::thread controller([&] {
    auto client = ShmClient::Open(name, 2.0);
    RobotState s;
    JointCommand c;
    while (client->WaitForState(2000000000, s) == WaitResult::kReady) {
      c.sequence = s.sequence;
      c.state_sequence = s.sequence;
      client->SendCommand(c);
    }
  });
  std::vector<double> samples;
  samples.reserve(1 << 20);
  RobotState s;
  JointCommand c;
  std::uint64_t k = 0;
  for (auto _ : st) {
    s.sequence = ++k;
    const std::int64_t t0 = MonotonicNowNs();
    server->PublishState(s);
    if (server->WaitForCommand(1000000000, c) != WaitResult::kReady || c.state_sequence != k) {
      st.SkipWithError("no answer");
      break;
    }
    samples.push_back((MonotonicNowNs() - t0) * 1e-3);
  }
  server->SignalShutdown();
  controller.join();
  std::sort(samples.begin(), samples.end());
  if (!samples.empty()) {
    st.counters["median_us"] = samples[samples.size() / 2];
    st.counters["p99_us"] = samples[samples.size() * 99 / 100];
    st.counters["max_us"] = samples.back();
  }
}
BENCHMARK(BM_HalRoundTrip)->Iterations(20000)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_SeqlockStateWriteRead(benchmark::State& st) {
  SeqLocked<RobotState> buffer;
  RobotState in, out;
  std::uint64_t writer_sequence = 0;
  for (auto _ : st) {
    in.sequence++;
    buffer.Write(in, writer_sequence);
    benchmark::DoNotOptimize(buffer.Read(out));
  }
}
BENCHMARK(BM_SeqlockStateWriteRead);

}  // namespace

BENCHMARK_MAIN();
