// momenta-can-timing — ./momenta timing: the controller loop's wake-up latency, compute time
// and deadline misses on this machine (a benchmark, not a gating test; tools/can/README.md).
//
//   momenta-can-timing [--rate HZ] [--seconds S]      (no --rate: 1000 Hz, then 4000 Hz)
//
// Two threads over the in-process loopback bus (drivers/loopback): the controller
// (ControllerNode<panda> in LoopRunner on CLOCK_MONOTONIC absolute deadlines) pinned to core
// 0, the SIL drives (plant + sensors, one period per command set) pinned to core 1, both
// asking for SCHED_FIFO (the result line says what was granted). Prints per rate: latency
// (woke − deadline) and compute (run_cycle) p50/p99/p99.9/max, overruns, skipped deadlines,
// samples the controller used and the node's fault word.
#include "options.h"

#include <momenta/platform/controller/controller_node.h>
#include <momenta/sim/drives/sil_drives_node.h>
#include <momenta/drivers/loopback_can_bus.h>
#include <momenta/platform/linux/linux_clock.h>
#include <momenta/platform/linux/threads.h>
#include <momenta/hal/loop_runner.h>
#include <momenta/robots/panda.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

using Robot = momenta::robots::panda;
using Node = momenta::controller::ControllerNode<Robot, double>;
using Drives = momenta::controller::SilDrivesNode<Robot>;
using Bus = momenta::drivers::LoopbackCanBus<2, 1024>;
using Runner = momenta::platform::LoopRunner<2000>;
namespace rt = momenta::platform::linux_rt;
const char* const kProgram = "momenta-can-timing";

struct Run {
  double rate_hz = 1000.0;
  std::uint64_t cycles = 1000;
  Node* node = nullptr;
  Drives* drives = nullptr;
  Runner* runner = nullptr;
  std::atomic<bool> plant_stop{false};
  rt::RealtimeResult controller_rt, plant_rt;
};

struct Body final : momenta::platform::LoopBody {
  Node* node = nullptr;
  double period_s = 1e-3;
  bool run_cycle(const momenta::platform::LoopTick& tick) override {
    node->run_cycle(static_cast<std::uint64_t>(static_cast<double>(tick.cycle) * period_s * 1e6), tick.overrun);
    return true;
  }
};

void controller_entry(void* context, const rt::RealtimeResult& realtime) {
  Run& run = *static_cast<Run*>(context);
  run.controller_rt = realtime;
  Body body;
  body.node = run.node;
  body.period_s = 1.0 / run.rate_hz;
  run.runner->run(body, run.cycles);
}

void plant_entry(void* context, const rt::RealtimeResult& realtime) {
  Run& run = *static_cast<Run*>(context);
  run.plant_rt = realtime;
  run.drives->start();
  while (!run.plant_stop.load(std::memory_order_relaxed)) {
    if (!run.drives->step()) std::this_thread::yield();
  }
}

double us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

int measure(double rate_hz, double seconds) {
  Bus bus;
  Bus::Port* cport = bus.attach(true);
  Bus::Port* dport = bus.attach(true);
  auto node = std::make_unique<Node>(*cport);
  Node::Config c = Node::default_config();
  c.period_s = 1.0 / rate_hz;
  c.joint_state_timeout_cycles = 3;
  if (node->configure(c) != momenta::Status::kOk) {
    std::fprintf(stderr, "%s: configuration refused\n", kProgram);
    return 1;
  }
  auto drives = std::make_unique<Drives>(*dport);
  Drives::Options o;
  o.period_s = 1.0 / rate_hz;
  Drives::Vec q0;
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  std::string error;
  if (!drives->init(Drives::Plant::Options{}, Drives::Sensors::Options{}, o, q0, &error)) {
    std::fprintf(stderr, "%s: %s\n", kProgram, error.c_str());
    return 1;
  }
  rt::LinuxLoopTimer timer(static_cast<std::int64_t>(1e9 / rate_hz + 0.5));
  auto runner = std::make_unique<Runner>(timer.clock(), timer.timer(), nullptr, 1000);
  auto run = std::make_unique<Run>();
  run->rate_hz = rate_hz;
  run->cycles = static_cast<std::uint64_t>(seconds * rate_hz + 0.5);
  run->node = node.get();
  run->drives = drives.get();
  run->runner = runner.get();

  rt::RealtimeConfig pc;
  pc.cpu = 1;
  pc.fifo_priority = 70;
  rt::RealtimeThread plant;
  if (!plant.start(pc, plant_entry, run.get(), nullptr)) {
    std::fprintf(stderr, "%s: plant thread: %s\n", kProgram, plant.last_error());
    return 1;
  }
  timer.timer().start();
  rt::RealtimeConfig cc;
  cc.cpu = 0;
  cc.fifo_priority = 80;
  rt::RealtimeThread controller;
  if (!controller.start(cc, controller_entry, run.get(), nullptr)) {
    run->plant_stop = true;
    plant.join();
    std::fprintf(stderr, "%s: controller thread: %s\n", kProgram, controller.last_error());
    return 1;
  }
  controller.join();
  run->plant_stop = true;
  plant.join();

  const auto& lat = runner->latency();
  const auto& cmp = runner->compute();
  std::printf("%s: %g Hz, %.1f s, %llu cycles (controller: %s; plant: %s)\n", kProgram, rate_hz, seconds,
              static_cast<unsigned long long>(runner->cycles()), run->controller_rt.summary, run->plant_rt.summary);
  std::printf("  wake-up latency  p50 %8.1f us  p99 %8.1f us  p99.9 %8.1f us  max %8.1f us\n",
              us(lat.percentile_ns(0.5)), us(lat.percentile_ns(0.99)), us(lat.percentile_ns(0.999)), us(lat.max_ns()));
  std::printf("  compute time     p50 %8.1f us  p99 %8.1f us  p99.9 %8.1f us  max %8.1f us\n",
              us(cmp.percentile_ns(0.5)), us(cmp.percentile_ns(0.99)), us(cmp.percentile_ns(0.999)), us(cmp.max_ns()));
  const momenta::controller::NodeCounters& n = node->counters();
  std::printf("  deadline misses  overruns %llu, skipped deadlines %llu; samples used %u of %llu cycles, "
              "stale %u, gaps %u, fault word 0x%08x\n",
              static_cast<unsigned long long>(runner->overruns()),
              static_cast<unsigned long long>(runner->skipped_deadlines()), n.samples_used,
              static_cast<unsigned long long>(runner->cycles()), n.samples_stale, n.sequence_gaps, node->fault_word());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  double rate = 0.0, seconds = 5.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--rate") && i + 1 < argc) {
      if (!momenta::tools::parse_positive(kProgram, "--rate", argv[++i], rate)) return 2;
    } else if (a == "--seconds" && i + 1 < argc) {
      if (!momenta::tools::parse_positive(kProgram, "--seconds", argv[++i], seconds)) return 2;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: %s [--rate HZ] [--seconds S]   (no --rate: 1000 Hz and 4000 Hz; default 5 s)\n", kProgram);
      return 0;
    } else {
      std::fprintf(stderr, "%s: unknown option or missing value: '%s'\n", kProgram, a.c_str());
      return 2;
    }
  }
  if (rate > 20000.0) {
    std::fprintf(stderr, "%s: --rate must be <= 20000 Hz (got %g)\n", kProgram, rate);
    return 2;
  }
  std::vector<double> rates;
  if (rate > 0.0) {
    rates.push_back(rate);
  } else {
    rates = {1000.0, 4000.0};
  }
  for (double r : rates) {
    const int code = measure(r, seconds);
    if (code != 0) return code;
  }
  return 0;
}
