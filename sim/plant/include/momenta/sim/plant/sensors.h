// Momenta SIL — what the controller's sensors report about the plant (sim/plant/README.md).
//
// Per sample (one call of sample(), normally once per controller period):
//   q, theta       encoder: q_true + N(0, position_noise_std_rad), then rounded to the nearest
//                  multiple of encoder_resolution_rad (0 = no quantisation);
//   qd             the TRUE link velocity, for reference / plotting only (not a sensor);
//   tau_joint      link-side joint torque sensor: plant.tau_joint() + N(0, joint_torque_noise_std_Nm);
//   motor_current_A current_sign * tau_m / (k_t * gear_ratio) + N(0, current_noise_std_A)
//                  (tau_m after saturation; gear from Robot::kDrive; current_sign = -1 models a
//                  drive whose current sign convention is unknown to the controller);
//   wrist_wrench   plant.wrist_wrench() + N(0, wrist_ft_noise_std) on each of the six
//                  components (N for the force, Nm for the torque).
// Delay: the sample returned is the one taken delay_samples calls earlier (until that many
// samples exist, the first sample is returned again). t_s is the time the returned sample
// was taken, so a delayed sample carries its own, older time.
// Deterministic: all noise comes from one std::mt19937_64 seeded with `seed`.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <momenta/sim/plant/plant.h>

namespace momenta::sil {

template <class Robot>
struct Measurement {
  using Vec = Eigen::Matrix<double, Robot::kDof, 1>;
  double t_s = 0.0;
  Vec q = Vec::Zero();                 // link-side encoders [rad]
  Vec theta = Vec::Zero();             // motor-side encoders, link side units [rad] (= q if rigid)
  Vec qd = Vec::Zero();                // true velocity, reference only [rad/s]
  Vec tau_joint = Vec::Zero();         // joint torque sensors [Nm]
  Vec motor_current_A = Vec::Zero();   // motor currents [A]
  Eigen::Matrix<double, 6, 1> wrist_wrench = Eigen::Matrix<double, 6, 1>::Zero();  // [N; Nm], root
};

template <class Robot>
class SensorModel {
 public:
  static constexpr int N = Robot::kDof;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Measurement = sil::Measurement<Robot>;

  struct Options {
    double encoder_resolution_rad = 0.0;  // 0 = ideal
    double position_noise_std_rad = 0.0;
    double joint_torque_noise_std_Nm = 0.0;
    Vec torque_constant_Nm_per_A = Vec::Ones();  // per joint, motor side
    double current_noise_std_A = 0.0;
    int current_sign = +1;  // +1 or -1
    double wrist_ft_noise_std = 0.0;
    int delay_samples = 0;  // 0..kMaxDelaySamples
    std::uint64_t seed = 1;
  };
  static constexpr int kMaxDelaySamples = 100000;

  SensorModel() {
    std::string ignored;
    init(Options{}, &ignored);
  }

  // Checks the options (finite, >= 0; k_t > 0; sign +-1; delay in range) and restarts the
  // noise stream and the delay line. false: previous options kept, *error says why.
  bool init(const Options& options, std::string* error) {
    std::string why;
    auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
    if (!non_negative(options.encoder_resolution_rad)) {
      why = "encoder_resolution_rad must be finite and >= 0 (0 = ideal)";
    } else if (!non_negative(options.position_noise_std_rad)) {
      why = "position_noise_std_rad must be finite and >= 0";
    } else if (!non_negative(options.joint_torque_noise_std_Nm)) {
      why = "joint_torque_noise_std_Nm must be finite and >= 0";
    } else if (!non_negative(options.current_noise_std_A)) {
      why = "current_noise_std_A must be finite and >= 0";
    } else if (!non_negative(options.wrist_ft_noise_std)) {
      why = "wrist_ft_noise_std must be finite and >= 0";
    } else if (options.current_sign != 1 && options.current_sign != -1) {
      why = "current_sign must be +1 or -1 (got " + std::to_string(options.current_sign) + ")";
    } else if (options.delay_samples < 0 || options.delay_samples > kMaxDelaySamples) {
      why = "delay_samples must be in 0.." + std::to_string(kMaxDelaySamples) + " (got " +
            std::to_string(options.delay_samples) + ")";
    } else {
      for (int i = 0; i < N; ++i) {
        const double kt = options.torque_constant_Nm_per_A(i);
        const double gear = Robot::kDrive[static_cast<std::size_t>(i)].gear_ratio;
        if (!(std::isfinite(kt) && kt > 0.0)) {
          why = "torque_constant_Nm_per_A(" + std::to_string(i) + ") [" +
                Robot::kJointNames[static_cast<std::size_t>(i)] + "] must be finite and > 0";
          break;
        }
        if (!(std::isfinite(gear) && gear > 0.0)) {
          why = std::string("robot config gear_ratio of ") +
                Robot::kJointNames[static_cast<std::size_t>(i)] + " must be > 0";
          break;
        }
      }
    }
    if (!why.empty()) {
      if (error != nullptr) {
        *error = "sil::SensorModel<" + std::string(Robot::kName) + ">::init: " + why;
      }
      return false;
    }
    options_ = options;
    rng_.seed(options.seed);
    normal_.reset();
    delay_line_.assign(static_cast<std::size_t>(options.delay_samples) + 1U, Measurement{});
    next_ = 0;
    filled_ = 0;
    return true;
  }
  const Options& options() const { return options_; }

  // Takes a sample of the plant now and returns the (possibly delayed) measurement.
  // No allocation (the delay line is sized in init()).
  Measurement sample(const Plant<Robot>& plant) {
    Measurement m;
    m.t_s = plant.time_s();
    m.q = encoder(plant.q());
    m.theta = encoder(plant.theta());
    m.qd = plant.qd();
    m.tau_joint = plant.tau_joint() + noise_vec(options_.joint_torque_noise_std_Nm);
    const Vec tau_m = plant.tau_motor();
    for (int i = 0; i < N; ++i) {
      const double gear = Robot::kDrive[static_cast<std::size_t>(i)].gear_ratio;
      m.motor_current_A(i) = static_cast<double>(options_.current_sign) * tau_m(i) /
                             (options_.torque_constant_Nm_per_A(i) * gear);
    }
    m.motor_current_A += noise_vec(options_.current_noise_std_A);
    m.wrist_wrench = plant.wrist_wrench();
    for (int i = 0; i < 6; ++i) m.wrist_wrench(i) += noise(options_.wrist_ft_noise_std);

    const std::size_t size = delay_line_.size();
    delay_line_[next_] = m;
    next_ = (next_ + 1U) % size;
    if (filled_ < size) ++filled_;
    // Oldest stored sample: `size` samples back when full, else the very first one.
    const std::size_t oldest = filled_ < size ? 0U : next_;
    return delay_line_[oldest];
  }

  // Encoder model alone (quantisation after the noise).
  Vec encoder(const Vec& q_true) {
    Vec q = q_true + noise_vec(options_.position_noise_std_rad);
    const double r = options_.encoder_resolution_rad;
    if (r > 0.0) {
      for (int i = 0; i < N; ++i) q(i) = std::round(q(i) / r) * r;
    }
    return q;
  }

 private:
  double noise(double std_dev) {
    if (std_dev <= 0.0) return 0.0;
    return std_dev * normal_(rng_);
  }
  Vec noise_vec(double std_dev) {
    Vec v = Vec::Zero();
    if (std_dev > 0.0) {
      for (int i = 0; i < N; ++i) v(i) = std_dev * normal_(rng_);
    }
    return v;
  }

  Options options_;
  std::mt19937_64 rng_{1};
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::vector<Measurement> delay_line_;
  std::size_t next_ = 0;
  std::size_t filled_ = 0;
};

}  // namespace momenta::sil
