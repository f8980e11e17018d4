// Momenta dual-core firmware, core 0 (README.md): the joint controller, built WITHOUT
// floating-point hardware (the AN521's SSE-200 has no FPU on core 0: float arithmetic here
// is libgcc's software single precision, no double anywhere: the soft-double check).
// Per control period T (the scripted inputs' period, 1 ms): waits for t = kT on the shared
// timer; takes the scripted sample k (q_k, tau_k: the inputs of the M7/M4F images); PD +
// gravity command (core/control JointPdGravity, velocity by backward difference, set point
// = the first pose); publishes the sample to core 1; while it waits for the next period,
// takes every new report of core 1 and prints it as the single-core image's C record;
// checks core 1's watchdog. A trip engages the safe stop: the command becomes a hold of the
// pose where the stop began (K_D brakes, gravity compensated), fault::kWatchdog is set in
// core 0's status word; after kHoldPeriods the run ends.
//
// The pipeline is fed the scripted measured torque, not the command (no plant in the
// image), so every report is bit for bit the host float reference's record.
// Test modes (semihosting command line, QEMU -semihosting-config arg=...):
//   stall-supervisor  core 1 stops for good when it receives sample kStallSample
//   stall-controller  core 0 stops for good before it publishes sample kStallSample
// Exit status: 0 when the run did what its mode expects, 1 otherwise, 2 on an input error.
#include "core1_start.h"
#include "dual_image.h"
#include "scripted_rejects.h"  // platform/cortex_m/firmware: the scripted rejected samples

#include <momenta/protocol/platform_faults.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/platform/cortex_m/semihosting.h>
#include <momenta/platform/cortex_m/stack.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <new>

extern "C" std::uint32_t __momenta_core1_vectors;  // ld/mps2_an521_core0.ld

// board.h's markers (momenta_cycle.h calls the stage mark; the per-vCPU plugin counts core
// 0's passes between begin and end).
extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_begin();
extern "C" __attribute__((noinline, used)) void momenta_fw_stage_mark();
extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_end();

namespace {
using namespace momenta::dual;
static_assert(inputs::kSamples >= 2, "at least one cycle after the initial sample");

std::atomic<std::uint32_t> g_marker{0};
Record g_record;
momenta::firmware::LineWriter g_line;
std::uint32_t g_latency_sample[inputs::kSamples];
std::uint32_t g_latency_report[inputs::kSamples];

void load(int k, float* q, float* tau) {
  for (int j = 0; j < N; ++j) {
    q[j] = inputs::kQFloat[k][j];
    tau[j] = inputs::kTauFloat[k][j];
  }
  momenta::firmware::apply_scripted_reject(k, q, tau);  // as the single-core image
}

// SYS_GET_CMDLINE (0x15, Arm semihosting v2): QEMU passes -semihosting-config arg=...
Mode read_mode() {
  static char text[128];
  std::uintptr_t block[2] = {reinterpret_cast<std::uintptr_t>(text), sizeof text};
  register std::uintptr_t r0 __asm__("r0") = 0x15u;
  register std::uintptr_t r1 __asm__("r1") = reinterpret_cast<std::uintptr_t>(block);
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  if (r0 != 0u) return Mode::kNormal;
  text[sizeof text - 1] = '\0';
  if (std::strstr(text, "stall-supervisor") != nullptr) return Mode::kStallSupervisor;
  if (std::strstr(text, "stall-controller") != nullptr) return Mode::kStallController;
  return Mode::kNormal;
}

void put_stats(momenta::firmware::LineWriter& line, std::uint32_t* v, int n) {
  for (int i = 1; i < n; ++i) {  // insertion sort: n <= kSamples, once per run
    const std::uint32_t x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) {
      v[j + 1] = v[j];
      --j;
    }
    v[j + 1] = x;
  }
  if (n == 0) {
    line.put(" none");
    return;
  }
  line.put(" min ");
  line.put_int(v[0]);
  line.put(" median ");
  line.put_int(v[(n - 1) / 2]);
  line.put(" max ");
  line.put_int(v[n - 1]);
  line.put(" n ");
  line.put_int(n);
}

}  // namespace

extern "C" void momenta_fw_cycle_begin() { g_marker.store(1u, std::memory_order_relaxed); }
extern "C" void momenta_fw_stage_mark() { g_marker.store(3u, std::memory_order_relaxed); }
extern "C" void momenta_fw_cycle_end() { g_marker.store(2u, std::memory_order_relaxed); }

int main() {
  timers_start();
  const Mode mode = read_mode();
  if (std::strcmp(inputs::kRobotName, Robot::kName) != 0) {
    momenta_semihosting_write("ERROR core 0: momenta_firmware_inputs.h was generated for another robot\n");
    return 2;
  }
  momenta::firmware::format_run_header(Robot::kName, "float", N, inputs::kSamples, inputs::kContactSample,
                                       inputs::kContactBody, g_line);
  momenta_semihosting_write(g_line.c_str());
  momenta::firmware::format_contact_torque_end(inputs::kContactTorqueEndBits, g_line);
  momenta_semihosting_write(g_line.c_str());
  for (int i = 0; i < inputs::kRejectedCount; ++i) {
    momenta::firmware::format_int_record("R", {inputs::kRejectedSample[i], inputs::kRejectedKind[i], inputs::kRejectedJoint[i]},
                                         g_line);
    momenta_semihosting_write(g_line.c_str());
  }
  g_line.clear();
  g_line.put("D mode ");
  g_line.put(mode == Mode::kNormal ? "normal" : mode == Mode::kStallSupervisor ? "stall-supervisor" : "stall-controller");
  g_line.put(" stall_sample ");
  g_line.put_int(mode == Mode::kNormal ? -1 : kStallSample);
  g_line.put("\nD shared ");
  g_line.put_int(static_cast<std::int64_t>(sizeof(SharedBlock)));
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());

  // PD + gravity (core/control): K_P 200 Nm/rad, K_D 20 Nms/rad, the model's torque limits.
  momenta::JointPdGravity<Robot, S> controller;
  momenta::FaultWord status;
  if (controller.set_params(momenta::JointGains<Robot, S>::uniform(200.0f, 20.0f), &status) != momenta::Status::kOk) {
    momenta_semihosting_write("ERROR core 0: controller gains rejected\n");
    return 2;
  }

  // The shared block: constructed here, before core 1 runs (placement new: no heap).
  SharedBlock& shared = *new (__momenta_shared_start) SharedBlock();
  shared.mode.store(static_cast<std::uint32_t>(mode), std::memory_order_release);
  momenta_start_core1(static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__momenta_core1_vectors)));
  // compile time: no double arithmetic on the single-precision core
  constexpr std::uint32_t period_ticks = static_cast<std::uint32_t>(inputs::kDt * kTimerHz + 0.5);
  shared.supervisor_dog.arm(ticks_to_ns(now_ticks()), kWatchdogTimeoutNs);

  Vector q = Vector::Zero(), q_prev = Vector::Zero(), tau = Vector::Zero(), q_set = Vector::Zero();
  Vector qd = Vector::Zero(), zero = Vector::Zero(), command = Vector::Zero();
  bool safe_stop = false;
  int stop_sample = 0;
  constexpr int kHoldPeriods = 20;
  int reports = 0, failed = 0, gaps = 0, late = 0, last_k = 0, n_latency = 0;
  std::uint32_t pipeline_faults = 0;
  float max_command = 0.0f;
  ReportMessage report{};
  std::uint32_t number = 0;
  const std::uint32_t t0 = now_ticks();

  auto drain = [&]() {
    while (shared.reports.read(report, number) == momenta::platform::MailboxRead::kNew) {
      const std::uint32_t t = now_ticks();
      if (report.k != last_k + 1) ++gaps;
      last_k = report.k;
      g_latency_sample[n_latency] = report.sample_latency_ticks;
      g_latency_report[n_latency] = t - report.published_ticks;
      if (n_latency + 1 < inputs::kSamples) ++n_latency;
      report_to_record(report, g_record);
      failed += momenta::firmware::as_scripted(g_record.sample, true, false, g_record.observer, g_record.residual,
                                               g_record.detector, g_record.isolator, g_record.faults)
                    ? 0
                    : 1;
      pipeline_faults |= g_record.faults;
      ++reports;
      momenta::firmware::format_record(g_record, g_line);
      momenta_semihosting_write(g_line.c_str());
    }
  };
  auto check_supervisor = [&](int k) {
    if (safe_stop) return;
    if (shared.supervisor_dog.check(ticks_to_ns(now_ticks())) == momenta::platform::WatchdogVerdict::kTripped) {
      safe_stop = true;
      stop_sample = k;
      q_set = q;  // hold where the stop began
      status.set(momenta::fault::kWatchdog);
      g_line.clear();
      g_line.put("D watchdog core0 supervisor-stalled at_sample ");
      g_line.put_int(k);
      g_line.put(" last_report ");
      g_line.put_int(last_k);
      g_line.put(" reaction safe-stop faults ");
      g_line.put_hex(status.raw, 8);
      g_line.put_char('\n');
      momenta_semihosting_write(g_line.c_str());
    }
  };

  for (int k = 0; k < inputs::kSamples; ++k) {
    const std::uint32_t deadline = t0 + static_cast<std::uint32_t>(k) * period_ticks;
    if (static_cast<std::int32_t>(now_ticks() - deadline) > static_cast<std::int32_t>(period_ticks)) ++late;
    // Reports are taken as soon as they arrive (a collision report must not wait a period).
    while (static_cast<std::int32_t>(now_ticks() - deadline) < 0) {
      drain();
      relax();
    }
    if (mode == Mode::kStallController && k == kStallSample) {
      for (;;) relax();  // the stall under test: never publishes again
    }
    // After a safe stop the hold is shown for kHoldPeriods, then the run ends (a robot
    // would hold until an operator acknowledges).
    if (safe_stop && k >= stop_sample + kHoldPeriods) break;

    SampleMessage sample{};
    sample.k = k;
    load(k, sample.q, sample.tau);
    momenta_fw_cycle_begin();
    sample_vectors(sample, q, tau);
    if (k == 0) {
      q_prev = q;
      q_set = q;
    }
    qd = (q - q_prev) / inputs::kDtFloat;
    q_prev = q;
    momenta::FaultWord control_faults;
    // Safe stop: brake to zero velocity at the pose where the stop began.
    if (controller.compute(q, qd, q_set, zero, command, control_faults) != momenta::Status::kOk) {
      status.set(control_faults.raw);
    }
    sample.published_ticks = now_ticks();
    shared.samples.publish(sample);
    momenta_fw_cycle_end();
    shared.controller_dog.kick();
    relax();  // hand the sample over now (QEMU: let core 1's vCPU run; hardware: a NOP)
    for (int j = 0; j < N; ++j) max_command = command(j) > max_command ? command(j) : (-command(j) > max_command ? -command(j) : max_command);
    drain();
    check_supervisor(k);
  }
  // The last report: wait for it (or for the supervisor's watchdog).
  while (last_k < inputs::kSamples - 1 && !safe_stop) {
    relax();
    drain();
    check_supervisor(inputs::kSamples);
  }
  shared.run_over.store(1u, std::memory_order_release);
  // Core 1 reports its stack peak once it sees run_over (unless it is the stalled one).
  const std::uint32_t asked = now_ticks();
  while (shared.core1_stack_peak.load(std::memory_order_acquire) == 0u && now_ticks() - asked < 20000u) relax();
  if (gaps != 0) status.set(momenta::fault::kSequenceGap);

  g_line.clear();
  g_line.put("D latency sample_to_core1_ticks");
  put_stats(g_line, g_latency_sample, n_latency);
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());
  g_line.clear();
  g_line.put("D latency report_to_core0_ticks");
  put_stats(g_line, g_latency_report, n_latency);
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());
  g_line.clear();
  g_line.put("D mailbox samples_torn ");
  g_line.put_int(shared.samples.torn_reads());
  g_line.put(" samples_missed ");
  g_line.put_int(shared.samples.missed());
  g_line.put(" reports_torn ");
  g_line.put_int(shared.reports.torn_reads());
  g_line.put(" reports_missed ");
  g_line.put_int(shared.reports.missed());
  g_line.put(" report_gaps ");
  g_line.put_int(gaps);
  g_line.put(" late_periods ");
  g_line.put_int(late);
  g_line.put(" timer_hz ");
  g_line.put_int(kTimerHz);
  g_line.put(" period_ticks ");
  g_line.put_int(period_ticks);
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());
  g_line.clear();
  g_line.put("D control safe_stop ");
  g_line.put_int(safe_stop ? 1 : 0);
  g_line.put(" status_faults ");
  g_line.put_hex(status.raw, 8);
  g_line.put(" max_abs_command_mNm ");
  g_line.put_int(static_cast<std::int32_t>(max_command * 1000.0f));
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());
  // core 0's stack: the firmware image's S record
  momenta::firmware::format_int_record("S", {momenta_stack_peak_bytes(), momenta_stack_reserve_bytes()}, g_line);
  momenta_semihosting_write(g_line.c_str());
  g_line.clear();
  g_line.put("D stack core1 ");
  g_line.put_int(shared.core1_stack_peak.load(std::memory_order_acquire));
  g_line.put_char(' ');
  g_line.put_int(shared.core1_stack_reserve.load(std::memory_order_relaxed));
  g_line.put_char('\n');
  momenta_semihosting_write(g_line.c_str());
  momenta::firmware::format_end_record(reports, failed, pipeline_faults, g_line);
  momenta_semihosting_write(g_line.c_str());

  bool as_expected = false;
  if (mode == Mode::kNormal) as_expected = !safe_stop && failed == 0 && gaps == 0 && reports == inputs::kSamples - 1;
  if (mode == Mode::kStallSupervisor) as_expected = safe_stop && status.has(momenta::fault::kWatchdog);
  if (mode == Mode::kStallController) as_expected = false;  // core 1 ends that run
  return as_expected ? 0 : 1;
}
