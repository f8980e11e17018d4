// momenta-sil — the trace of a run (trace.csv, tests/sil/SCENARIO_FORMAT.md "Outputs"): the
// column names once, then the rows of the traced control cycles (every output.
// trace_decimation-th cycle, every cycle where a detector / reaction / contact flag changes,
// and the last one). The extensions append their own columns after these (extension.h).
#pragma once

#include <momenta/sim/runner/extension.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/trace_columns.h>

#include <cstdint>
#include <string>
#include <vector>

namespace momenta::sil_runner {

template <class Robot>
class TraceWriter {
 public:
  using V = typename Robot::template Vector<double>;

  // What a row shows besides the Cycle.
  struct Facts {
    int isolated_body = -1;  // 0-based, -1: none
    bool contact_active = false;
    bool intentional = false;
    double task_error_m = 0.0;
    int supervisor = 0;  // task preservation: 0 idle, 1 relax, 2 abort
  };

  // sink null: nothing is written (the flags are still followed, cheaply).
  TraceWriter(TraceSink* sink, int decimation, long long last_cycle, const V& contact_Nm, const V& collision_Nm)
      : sink_(sink), decimation_(decimation), last_(last_cycle), contact_(contact_Nm), collision_(collision_Nm) {}

  void columns(const Extensions<Robot>& extensions) const {
    if (sink_ == nullptr) return;
    std::vector<std::string> c = {"t_s"};
    for (const char* prefix : {"q", "qd", "qd_est", "tau", "r", "th_contact", "th_collision"}) {
      add_joint_columns(c, prefix, Robot::kDof);
    }
    c.insert(c.end(), {"detected", "level", "severity", "isolated_body", "reaction_active", "contact_active",
                       "contact_force_N", "strategy", "intentional", "task_error_m", "supervisor"});
    for (const auto& e : extensions) e->trace_columns(c);
    sink_->columns(c);
  }

  void cycle(const Cycle<Robot>& c, const Facts& f, const Extensions<Robot>& extensions) {
    const std::uint32_t flags = (c.d.detected ? 1u : 0u) | (c.reaction_active ? 2u : 0u) |
                                (f.contact_active ? 4u : 0u) | (static_cast<std::uint32_t>(c.d.level) << 3);
    if (sink_ != nullptr && (c.k % decimation_ == 0 || flags != last_flags_ || c.k == last_)) {
      const sil::Plant<Robot>& plant = *c.plant;
      row_.clear();
      row_.push_back(c.t);
      append_joints(row_, plant.q());
      append_joints(row_, plant.qd());
      append_joints(row_, c.v);
      append_joints(row_, c.command.value);  // kTorque (kBrake is emulated as a hold torque in ReactionPath)
      append_joints(row_, c.r);
      append_joints(row_, contact_);
      append_joints(row_, collision_);
      row_.push_back(c.d.detected ? 1.0 : 0.0);
      row_.push_back(static_cast<double>(c.d.level));
      row_.push_back(c.d.severity);
      row_.push_back(f.isolated_body >= 0 ? f.isolated_body + 1 : 0);
      row_.push_back(c.reaction_active ? 1.0 : 0.0);
      row_.push_back(f.contact_active ? 1.0 : 0.0);
      row_.push_back(c.contact_force_N);
      row_.push_back(static_cast<double>(c.strategy));  // reaction/strategies.h enum value
      row_.push_back(f.intentional ? 1.0 : 0.0);
      row_.push_back(f.task_error_m);
      row_.push_back(static_cast<double>(f.supervisor));
      for (const auto& e : extensions) e->trace_row(c, row_);
      sink_->row(row_);
    }
    last_flags_ = flags;
  }

 private:
  TraceSink* sink_;
  int decimation_;
  long long last_;
  V contact_, collision_;
  std::uint32_t last_flags_ = 0;
  std::vector<double> row_;
};

}  // namespace momenta::sil_runner
