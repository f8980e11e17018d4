// Momenta dual-core firmware (README.md): what both images' mains build on -- the scalar
// (float on both cores; core 0's in software), the scripted inputs checked once against the
// robot, and the conversions between the mailbox messages (dual_shared.h: plain words) and
// the types the controller and the pipeline take. Core 1 writes a report from its cycle
// record and core 0 reads the same fields back, so both sides of the mailbox are one code.
#pragma once

#include "dual_shared.h"
#include "momenta_cycle.h"
#include "momenta_firmware_inputs.h"

#include <cstdint>

namespace momenta {
namespace dual {

using S = float;
using Vector = Robot::Vector<S>;
using Record = firmware::CycleRecord<Robot, S>;
namespace inputs = momenta_firmware_inputs;
static_assert(inputs::kDof == N, "momenta_firmware_inputs.h was generated for another robot");

// The sample's joint position and torque as vectors (core 0's controller, core 1's pipeline).
inline void sample_vectors(const SampleMessage& sample, Vector& q, Vector& tau) {
  for (int j = 0; j < N; ++j) {
    q(j) = sample.q[j];
    tau(j) = sample.tau[j];
  }
}

// Core 1: the cycle's record into the report's words (the latency and time stamp fields
// are the sender's to fill).
inline void record_to_report(const Record& rec, ReportMessage& report) {
  report.k = rec.sample;
  report.status[0] = static_cast<std::int32_t>(rec.observer);
  report.status[1] = static_cast<std::int32_t>(rec.residual);
  report.status[2] = static_cast<std::int32_t>(rec.detector);
  report.status[3] = static_cast<std::int32_t>(rec.isolator);
  report.faults = rec.faults;
  report.level = static_cast<std::int32_t>(rec.level);
  report.severity = rec.severity;
  report.isolated_body = rec.isolated_body;
  report.contact_joints = rec.contact_joints;
  for (int j = 0; j < N; ++j) {
    report.r[j] = rec.r(j);
    report.qd_hat[j] = rec.qd_hat(j);
  }
}

// Core 0: the report back into the record the single-core image prints (format_record).
inline void report_to_record(const ReportMessage& report, Record& rec) {
  rec.sample = report.k;
  rec.observer = static_cast<Status>(report.status[0]);
  rec.residual = static_cast<Status>(report.status[1]);
  rec.detector = static_cast<Status>(report.status[2]);
  rec.isolator = static_cast<Status>(report.status[3]);
  rec.faults = report.faults;
  rec.level = static_cast<ContactLevel>(report.level);
  rec.severity = report.severity;
  rec.isolated_body = report.isolated_body;
  rec.contact_joints = report.contact_joints;
  for (int j = 0; j < N; ++j) {
    rec.r(j) = report.r[j];
    rec.qd_hat(j) = report.qd_hat[j];
  }
}

}  // namespace dual
}  // namespace momenta
