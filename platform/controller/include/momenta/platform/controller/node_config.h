// Momenta — the controller node's configuration, counters and stop reasons (controller_node.h).
//
// NodeConfig: what configure() installs; default_config(): the pipeline's defaults for Robot
// plus this node's choices (below); pipeline_params(): the CollisionPipeline's view of it;
// evaluate_budget(): the frames the configuration puts on the bus against Config::bus
// (bus_budget.h). Platform-neutral: no heap, no exceptions, no RTTI.
#pragma once

#include <momenta/protocol/bus_budget.h>
#include <momenta/protocol/catalogue.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/faults.h>
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/residuals/energy_residual.h>

#include <cstddef>
#include <cstdint>

namespace momenta {
namespace controller {

// Why the node is stopped on a fault (bit set in ControllerNode::stop_reasons()).
namespace stop_reason {
constexpr std::uint32_t kJointStateTimeout = 1u << 0;
constexpr std::uint32_t kRepeatedGaps = 1u << 1;
constexpr std::uint32_t kSensorRange = 1u << 2;
constexpr std::uint32_t kBusOff = 1u << 3;
constexpr std::uint32_t kWatchdog = 1u << 4;
constexpr std::uint32_t kPipeline = 1u << 5;   // a core stage failed (observer, residual, ...)
constexpr std::uint32_t kEventLost = 1u << 6;  // a CollisionEvent could not be sent in time
}  // namespace stop_reason

// Counters since construction (wrap at 2^32); the diagnostics the Status frame summarises.
struct NodeCounters {
  std::uint32_t cycles = 0;
  std::uint32_t samples_used = 0;        // joint-state samples that went through the pipeline
  std::uint32_t samples_stale = 0;       // repeated sequence (a late duplicate): not used
  std::uint32_t samples_rejected = 0;    // failed decode / range check
  std::uint32_t sequence_gaps = 0;       // gap events (frames lost before the sample)
  std::uint32_t frames_ignored = 0;      // frames that are not for this node
  std::uint32_t rx_errors = 0;           // CanPort::receive() == kError
  std::uint32_t error_frames = 0;
  std::uint32_t dropped_reports = 0;     // event/residual/status/ack frames not sent
  std::uint32_t dropped_commands = 0;    // command frames not sent
  std::uint32_t config_writes = 0;       // ConfigWrite frames answered
  std::uint32_t config_refused = 0;      // ... of them answered with anything but kApplied
  std::uint32_t bus_restarts = 0;        // restart() attempts while bus-off
  std::uint32_t acks_applied = 0;        // OperatorAck frames that released a latched reaction
  std::uint32_t acks_refused = 0;        // ... refused: the detector still asserted
  std::uint32_t acks_ignored = 0;        // ... with no reaction latched
};

// A validated joint-state sample (SI units).
template <class Robot, class S = double>
struct JointSample {
  using Vector = typename Robot::template Vector<S>;
  Vector q_rad = Vector::Zero();
  Vector qd_rad_s = Vector::Zero();
  Vector tau_Nm = Vector::Zero();
  std::uint8_t sequence = 0;
};

template <class Robot, class S = double>
struct NodeConfig {
  using Vector = typename Robot::template Vector<S>;
  using Pipeline = CollisionPipeline<Robot, S>;
  using Manager = ReactionManager<Robot, S>;

  can::IdMap ids;
  S period_s = S(1e-3);              // control period = joint-state sample period
  bool fd_commands = false;          // JointCommandsFd (needs an FD port) instead of per-joint frames
  bool fd_reports = false;           // ResidualStreamFd instead of ResidualLo/Hi
  // The physical bus: with a bit rate given, configure() and the heartbeat ConfigWrite refuse
  // a configuration whose frames do not fit it (bus_budget.h), and every Status is followed
  // by a BusBudget frame with the loads and the CollisionEvent's worst-case response time.
  // Default: no bit rate (the fake/loopback drivers and vcan have no bit timing).
  can::BusConfig bus;
  int joint_state_timeout_cycles = 3;  // cycles without a fresh sample before "stop"
  int gap_window_cycles = 100;         // a second sequence gap within this window: "stop"
  int fault_clear_cycles = 100;        // clean cycles before a fault stop is released
  int heartbeat_period_cycles = 10;    // Status period
  int event_repeat_cycles = 20;        // CollisionEvent repeat period while level != none
  int residual_period_cycles = 1;      // residual stream period (0 = off)
  int bus_restart_cycles = 100;        // restart() attempt period while bus-off
  S position_margin_rad = S(0.1);      // q accepted within [lower − m, upper + m] (when limited)
  S velocity_factor = S(2);            // |q̇| accepted up to factor · kVelocityLimit (when given)
  S effort_factor = S(2);              // |τ| accepted up to factor · kEffortLimit (when given)
  S isolation_fraction = S(0.5);       // isolation significance = fraction · γ_contact
  typename ReducedOrderVelocityObserver<Robot, S>::Params observer;
  typename MomentumResidual<Robot, S>::Params residual;
  // The energy residual σ (seed: energy-based scalar residual, σ̇ = −k_D σ + k_D q̇ᵀτ_K) on the
  // same samples and velocity estimate as the momentum residual; when on, σ is reported with
  // the residual stream (EnergyResidual frame, or sigma_W of ResidualStreamFd) and its gain is
  // set by ConfigWrite energy_gain. Detection stays on the momentum residual.
  bool energy_residual = false;
  typename EnergyResidual<Robot, S>::Params energy;
  typename CollisionDetector<Robot, S>::Params detector;
  typename Manager::Params reaction;
  JointGains<Robot, S> hold_gains;     // nominal controller: PD + g(q) about the first pose

  // A sensible configuration for Robot: the pipeline's default_params (K_I = 25/s, γ = 5 % /
  // 10 % of the rated (URDF effort) torque, observer k0 = 200/s: collision_pipeline.h says
  // why); isolation significance isolation_fraction · γ_contact (this node's choice, see
  // above); contact level (severity 1): no reaction; collision (severity >= 2): stop +
  // high-gain hold at the detection pose (strategy code 2; reflex K_R = 1 selectable by
  // ConfigWrite reaction_strategy = 3).
  static NodeConfig defaults() {
    NodeConfig c;
    const typename Pipeline::Params pipeline = default_params<Robot, S>(c.period_s);
    c.observer = pipeline.observer;
    c.residual = pipeline.residual;
    c.energy = EnergyResidual<Robot, S>::Params::uniform(S(25));  // k_D = K_I of default_params: the same 40 ms filter
    c.detector = pipeline.detector;
    Vector rated;
    for (int j = 0; j < Robot::kDof; ++j) {
      const double e = Robot::kEffortLimit[static_cast<std::size_t>(j)];
      rated(j) = static_cast<S>(e > 0.0 ? e : 100.0);
    }
    c.reaction.portfolio.by_severity = {
        {Strategy::kNone, Strategy::kNone, Strategy::kStopHold, Strategy::kStopHold, Strategy::kStopHold}};
    c.reaction.portfolio.intentional_contact = Strategy::kNone;  // no intentional-contact source here
    c.reaction.reflex_gain = Vector::Constant(S(1));
    for (int j = 0; j < Robot::kDof; ++j) {
      c.hold_gains.kp(j) = rated(j) * S(5);  // [Nm/rad]: holds against gravity errors, well damped at 1 kHz
      c.hold_gains.kd(j) = rated(j) * S(0.4);
    }
    c.reaction.hold_gains = c.hold_gains;  // kStopHold (selectable by ConfigWrite) holds as stiffly
    return c;
  }

  // The timing fields configure() checks (ids in the id space, every period and timeout >= 1
  // cycle, residual period >= 0). false: fault::kBadThreshold.
  bool timing_valid() const {
    return ids.valid() && joint_state_timeout_cycles >= 1 && gap_window_cycles >= 1 && fault_clear_cycles >= 1 &&
           heartbeat_period_cycles >= 1 && event_repeat_cycles >= 1 && residual_period_cycles >= 0 &&
           bus_restart_cycles >= 1;
  }

  // The pipeline's parameters for this configuration. Isolation significance =
  // isolation_fraction · γ_contact (default 0.5, not the pipeline default's 1.0: this node
  // ORs the significant joints over the event and tested its isolation with the half).
  typename Pipeline::Params pipeline_params() const {
    typename Pipeline::Params p;
    p.period_s = period_s;
    p.observer = observer;
    p.residual = residual;
    p.detector = detector;
    p.isolator = isolation_params();
    return p;
  }
  typename CollisionIsolator<Robot, S>::Params isolation_params() const {
    typename CollisionIsolator<Robot, S>::Params p;
    p.significance_threshold = detector.cruising.contact * isolation_fraction;
    return p;
  }
};

// The bus budget of an installed configuration (fits == true and bus == kUntimed when the
// configuration names no bit rate).
struct BudgetSummary {
  can::BusKind bus = can::BusKind::kUntimed;
  bool fits = true;
  std::int64_t worst_load_ppm = 0;
  std::int64_t nominal_load_ppm = 0;
  std::int64_t event_response_ps = 0;
  can::BudgetError error = can::BudgetError::kNone;
};

// The frames configuration c puts on the bus (what the report scheduler sends: FD forms only
// when the port can send FD) against c.bus, with the Status every heartbeat_cycles. True when
// it fits or no bit rate is given.
template <class Robot, class S>
bool evaluate_budget(const NodeConfig<Robot, S>& c, int heartbeat_cycles, bool port_fd, BudgetSummary& out) {
  out = BudgetSummary{};
  if (!c.bus.timed()) return true;
  can::Traffic t;
  t.dof = Robot::kDof;
  t.period_ps = static_cast<std::int64_t>(static_cast<double>(c.period_s) * 1e12 + 0.5);
  t.fd_joint_states = c.bus.joint_states_fd;
  t.fd_commands = c.fd_commands && port_fd;
  t.fd_reports = c.fd_reports && port_fd;
  t.residual_period_cycles = c.residual_period_cycles;
  t.energy_residual = c.energy_residual;
  t.heartbeat_period_cycles = heartbeat_cycles;
  t.bus_budget_report = true;
  t.event_deadline_ps = static_cast<std::int64_t>(c.bus.event_deadline_us) * 1000000;
  t.max_load_ppm = static_cast<std::int64_t>(c.bus.max_load_permille) * 1000;
  t.ids = c.ids;
  const can::Budget b = can::analyse(t, c.bus.rates());
  out.bus = c.bus.data_bit_rate_bps > 0u ? can::BusKind::kFd : can::BusKind::kClassic;
  out.error = b.error;
  out.fits = b.fits;
  out.worst_load_ppm = b.worst_load_ppm;
  out.nominal_load_ppm = b.nominal_load_ppm;
  if (b.event_entry >= 0) out.event_response_ps = b.entries[b.event_entry].response.R_ps;
  return b.fits;
}

}  // namespace controller
}  // namespace momenta
