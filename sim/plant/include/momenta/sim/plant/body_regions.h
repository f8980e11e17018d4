// Momenta SIL — human body regions for contacts that react (sim/plant/README.md).
//
// The biomechanical model of ISO/TS 15066:2016 Annex A for power and force limiting:
//   - each body region is an effective mass m_H (Table A.3) behind an effective spring
//     constant K_H of the tissue (Table A.2);
//   - a free (transient) impact of a robot part of effective mass m_R at relative speed v
//     along the contact normal stores E = 1/2 mu v^2 in the spring, mu = (1/m_R + 1/m_H)^-1,
//     so the peak force is F = v sqrt(mu K_H) (Annex A, eq. (A.1)-(A.3) in form; derived
//     again in tests/sil_plant/test_human.cpp);
//   - the permissible limits are per region: a maximum quasi-static (clamping) force and
//     pressure, and transient limits of twice the quasi-static values (Table A.2 states the
//     factor 2 per region); transient contact with the skull, forehead and face is not
//     permitted at all (factor 0 below).
// The figures below are the body-region values of Table A.2 (force, spring constant) and
// Table A.3 (effective mass) as published in ISO/TS 15066:2016 and widely reproduced in the
// literature (e.g. Behrens et al., Frontiers in Robotics and AI 8:667818, 2022, which
// discusses their origin). The pressure is the most restrictive of the region's specific
// areas in Table A.2 (e.g. "chest" = sternum 120 N/cm^2), so one figure per region is
// conservative for any point of it.
//
// Pressure needs a contact area, which depends on the robot's surface at the contact: the
// scenario gives it (contact_area_cm2, HumanBody below); the default 1 cm^2 is the area of
// a sharp edge and yields the worst case for a given force.
#pragma once

#include <array>
#include <cstring>

namespace momenta::sil {

enum class BodyRegion : unsigned char {
  kSkullForehead = 0,
  kFace,
  kNeck,
  kBackShoulders,
  kChest,
  kAbdomen,
  kPelvis,
  kUpperArmElbow,
  kLowerArmWrist,
  kHandFinger,
  kThighKnee,
  kLowerLeg,
};
inline constexpr int kBodyRegionCount = 12;

struct BodyRegionData {
  const char* name;                  // scenario-file name
  double effective_mass_kg;          // Table A.3
  double spring_N_per_mm;            // Table A.2, effective spring constant K_H
  double max_force_quasi_static_N;   // Table A.2, maximum permissible force, quasi-static
  double transient_factor;           // transient limit = factor * quasi-static (0: not permitted)
  double max_pressure_quasi_static_N_per_cm2;  // Table A.2, most restrictive area of the region
};

inline constexpr std::array<BodyRegionData, kBodyRegionCount> kBodyRegions = {{
    {"skull_forehead", 4.4, 150.0, 130.0, 0.0, 110.0},  // temple 110, forehead 130
    {"face", 4.4, 75.0, 65.0, 0.0, 110.0},              // masticatory muscle
    {"neck", 1.2, 50.0, 150.0, 2.0, 140.0},             // neck muscle
    {"back_shoulders", 40.0, 35.0, 210.0, 2.0, 160.0},  // shoulder joint
    {"chest", 40.0, 25.0, 140.0, 2.0, 120.0},           // sternum
    {"abdomen", 40.0, 10.0, 110.0, 2.0, 140.0},         // abdominal muscle
    {"pelvis", 40.0, 25.0, 180.0, 2.0, 210.0},          // pelvic bone
    {"upper_arm_elbow", 3.0, 30.0, 150.0, 2.0, 190.0},  // deltoid muscle
    {"lower_arm_wrist", 2.0, 40.0, 160.0, 2.0, 180.0},  // forearm muscle, arm nerve
    {"hand_finger", 0.6, 75.0, 140.0, 2.0, 190.0},      // back of the hand (non-dominant)
    {"thigh_knee", 75.0, 50.0, 220.0, 2.0, 220.0},      // kneecap
    {"lower_leg", 75.0, 60.0, 130.0, 2.0, 210.0},       // calf muscle
}};

inline const BodyRegionData& body_region_data(BodyRegion r) {
  return kBodyRegions[static_cast<unsigned>(r)];
}

// Region by scenario name; false when unknown.
inline bool body_region_from_name(const char* name, BodyRegion& out) {
  for (int i = 0; i < kBodyRegionCount; ++i) {
    if (std::strcmp(name, kBodyRegions[static_cast<unsigned>(i)].name) == 0) {
      out = static_cast<BodyRegion>(i);
      return true;
    }
  }
  return false;
}

// Peak force and pressure of one contact event against the region's limits. The transient
// phase is the first transient_window_s of the event (a stated convention: the standard
// distinguishes the phases by the body's freedom to recoil, not by a fixed time; 0.5 s is
// the split commonly used in measurement practice); everything later is quasi-static.
struct BodyRegionVerdict {
  double peak_force_transient_N = 0.0;
  double peak_force_quasi_static_N = 0.0;
  double peak_pressure_transient_N_per_cm2 = 0.0;
  double peak_pressure_quasi_static_N_per_cm2 = 0.0;
  double limit_force_transient_N = 0.0;  // 0 when transient contact is not permitted
  double limit_force_quasi_static_N = 0.0;
  double limit_pressure_transient_N_per_cm2 = 0.0;
  double limit_pressure_quasi_static_N_per_cm2 = 0.0;
  bool within_limits = true;
};

class BodyRegionMonitor {
 public:
  static constexpr double kTransientWindowS = 0.5;

  void reset(BodyRegion region, double contact_area_cm2) {
    const BodyRegionData& d = body_region_data(region);
    v_ = BodyRegionVerdict{};
    v_.limit_force_quasi_static_N = d.max_force_quasi_static_N;
    v_.limit_force_transient_N = d.transient_factor * d.max_force_quasi_static_N;
    v_.limit_pressure_quasi_static_N_per_cm2 = d.max_pressure_quasi_static_N_per_cm2;
    v_.limit_pressure_transient_N_per_cm2 = d.transient_factor * d.max_pressure_quasi_static_N_per_cm2;
    area_cm2_ = contact_area_cm2 > 0.0 ? contact_area_cm2 : 1.0;
    onset_s_ = -1.0;
  }

  // One sample of the contact force magnitude at time t (the event starts at the first
  // sample with force > 0).
  void sample(double t_s, double force_N) {
    if (!(force_N > 0.0)) return;
    if (onset_s_ < 0.0) onset_s_ = t_s;
    const double p = force_N / area_cm2_;
    if (t_s - onset_s_ < kTransientWindowS) {
      if (force_N > v_.peak_force_transient_N) v_.peak_force_transient_N = force_N;
      if (p > v_.peak_pressure_transient_N_per_cm2) v_.peak_pressure_transient_N_per_cm2 = p;
      // any contact at all with a region where transient contact is not permitted fails
      if (v_.limit_force_transient_N <= 0.0 || force_N > v_.limit_force_transient_N ||
          p > v_.limit_pressure_transient_N_per_cm2) {
        v_.within_limits = false;
      }
    } else {
      if (force_N > v_.peak_force_quasi_static_N) v_.peak_force_quasi_static_N = force_N;
      if (p > v_.peak_pressure_quasi_static_N_per_cm2) v_.peak_pressure_quasi_static_N_per_cm2 = p;
      if (force_N > v_.limit_force_quasi_static_N || p > v_.limit_pressure_quasi_static_N_per_cm2) {
        v_.within_limits = false;
      }
    }
  }
  const BodyRegionVerdict& verdict() const { return v_; }

 private:
  BodyRegionVerdict v_;
  double area_cm2_ = 1.0;
  double onset_s_ = -1.0;
};

}  // namespace momenta::sil
