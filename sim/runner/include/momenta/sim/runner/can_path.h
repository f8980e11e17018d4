// SIL sensors through the CAN catalogue (scenario `sensors.through_can`,
// tests/sil/SCENARIO_FORMAT.md): each cycle the sample the controller sees — link position q,
// the drive's velocity q̇ and the effort τ held over the interval that just ended (kind
// kJointTorque, as the controller node reads it) — is encoded into the drives' frames
// (JointState0..N-1 classic, or one JointStatesFd) with the catalogue's own encoders and
// decoded with its decoders, so the pipeline sees the DBC's resolutions (q 1e-6 rad, q̇ 5e-4
// rad/s, effort 0.01 Nm per count) and ranges. The scaling is the catalogue's, not this file's.
//
// A value the drive could not encode (outside its signal's range, NaN) or a frame the
// controller would not decode gives no sample: pass() returns false with the codec's reason,
// the caller counts a rejected update (the run fails, as the node's kFrameRejected /
// kSensorRange stop would end the task) and keeps the last accepted sample. Nothing is clipped.
#pragma once

#include <momenta/protocol/catalogue.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace momenta::sil_runner {

enum class CanPathMode { kOff, kClassic, kFd };

// The encode/decode round trips themselves, out of line in src/can_path.cpp: that file is
// compiled -O3 (the whole runner at -O3 trips a GCC 12 -Wmaybe-uninitialized false positive
// under -Werror, NOTES.md session 3, so it stays -O2: sim/runner/CMakeLists.txt). Measured
// on the catalogue's bit-by-bit signal loops (signal.h), one JointState encode + decode:
// 396 ns CPU at -O2, 272 ns at -O3 (GCC 12, x86-64); the classic path runs 7 frames per
// cycle, 25.2 million in scenario 10's hour. Joint-count independent, so one object serves
// every robot (and the URDF-robot runner variants).
namespace can_path_detail {
struct Sample {  // one sample of up to kMaxJoints joints; in: the true values, out: the decoded ones
  std::array<double, can::kMaxJoints> q{}, qd{}, tau{};
};
// n joints as JointState frames (classic) / one JointStatesFd frame; `frames` counts each
// frame that made the round trip. false + why: the sample is refused (x may be partly
// overwritten: the caller keeps its own copy).
bool pass_classic(int n, std::uint8_t sequence, Sample& x, long long& frames, std::string& why);
bool pass_fd(int n, std::uint8_t sequence, double t_s, Sample& x, long long& frames, std::string& why);
}  // namespace can_path_detail

template <int N>
class CanSensorPath {
  static_assert(N >= 1 && N <= can::kMaxJoints, "the catalogue carries 1..kMaxJoints joints");

 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  explicit CanSensorPath(CanPathMode mode = CanPathMode::kOff) : mode_(mode) {}
  CanPathMode mode() const { return mode_; }
  bool enabled() const { return mode_ != CanPathMode::kOff; }
  long long frames() const { return frames_; }

  // In: the true sample (q, qd, tau). Out on success: the decoded sample. On failure the
  // inputs are untouched and `why` says which message/signal and why.
  bool pass(Vec& q, Vec& qd, Vec& tau, double t_s, std::string& why) {
    if (mode_ == CanPathMode::kOff) return true;
    const std::uint8_t sequence = sequence_;
    sequence_ = static_cast<std::uint8_t>(sequence_ + 1u);  // the drive counts every sample it tries
    can_path_detail::Sample x;
    for (int j = 0; j < N; ++j) {
      const auto u = static_cast<std::size_t>(j);
      x.q[u] = q(j);
      x.qd[u] = qd(j);
      x.tau[u] = tau(j);
    }
    const bool ok = mode_ == CanPathMode::kClassic ? can_path_detail::pass_classic(N, sequence, x, frames_, why)
                                                   : can_path_detail::pass_fd(N, sequence, t_s, x, frames_, why);
    if (!ok) return false;
    for (int j = 0; j < N; ++j) {
      const auto u = static_cast<std::size_t>(j);
      q(j) = x.q[u];
      qd(j) = x.qd[u];
      tau(j) = x.tau[u];
    }
    return true;
  }

 private:
  CanPathMode mode_;
  std::uint8_t sequence_ = 0;
  long long frames_ = 0;
};

}  // namespace momenta::sil_runner
