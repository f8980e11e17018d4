// Compile-only: every encode/decode of the catalogue under product flags (no exceptions, no
// RTTI) and -Wconversion -Wsign-conversion -Wdouble-promotion -Wold-style-cast -Wpedantic, as
// the cross builds use them. Not linked into anything.
#include <momenta/protocol/bus_budget.h>
#include <momenta/protocol/catalogue.h>

namespace {

template <class Msg>
bool round_trip(const Msg& m) {
  momenta::platform::CanFrame f;
  Msg back;
  return momenta::can::encode(m, f).ok() && momenta::can::decode(f, back).ok();
}

}  // namespace

bool momenta_can_catalogue_flags_instantiate() {
  using namespace momenta::can;
  bool ok = round_trip(JointState{}) && round_trip(JointStatesFd{}) && round_trip(JointCommand{}) &&
            round_trip(JointCommandsFd{}) && round_trip(ResidualBlock{}) && round_trip(ResidualStreamFd{}) &&
            round_trip(EnergyResidual{}) && round_trip(CollisionEvent{}) && round_trip(Status{}) && round_trip(BusBudget{}) &&
            round_trip(ConfigWrite{}) && round_trip(ConfigAck{}) && round_trip(OperatorAck{});
  ConfigWrite w;
  ok = ok && check_config_write(w, 7) != ConfigResult::kApplied;
  const ConfigAck a = make_config_ack(w, ConfigResult::kOutOfRange, 0.0);
  SequenceMonitor monitor;
  ok = ok && monitor.accept(a.transaction) == SequenceCheck::kFirst;
  momenta::platform::CanFrame f;
  ok = ok && identify(f).kind == MessageKind::kUnknown && malformed_request_ack(f).joint == kAllJoints;
  // The bus budget (what the controller node runs at configure time), also at compile time.
  Traffic t;
  t.fd_joint_states = t.fd_commands = t.fd_reports = true;
  const Budget b = analyse(t, timing::BusRates{1000000u, 5000000u});
  ok = ok && b.fits && b.error == BudgetError::kNone;
  return ok;
}
