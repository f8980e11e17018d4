// Momenta firmware image: runs the collision pipeline (momenta_cycle.h) of the default
// robot on the scripted inputs generated at build time (momenta_firmware_inputs.h, from
// tools/firmware/generate_inputs.cpp) and prints one record per cycle. The same source is
// the target image (board_cortex_m.cpp) and the host reference (tools/firmware/host_board.cpp).
//
// Build definitions: MOMENTA_ROBOT=<id>, MOMENTA_ROBOT_HEADER=<momenta/robots/<id>.h>,
// MOMENTA_SCALAR=double|float|momenta::Q31_32 (the Cortex-M3 image: the whole cycle in Q31.32
// fixed point, inputs read as raw integers), MOMENTA_FIRMWARE_VELOCITY_GIVEN=0|1 (1: the scripted velocity
// is given, no observer; momenta_cycle.h). Output (tools/firmware/README.md "Record format"):
//   M <robot> <scalar> <dof> <samples> <contact_sample> <contact_body>   once
//   X <tau_K,0 .. tau_K,N-1 over the last interval: double bits>          once
//   R <sample> <kind> <joint>                     per scripted rejected sample applied
//   C ...                                                                per cycle
//     (scalars as IEEE bits for double/float, as the raw two's complement integer for Q31.32)
//   T <k> <ticks>                                                        per cycle, target only
//   S <peak stack bytes> <stack reserve bytes>                           once, target only
//   E <cycles> <failed cycles: not as scripted> <OR of all fault words, hex>  once
// Exit status: 0 when every cycle's statuses are as scripted (every stage kOk, except that
// the scripted rejected samples of scripted_rejects.h are rejected), 1 otherwise (all records
// are still printed), 2 when the inputs do not belong to this robot or a line overflowed.
#include <momenta/fixed_point.h>  // first: core/ templates must see the Fixed overloads

#include MOMENTA_ROBOT_HEADER

#include "board.h"
#include "momenta_cycle.h"
#include "momenta_firmware_inputs.h"
#include "scripted_rejects.h"

#include <cstring>
#include <type_traits>

#ifndef MOMENTA_FIRMWARE_VELOCITY_GIVEN
#define MOMENTA_FIRMWARE_VELOCITY_GIVEN 0
#endif

namespace {

using Robot = momenta::robots::MOMENTA_ROBOT;
using S = MOMENTA_SCALAR;
using Vector = Robot::Vector<S>;
namespace inputs = momenta_firmware_inputs;
static_assert(inputs::kDof == Robot::kDof, "momenta_firmware_inputs.h was generated for another robot");
static_assert(inputs::kSamples >= 2, "at least one cycle after the initial sample");

constexpr bool kQ31 = std::is_same<S, momenta::Q31_32>::value;
static_assert(std::is_same<S, double>::value || std::is_same<S, float>::value || kQ31,
              "MOMENTA_SCALAR must be double, float or momenta::Q31_32");
// Q31.32 holds |x| < 2^31. The generator's interval proof (the header's FixedPointBounds,
// codegen/src/fixed_point_bounds.h) must bound every intermediate of cycle_terms (its LDL^T
// factors through the SPD facts there) and of the observer's triangular solve
// (forward_dynamics_from_terms, kWithSolve*: the norm facts on y = L^-1 (tau - h), D^-1 y
// and the back-substitution, |tau| within the effort limits) for all states within the joint
// and velocity limits, below 2^30 (the rounding errors, many orders smaller, must not reach the
// rail either): a robot without that proof does not build. Run time keeps the saturation
// fault (fixed_point.h, through the detector) for states outside the proof's box.
static_assert(!kQ31 || (Robot::FixedPointBounds::kCycleTermsBounded &&
                        Robot::FixedPointBounds::kCycleTermsMaxAbs < 1073741824.0),
              "the robot's cycle_terms are not proven to fit Q31.32 (FixedPointBounds)");
static_assert(!kQ31 || MOMENTA_FIRMWARE_VELOCITY_GIVEN ||
                  (Robot::FixedPointBounds::kWithSolveBounded && Robot::FixedPointBounds::kWithSolveMaxAbs < 1073741824.0),
              "the observer's solve (forward_dynamics_from_terms) is not proven to fit Q31.32 (FixedPointBounds)");
constexpr const char* kScalarName = std::is_same<S, double>::value ? "double" : kQ31 ? "q31_32" : "float";

// One scripted value in T from its three tables (double, float, raw Q31.32): no conversion
// at run time (float images read the float tables, Q31.32 images the raw integers). A
// template, so only the branch of T is instantiated.
template <class T>
T pick(double d, float f, long long raw) {
  if constexpr (std::is_same<T, double>::value) {
    (void)f;
    (void)raw;
    return d;
  } else if constexpr (std::is_same<T, float>::value) {
    (void)d;
    (void)raw;
    return f;
  } else {
    (void)d;
    (void)f;
    return T::from_raw(raw);
  }
}

// The scripted rejected samples are applied (scripted_rejects.h), except in Q31.32 (no NaN).
bool g_rejects = false;

// Sample k of the scripted inputs in S, with its scripted rejection (if any) applied.
void load(int k, Vector& q, Vector& tau) {
  for (int j = 0; j < Robot::kDof; ++j) {
    q(j) = pick<S>(inputs::kQ[k][j], inputs::kQFloat[k][j], inputs::kQQ31[k][j]);
    tau(j) = pick<S>(inputs::kTau[k][j], inputs::kTauFloat[k][j], inputs::kTauQ31[k][j]);
  }
  if constexpr (!kQ31) {
    if (g_rejects) momenta::firmware::apply_scripted_reject(k, q.data(), tau.data());
  }
}

#if MOMENTA_FIRMWARE_VELOCITY_GIVEN
// The velocity-given image (momenta_cycle.h): the scripted exact velocity at t_k.
void load_velocity(int k, Vector& qd) {
  for (int j = 0; j < Robot::kDof; ++j) qd(j) = pick<S>(inputs::kQd[k][j], inputs::kQdFloat[k][j], inputs::kQdQ31[k][j]);
}
#endif

S sample_time() { return pick<S>(inputs::kDt, inputs::kDtFloat, inputs::kDtQ31); }

// Static: the pipeline's state lives in .bss, not on the stack.
momenta::firmware::Cycle<Robot, S> g_cycle;
momenta::firmware::CycleRecord<Robot, S> g_record;
momenta::firmware::LineWriter g_line;

}  // namespace

int main() {
  namespace board = momenta::firmware::board;
  board::init();
  if (std::strcmp(inputs::kRobotName, Robot::kName) != 0) {
    board::write("ERROR firmware_main: momenta_firmware_inputs.h was generated for robot '");
    board::write(inputs::kRobotName);
    board::write("', the image is built for '");
    board::write(Robot::kName);
    board::write("'\n");
    return 2;
  }
  momenta::firmware::format_run_header(Robot::kName, kScalarName, Robot::kDof, inputs::kSamples,
                                       inputs::kContactSample, inputs::kContactBody, g_line);
  board::write(g_line.c_str());
  momenta::firmware::format_contact_torque_end(inputs::kContactTorqueEndBits, g_line);
  board::write(g_line.c_str());
  g_rejects = !kQ31 && board::scripted_rejects();
  for (int i = 0; g_rejects && i < inputs::kRejectedCount; ++i) {
    momenta::firmware::format_int_record("R", {inputs::kRejectedSample[i], inputs::kRejectedKind[i], inputs::kRejectedJoint[i]},
                                         g_line);
    board::write(g_line.c_str());
  }

  Vector q, tau;
  load(0, q, tau);
  momenta::FaultWord all_faults;
#if MOMENTA_FIRMWARE_VELOCITY_GIVEN
  Vector qd;
  load_velocity(0, qd);
  const bool started = g_cycle.start_with_velocity(q, qd, tau, sample_time(), all_faults);
#else
  const bool started = g_cycle.start(q, tau, sample_time(), all_faults);
#endif
  if (!started) {
    board::write("ERROR firmware_main: the pipeline did not start (configuration or first sample invalid)\n");
    return 1;
  }
  int failed = 0;
  bool overflow = false;
  for (int k = 1; k < inputs::kSamples; ++k) {
    load(k, q, tau);
    // The counted cycle ends with the pipeline's Output (the cycle's report); the record for
    // the text line is copied from it after the cycle, with the formatting.
#if MOMENTA_FIRMWARE_VELOCITY_GIVEN
    load_velocity(k, qd);
    momenta_fw_cycle_begin();
    g_cycle.run_with_velocity(q, qd, tau);
    momenta_fw_cycle_end();
#else
    momenta_fw_cycle_begin();
    g_cycle.run(q, tau);
    momenta_fw_cycle_end();
#endif
    g_cycle.record(k, g_record);
    failed += momenta::firmware::as_scripted(k, g_rejects, MOMENTA_FIRMWARE_VELOCITY_GIVEN != 0, g_record.observer,
                                             g_record.residual, g_record.detector, g_record.isolator, g_record.faults)
                  ? 0
                  : 1;
    all_faults.set(g_record.faults);
    momenta::firmware::format_record(g_record, g_line);
    overflow = overflow || g_line.overflowed();
    board::write(g_line.c_str());
    const std::int64_t ticks = board::last_cycle_ticks();
    if (ticks >= 0) {
      momenta::firmware::format_int_record("T", {k, ticks}, g_line);
      board::write(g_line.c_str());
    }
  }
  const std::int64_t stack = board::stack_peak_bytes();
  if (stack >= 0) {
    momenta::firmware::format_int_record("S", {stack, board::stack_reserve_bytes()}, g_line);
    board::write(g_line.c_str());
  }
  momenta::firmware::format_end_record(inputs::kSamples - 1, failed, all_faults.raw, g_line);
  board::write(g_line.c_str());
  if (overflow) {
    board::write("ERROR firmware_main: a record did not fit the line buffer\n");
    return 2;
  }
  return failed == 0 ? 0 : 1;
}
