// momenta-sil — Monte-Carlo quality report (quality.h has the draws and the definitions).
#include <momenta/sim/runner/calibrate.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/quality.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/staging_cleanup.h>
#include <momenta/sim/runner/text_format.h>

#ifdef MOMENTA_SIL_EXTRA_ROBOT  // a runner built for a URDF robot, and only for it (robots.cpp, robot_variant.h)
#include MOMENTA_SIL_EXTRA_ROBOT_HEADER
#elif defined(MOMENTA_SIL_PLANAR2R_ONLY)  // the sanitizer build's runner (run.cpp, tests/sanitize)
#include <momenta/robots/planar2r.h>
#else
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#endif

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include <unistd.h>

namespace momenta::sil_runner {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// the report's tables: 4 significant digits unless a call names its format (text_format.h)
std::string fmt(double v, const char* f = "%.4g") { return text::fmt(v, f); }

// Reproducible random numbers (std distributions differ between library versions).
class Rng {
 public:
  explicit Rng(unsigned long long seed) : s_(seed) {}
  unsigned long long next() {  // splitmix64
    unsigned long long z = (s_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double log_uniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform() * n)); }

 private:
  unsigned long long s_;
};

unsigned long long draw_seed(unsigned long long master, int k) {
  Rng r(master * 0x100000001B3ULL + static_cast<unsigned long long>(k) + 1);
  return r.next();
}

Eigen::Matrix3d to_matrix(const double R[3][3]) {
  Eigen::Matrix3d M;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) M(a, b) = R[a][b];
  return M;
}

// The joint_sinusoid reference at t (run.cpp's Reference for that type).
std::vector<double> sinusoid_at(const TrajectorySpec& t, double time) {
  std::vector<double> q = t.q0;
  for (std::size_t j = 0; j < q.size(); ++j) {
    q[j] += t.amplitude_rad[j] * std::sin(2.0 * kPi / t.period_s[j] * time + t.phase_rad[j]);
  }
  return q;
}

// The window after the force ends in which the runner still attributes flags to the event
// (run.h ContactEvent: 5 / K_I + 0.1 s).
double episode_window_s(const Scenario& s) { return 5.0 / s.detector.residual_gain_per_s + 0.1; }

// Draw k: geometry needs the robot's collision primitives and kinematics.
template <class Robot>
bool make_draw(const Scenario& base, int k, unsigned long long master, QualityDraw& d, std::string& error) {
  using V = typename Robot::template Vector<double>;
  d.index = k;
  d.seed = draw_seed(master, k);
  Rng rng(d.seed);
  // motion speed, plant and sensors (a stream of their own: draw_plant)
  const PlantDraw pd = draw_plant(d.seed ^ 0x5DEECE66DULL, base.trajectory.type == TrajectoryType::kJointSinusoid);
  d.speed_factor = pd.speed_factor;
  d.mass_scale = pd.mass_scale;
  d.friction = pd.friction;
  d.noise_counts = pd.noise_counts;
  d.sensor_seed = pd.sensor_seed;
  // force
  d.magnitude_N = rng.log_uniform(3.0, 150.0);
  d.duration_s = rng.log_uniform(0.05, 0.4);
  const double first = base.detector.ignore_before_s + 0.5;
  const double last = base.duration_s - d.duration_s - episode_window_s(base) - 0.2;
  if (!(last > first)) {
    error = base.file + ": duration_s too short for a contact after ignore_before_s + 0.5 s and its episode window";
    return false;
  }
  d.t0_s = rng.uniform(first, last);
  // link and point: a moving body uniformly, then one of its primitives
  std::vector<int> bodies;
  for (const auto& c : Robot::kCollision) {
    if (c.body >= 0 && std::find(bodies.begin(), bodies.end(), c.body) == bodies.end()) bodies.push_back(c.body);
  }
  if (bodies.empty()) {
    error = "robot " + base.robot + " has no collision primitives on moving bodies";
    return false;
  }
  const int body = bodies[static_cast<std::size_t>(rng.index(static_cast<int>(bodies.size())))];
  std::vector<const CollisionPrimitive*> prims;
  for (const auto& c : Robot::kCollision) {
    if (c.body == body) prims.push_back(&c);
  }
  const CollisionPrimitive& p = *prims[static_cast<std::size_t>(rng.index(static_cast<int>(prims.size())))];
  // point on the surface and the inward normal, in the shape frame
  Eigen::Vector3d x, n_out;
  const double phi = rng.uniform(0.0, 2.0 * kPi);
  if (p.type == ShapeType::kCylinder || p.type == ShapeType::kCapsule) {
    // lateral surface (the caps of a link are where it meets the next one)
    const double r = p.dims[0], len = p.dims[1];
    const double z = rng.uniform(-0.5 * len, 0.5 * len);
    n_out = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    x = r * n_out + Eigen::Vector3d(0.0, 0.0, z);
  } else if (p.type == ShapeType::kSphere) {
    const double cz = rng.uniform(-1.0, 1.0), sz = std::sqrt(1.0 - cz * cz);
    n_out = Eigen::Vector3d(sz * std::cos(phi), sz * std::sin(phi), cz);
    x = p.dims[0] * n_out;
  } else {  // box: a face with probability ~ area, a point uniform on it
    const Eigen::Vector3d h(0.5 * p.dims[0], 0.5 * p.dims[1], 0.5 * p.dims[2]);
    const double areas[3] = {h(1) * h(2), h(0) * h(2), h(0) * h(1)};
    const double u = rng.uniform() * (areas[0] + areas[1] + areas[2]);
    const int axis = u < areas[0] ? 0 : (u < areas[0] + areas[1] ? 1 : 2);
    const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    for (int a = 0; a < 3; ++a) x(a) = rng.uniform(-h(a), h(a));
    x(axis) = sign * h(axis);
    n_out.setZero();
    n_out(axis) = sign;
  }
  // direction: uniform on the 45 deg cap around the inward normal
  const double cos_t = rng.uniform(std::cos(kPi / 4.0), 1.0), sin_t = std::sqrt(1.0 - cos_t * cos_t);
  const double psi = rng.uniform(0.0, 2.0 * kPi);
  const Eigen::Vector3d n_in = -n_out;
  const Eigen::Vector3d e1 = n_in.unitOrthogonal(), e2 = n_in.cross(e1);
  const Eigen::Vector3d d_shape = cos_t * n_in + sin_t * (std::cos(psi) * e1 + std::sin(psi) * e2);
  const Eigen::Matrix3d R_shape = to_matrix(p.pose.R);
  const Eigen::Vector3d p_shape(p.pose.p[0], p.pose.p[1], p.pose.p[2]);
  const Eigen::Vector3d x_body = R_shape * x + p_shape;
  const Eigen::Vector3d d_body = R_shape * d_shape;
  // link frame of the primitive (the plant places a scripted force in the link's frame)
  Eigen::Matrix3d R_off = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_off = Eigen::Vector3d::Zero();
  for (const auto& l : Robot::kLinks) {
    if (std::string(l.name) == p.link) {
      R_off = to_matrix(l.offset.R);
      p_off = Eigen::Vector3d(l.offset.p[0], l.offset.p[1], l.offset.p[2]);
    }
  }
  const Eigen::Vector3d x_link = R_off.transpose() * (x_body - p_off);
  d.link = p.link;
  d.body = body;
  d.point_in_link = {{x_link(0), x_link(1), x_link(2)}};
  // root frame at the reference pose of the onset (the motion with its speed factor)
  TrajectorySpec t = base.trajectory;
  for (double& T : t.period_s) T /= d.speed_factor;
  V q;
  const std::vector<double> qv = t.type == TrajectoryType::kJointSinusoid ? sinusoid_at(t, d.t0_s) : t.q0;
  for (int j = 0; j < Robot::kDof; ++j) q(j) = qv[static_cast<std::size_t>(j)];
  typename Robot::template BodyPoses<double> poses;
  Robot::forward_kinematics(q, poses);
  const Eigen::Vector3d d_root = poses[static_cast<std::size_t>(body)].R * d_body;
  d.direction_root = {{d_root(0), d_root(1), d_root(2)}};
  // analytic visibility and minimum delay: tau = J_p^T F (linear rows), first-order residual
  typename Robot::template Jacobian<double> J;
  Robot::point_jacobian(body, x_body, q, J);
  const V tau = J.template topRows<3>().transpose() * (d.magnitude_N * d_root);
  // body-region family: its own stream, so the draws above do not change with it
  {
    Rng rr(d.seed ^ 0xC2B2AE3D27D4EB4FULL);
    d.region = sil::kBodyRegions[static_cast<std::size_t>(rr.index(sil::kBodyRegionCount))].name;
    // reference joint velocity at t0 (d/dt of sinusoid_at; periods already / speed factor);
    // other paths: taken at rest (no impact)
    V qd = V::Zero();
    if (t.type == TrajectoryType::kJointSinusoid) {
      for (int j = 0; j < Robot::kDof; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const double w = 2.0 * kPi / t.period_s[jj];
        qd(j) = t.amplitude_rad[jj] * w * std::cos(w * d.t0_s + t.phase_rad[jj]);
      }
    }
    const Eigen::Vector3d v_point = J.template topRows<3>() * qd;
    // d_root pushes into the robot's surface: the region lies on the outside, at -d_root;
    // the robot approaches it with the velocity component along -d_root
    const double v_n = std::max(0.0, -v_point.dot(d_root));
    // effective mass of the robot at the point along d (Khatib): 1 / (u^T J_p M^-1 J_p^T u)
    typename Robot::template Matrix<double> M;
    Robot::mass_matrix(q, M);
    const Eigen::Matrix<double, Robot::kDof, 1> Ju = J.template topRows<3>().transpose() * d_root;
    const double inv_m = Ju.dot(M.ldlt().solve(Ju));
    // J_p^T d = 0: the joints cannot move the point along d (then v_n = 0 too); written as 0
    const double m_R = inv_m > 0.0 ? 1.0 / inv_m : 0.0;
    std::string why;
    if (!annex_a_impact(d.region, m_R, v_n, 1.0, d.impact, why)) {
      error = "draw " + std::to_string(k) + ": " + why;
      return false;
    }
  }
  const double K = base.detector.residual_gain_per_s;
  const double reach = 1.0 - std::exp(-K * d.duration_s);
  d.visibility = 0.0;
  d.min_delay_ms = -1.0;
  for (int j = 0; j < Robot::kDof; ++j) {
    const double g = base.detector.contact_Nm[static_cast<std::size_t>(j)];
    const double a = std::fabs(tau(j));
    d.visibility = std::max(d.visibility, a * reach / g);
    if (a > g) {
      const double td = -std::log(1.0 - g / a) / K * 1e3;
      if (td <= d.duration_s * 1e3 && (d.min_delay_ms < 0.0 || td < d.min_delay_ms)) d.min_delay_ms = td;
    }
  }
  return true;
}

}  // namespace

bool annex_a_impact(const std::string& region, double robot_effective_mass_kg, double speed_m_s,
                    double contact_area_cm2, RegionImpact& out, std::string& error) {
  out = RegionImpact{};
  sil::BodyRegion r = sil::BodyRegion::kHandFinger;
  if (!sil::body_region_from_name(region.c_str(), r)) {
    error = "body region '" + region + "' is not one of body_regions.h";
    return false;
  }
  if (!std::isfinite(robot_effective_mass_kg) || robot_effective_mass_kg < 0.0 || !std::isfinite(speed_m_s) ||
      speed_m_s < 0.0 || !(contact_area_cm2 > 0.0)) {
    error = "body region impact: effective mass and speed must be finite and >= 0, area > 0";
    return false;
  }
  const sil::BodyRegionData& b = sil::body_region_data(r);
  out.speed_m_s = speed_m_s;
  out.robot_effective_mass_kg = robot_effective_mass_kg;
  // mu = (1/m_R + 1/m_H)^-1 (m_R = 0: a massless part stores no energy)
  const double mu = robot_effective_mass_kg > 0.0
                        ? 1.0 / (1.0 / robot_effective_mass_kg + 1.0 / b.effective_mass_kg)
                        : 0.0;
  out.force_N = speed_m_s * std::sqrt(mu * b.spring_N_per_mm * 1e3);  // K_H in N/m
  out.pressure_N_per_cm2 = out.force_N / contact_area_cm2;
  sil::BodyRegionMonitor mon;
  mon.reset(r, contact_area_cm2);
  mon.sample(0.0, out.force_N);  // the peak, at the start of the event: transient phase
  out.limit_force_N = mon.verdict().limit_force_transient_N;
  out.limit_pressure_N_per_cm2 = mon.verdict().limit_pressure_transient_N_per_cm2;
  out.within_limits = mon.verdict().within_limits;
  return true;
}

PlantDraw draw_plant(unsigned long long seed, bool sinusoid) {
  Rng rng(seed);
  PlantDraw p;
  p.speed_factor = sinusoid ? rng.uniform(0.5, 1.5) : 1.0;
  p.mass_scale = rng.uniform(0.95, 1.05);
  p.friction = rng.uniform() < 0.5;
  p.noise_counts = rng.uniform(0.25, 1.0);
  p.sensor_seed = static_cast<unsigned>(rng.next() & 0x7fffffffULL);
  return p;
}

void apply_plant_draw(Scenario& s, const PlantDraw& p) {
  seed_draw(s, p.sensor_seed);
  s.sensors.encoder_noise_counts = p.noise_counts;
  s.plant.mass_scale = p.mass_scale;
  s.plant.friction = p.friction;
  if (s.trajectory.type == TrajectoryType::kJointSinusoid) {
    for (double& T : s.trajectory.period_s) T /= p.speed_factor;
  }
}

namespace {

bool make_draw_any(const Scenario& base, int k, unsigned long long master, QualityDraw& d, std::string& error) {
#ifdef MOMENTA_SIL_EXTRA_ROBOT
  if (base.robot_id == RobotId::kUrdf) return make_draw<robots::MOMENTA_SIL_EXTRA_ROBOT>(base, k, master, d, error);
#elif defined(MOMENTA_SIL_PLANAR2R_ONLY)
  if (base.robot_id == RobotId::kPlanar2r) return make_draw<robots::planar2r>(base, k, master, d, error);
#else
  switch (base.robot_id) {
    case RobotId::kPanda: return make_draw<robots::panda>(base, k, master, d, error);
    case RobotId::kUr5: return make_draw<robots::ur5>(base, k, master, d, error);
    case RobotId::kPlanar2r: return make_draw<robots::planar2r>(base, k, master, d, error);
    case RobotId::kUrdf: break;
  }
#endif
  error = "robot " + base.robot + " is not known to the quality report";
  return false;
}

// The draw applied to the base scenario (the plant block is what varies per draw).
Scenario apply_draw(const Scenario& base, const QualityDraw& d, VelocitySource estimator) {
  Scenario s = base;
  PlantDraw p;
  p.speed_factor = d.speed_factor;
  p.mass_scale = d.mass_scale;
  p.friction = d.friction;
  p.noise_counts = d.noise_counts;
  p.sensor_seed = d.sensor_seed;
  apply_plant_draw(s, p);
  ContactSpec c;
  c.type = ContactType::kForce;
  c.link = d.link;
  c.body = d.body;
  c.point_in_link = d.point_in_link;
  c.direction_mode = DirectionMode::kFixed;
  c.direction = d.direction_root;
  c.profile.shape = ProfileShape::kPulse;
  c.profile.t0_s = d.t0_s;
  c.profile.peak_N = d.magnitude_N;
  c.profile.duration_s = d.duration_s;
  s.contacts = {c};
  s.estimator.type = estimator;
  s.expect = ExpectSpec{};
  s.output.plots = false;
  s.output.trace_decimation = 1;
  return s;
}

// Energy-residual verdicts from the trace (sigma is a monitor in run.cpp: no detector
// output of its own): detection = the first rising edge of |sigma| >= threshold inside the
// contact episode (onset .. release + window), false positives = rising edges outside it
// after ignore_before_s.
class SigmaWatcher : public TraceSink {
 public:
  SigmaWatcher(double ignore_before_s, double window_s) : ignore_(ignore_before_s), window_(window_s) {}
  void columns(const std::vector<std::string>& names) override {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == "t_s") c_t_ = static_cast<int>(i);
      if (names[i] == "sigma_W") c_sigma_ = static_cast<int>(i);
      if (names[i] == "sigma_threshold_W") c_th_ = static_cast<int>(i);
      if (names[i] == "contact_active") c_active_ = static_cast<int>(i);
    }
  }
  void row(const std::vector<double>& v) override {
    if (c_sigma_ < 0 || c_t_ < 0 || c_active_ < 0) return;
    const double t = v[static_cast<std::size_t>(c_t_)];
    const bool active = v[static_cast<std::size_t>(c_active_)] > 0.5;
    const bool over = std::fabs(v[static_cast<std::size_t>(c_sigma_)]) >= v[static_cast<std::size_t>(c_th_)];
    if (active && t_onset_ < 0.0) t_onset_ = t;
    if (active) t_last_active_ = t;
    const bool in_episode = t_onset_ >= 0.0 && t - t_last_active_ <= window_;
    // a rising edge inside the episode: an alarm already raised before the onset (a false
    // positive still on) is not attributed to the contact
    if (in_episode && over && !was_over_ && t_detect_ < 0.0) t_detect_ = t;
    if (!in_episode && over && !was_over_ && t >= ignore_) ++false_positives_;
    was_over_ = over;
  }
  bool enabled() const { return c_sigma_ >= 0; }
  bool detected() const { return t_detect_ >= 0.0; }
  double delay_ms() const { return detected() ? 1e3 * (t_detect_ - t_onset_) : -1.0; }
  int false_positives() const { return false_positives_; }

 private:
  double ignore_, window_;
  int c_t_ = -1, c_sigma_ = -1, c_th_ = -1, c_active_ = -1;
  double t_onset_ = -1.0, t_last_active_ = -1e9, t_detect_ = -1.0;
  bool was_over_ = false;
  int false_positives_ = 0;
};

const std::array<VelocitySource, 2>& estimators() {
  static constexpr std::array<VelocitySource, 2> e = {{VelocitySource::kObserver, VelocitySource::kNumericalDifferentiation}};
  return e;
}

// The shard file's fields of one draw and of one run, listed once for the writer (draw_json,
// run_json) and the reader (parse_quality_shard), so the two cannot drift apart: f(key,
// member) in the file's order. Draw and Run are the structs, const for the writer.
template <class Draw, class F>
void draw_fields(Draw& d, F&& f) {
  MOMENTA_VISIT_MEMBERS(f, d, index, seed, link, body);
  f("point_in_link_m", d.point_in_link);
  MOMENTA_VISIT_MEMBERS(f, d, direction_root, magnitude_N, duration_s, t0_s, speed_factor, mass_scale, friction,
                        noise_counts, sensor_seed, visibility, min_delay_ms, region);
  f("impact_speed_m_s", d.impact.speed_m_s);
  f("robot_effective_mass_kg", d.impact.robot_effective_mass_kg);
  f("impact_force_N", d.impact.force_N);
  f("impact_pressure_N_per_cm2", d.impact.pressure_N_per_cm2);
  f("impact_limit_force_N", d.impact.limit_force_N);
  f("impact_limit_pressure_N_per_cm2", d.impact.limit_pressure_N_per_cm2);
  f("impact_within_limits", d.impact.within_limits);
}
template <class Run, class F>
void run_fields(Run& r, F&& f) {
  MOMENTA_VISIT_MEMBERS(f, r, estimator, detected, delay_ms, true_link, isolated_link, isolable_link, false_isolation,
                        false_positives, collision_free_s, peak_force_N, sigma_detected, sigma_delay_ms,
                        sigma_false_positives, wall_time_s, scripted_within_region_limits);
}

// One field into the shard file: a 64-bit seed as a decimal string (JSON readers may hold
// numbers as doubles, which cannot carry every 64-bit value).
template <class T>
void put_shard_field(json& j, const char* key, const T& v) {
  if constexpr (std::is_same_v<T, unsigned long long>) {
    j[key] = std::to_string(v);
  } else {
    j[key] = v;
  }
}

json draw_json(const QualityDraw& d) {
  json j;
  draw_fields(d, [&j](const char* key, const auto& v) { put_shard_field(j, key, v); });
  return j;
}

json run_json(const QualityRun& r) {
  json j;
  run_fields(r, [&j](const char* key, const auto& v) { put_shard_field(j, key, v); });
  return j;
}

// JSON readers for the shard file: every key required, a clear error naming it.
template <class T>
T need(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw std::runtime_error(where + ": '" + key + "' missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error(where + ": '" + key + "' has the wrong type");
  }
}

// One field of the shard file (put_shard_field's inverse).
template <class T>
void read_shard_field(const nlohmann::json& j, const char* key, const std::string& where, T& v) {
  if constexpr (std::is_same_v<T, unsigned long long>) {
    v = std::stoull(need<std::string>(j, key, where));
  } else {
    v = need<T>(j, key, where);
  }
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  // nearest-rank
  const auto i = static_cast<std::size_t>(std::max(1.0, std::ceil(p * static_cast<double>(v.size()))) - 1.0);
  return v[std::min(i, v.size() - 1)];
}

int bin_of(const std::vector<double>& edges, double x) {
  for (std::size_t i = 0; i + 1 < edges.size(); ++i) {
    if (x >= edges[i] && x < edges[i + 1]) return static_cast<int>(i);
  }
  return static_cast<int>(edges.size()) - 2;  // the last bin is open
}

}  // namespace

bool run_quality_shard(const QualityOptions& o, QualityShard& out, std::string& error, bool& input_error,
                       std::FILE* progress) {
  input_error = true;
  out = QualityShard{};
  if (o.runs < 1) {
    error = "--runs must be >= 1";
    return false;
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count) {
    error = "--shard i/n needs 0 <= i < n";
    return false;
  }
  Scenario base;
  std::vector<std::string> errors;
  if (!load_scenario(o.base_file, base, errors)) {
    for (const std::string& e : errors) error += (error.empty() ? "" : "\n") + e;
    return false;
  }
  if (!base.contacts.empty()) {
    error = o.base_file + ": contacts: the base scenario must be collision-free (the report draws the contacts)";
    return false;
  }
  if (!base.energy_residual.enabled) {
    error = o.base_file + ": energy_residual: required (the report compares momentum and energy residuals)";
    return false;
  }
  if (base.controller.type == ControllerType::kPositionLoop || base.plant.elastic) {
    error = o.base_file + ": a rigid, torque-controlled base is required (closed architecture / elastic joints not drawn)";
    return false;
  }
  if (!o.thresholds_file.empty()) {
    const RobotInfo* robot = find_robot(base.robot);
    std::string why;
    if (!read_thresholds_file(o.thresholds_file, *robot, base.detector.contact_Nm, base.detector.collision_Nm, why)) {
      error = "--thresholds: " + why;
      return false;
    }
    base.detector.thresholds_file = o.thresholds_file;
    // a calibration of a scenario with sigma carries its threshold too
    try {
      std::ifstream in(o.thresholds_file);
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, true, true);
      if (j.contains("scenarios") && !j["scenarios"].empty() && j["scenarios"][0].contains("energy_residual"))
        base.energy_residual.threshold_W = j["scenarios"][0]["energy_residual"]["threshold_W"].get<double>();
    } catch (const nlohmann::json::exception& e) {
      error = "--thresholds: " + o.thresholds_file + ": " + e.what();
      return false;
    }
  }
  input_error = false;
  out.runs_total = o.runs;
  out.shard_index = o.shard_index;
  out.shard_count = o.shard_count;
  out.master_seed = o.master_seed;
  out.base_file = o.base_file;
  out.contact_Nm = base.detector.contact_Nm;
  out.sigma_threshold_W = base.energy_residual.threshold_W;
  int done = 0;
  const int mine = (o.runs - o.shard_index + o.shard_count - 1) / o.shard_count;
  for (int k = o.shard_index; k < o.runs; k += o.shard_count) {
    QualityRecord rec;
    if (!make_draw_any(base, k, o.master_seed, rec.draw, error)) {
      input_error = true;
      return false;
    }
    for (const VelocitySource source : estimators()) {
      const std::string est = name_of(source);
      const Scenario s = apply_draw(base, rec.draw, source);
      SigmaWatcher sigma(s.detector.ignore_before_s, episode_window_s(s));
      RunResult r;
      if (!run_scenario(s, &sigma, r, error)) {
        error = "draw " + std::to_string(k) + " (" + est + "): " + error;
        return false;
      }
      QualityRun q;
      q.estimator = est;
      if (!r.events.empty()) {  // the draw's one contact event
        MOMENTA_COPY_MEMBERS(q, r.events.front(), detected, delay_ms, true_link, isolated_link, isolable_link,
                             false_isolation, peak_force_N);
      }
      {
        sil::BodyRegion br = sil::BodyRegion::kHandFinger;
        if (!sil::body_region_from_name(rec.draw.region.c_str(), br)) {
          error = "draw " + std::to_string(k) + ": body region " + rec.draw.region + " unknown";
          return false;
        }
        sil::BodyRegionMonitor mon;
        mon.reset(br, 1.0);
        mon.sample(0.0, q.peak_force_N);
        q.scripted_within_region_limits = mon.verdict().within_limits;
      }
      q.false_positives = r.false_positives;
      q.collision_free_s = r.collision_free_s;
      q.sigma_detected = sigma.detected();
      q.sigma_delay_ms = sigma.delay_ms();
      q.sigma_false_positives = sigma.false_positives();
      q.wall_time_s = r.wall_time_s;
      rec.runs.push_back(q);
    }
    out.records.push_back(rec);
    ++done;
    if (progress != nullptr && (done % 5 == 0 || done == mine)) {
      std::fprintf(progress, "quality: shard %d/%d: %d/%d draws\n", o.shard_index, o.shard_count, done, mine);
      std::fflush(progress);
    }
  }
  return true;
}

namespace {

// The settings every shard of one sweep shares (merge_quality_shards refuses shards whose
// settings differ), written the same in a shard file and in quality.json.
void put_sweep_settings(const QualityShard& s, json& j) {
  j["master_seed"] = std::to_string(s.master_seed);
  MOMENTA_JSON_MEMBERS(j, s, base_file, contact_Nm, sigma_threshold_W);
}

}  // namespace

std::string quality_shard_json(const QualityShard& s) {
  json j;
  j["format"] = "momenta-quality-shard/3";
  MOMENTA_JSON_MEMBERS(j, s, runs_total, shard_index, shard_count);
  put_sweep_settings(s, j);
  json recs = json::array();
  for (const QualityRecord& r : s.records) {
    json x;
    x["draw"] = draw_json(r.draw);
    json runs = json::array();
    for (const QualityRun& q : r.runs) runs.push_back(run_json(q));
    x["runs"] = runs;
    recs.push_back(x);
  }
  j["records"] = recs;
  return j.dump(1) + "\n";
}

bool parse_quality_shard(const std::string& text, const std::string& where, QualityShard& out, std::string& error) {
  out = QualityShard{};
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (need<std::string>(j, "format", where) != "momenta-quality-shard/3") {
      error = where + ": not a quality shard file (format)";
      return false;
    }
    out.runs_total = need<int>(j, "runs_total", where);
    out.shard_index = need<int>(j, "shard_index", where);
    out.shard_count = need<int>(j, "shard_count", where);
    out.master_seed = std::stoull(need<std::string>(j, "master_seed", where));
    out.base_file = need<std::string>(j, "base_file", where);
    out.contact_Nm = need<std::vector<double>>(j, "contact_Nm", where);
    out.sigma_threshold_W = need<double>(j, "sigma_threshold_W", where);
    const nlohmann::json& recs = j.at("records");
    for (std::size_t i = 0; i < recs.size(); ++i) {
      const std::string w = where + ": records[" + std::to_string(i) + "]";
      QualityRecord r;
      const nlohmann::json& d = recs[i].at("draw");
      draw_fields(r.draw, [&d, &w](const char* key, auto& v) { read_shard_field(d, key, w, v); });
      {
        sil::BodyRegion br = sil::BodyRegion::kHandFinger;
        if (!sil::body_region_from_name(r.draw.region.c_str(), br))
          throw std::runtime_error(w + ": 'region' " + r.draw.region + " is not a body region");
      }
      for (const nlohmann::json& x : recs[i].at("runs")) {
        QualityRun q;
        run_fields(q, [&x, &w](const char* key, auto& v) { read_shard_field(x, key, w, v); });
        r.runs.push_back(q);
      }
      out.records.push_back(r);
    }
  } catch (const nlohmann::json::exception& e) {
    error = where + ": " + e.what();
    return false;
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  return true;
}

bool merge_quality_shards(const std::vector<QualityShard>& shards, QualityShard& merged, std::string& error) {
  if (shards.empty()) {
    error = "--merge: no shard files";
    return false;
  }
  merged = shards.front();
  merged.records.clear();
  merged.shard_index = 0;
  merged.shard_count = 1;
  std::set<int> seen;
  for (const QualityShard& s : shards) {
    if (s.runs_total != merged.runs_total || s.master_seed != merged.master_seed || s.base_file != merged.base_file ||
        s.contact_Nm != merged.contact_Nm || s.sigma_threshold_W != merged.sigma_threshold_W) {
      error = "--merge: shard " + std::to_string(s.shard_index) + "/" + std::to_string(s.shard_count) +
              " is from another sweep (runs, seed, base scenario or thresholds differ)";
      return false;
    }
    for (const QualityRecord& r : s.records) {
      if (!seen.insert(r.draw.index).second) {
        error = "--merge: draw " + std::to_string(r.draw.index) + " appears in more than one shard";
        return false;
      }
      merged.records.push_back(r);
    }
  }
  std::sort(merged.records.begin(), merged.records.end(),
            [](const QualityRecord& a, const QualityRecord& b) { return a.draw.index < b.draw.index; });
  return true;
}

double poisson_upper95(int k, double hours) {
  if (!(hours > 0.0)) return -1.0;
  // one-sided 95 %: the lambda with P(X <= k | lambda) = 0.05, by bisection on the CDF
  double lo = 0.0, hi = 10.0 + 3.0 * k;
  hi = k + 10.0 + 10.0 * std::sqrt(k + 1.0);  // far above the bound (~ k + 1.645 sqrt(k))
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    // ln P(X <= k) = ln sum_i exp(-mid + i ln mid - ln i!), summed in log space (no underflow)
    double log_max = -1e300;
    std::vector<double> terms;
    for (int i = 0; i <= k; ++i) {
      terms.push_back(-mid + i * std::log(mid) - std::lgamma(i + 1.0));
      log_max = std::max(log_max, terms.back());
    }
    double sum = 0.0;
    for (double t : terms) sum += t - log_max > -700.0 ? std::exp(t - log_max) : 0.0;
    const double log_cdf = log_max + std::log(sum);
    (log_cdf > std::log(0.05) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) / hours;
}

QualityAggregate aggregate_quality(const QualityShard& s) {
  QualityAggregate a;
  a.draws = static_cast<int>(s.records.size());
  a.runs_total = s.runs_total;
  a.force_bin_edges_N = {0.0, 5.0, 10.0, 20.0, 40.0, 80.0, 1e9};
  a.delay_bin_edges_ms = {0.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 1e9};
  for (const VelocitySource source : estimators()) {
    const std::string est = name_of(source);
    for (const char* res : {"momentum", "energy"}) {
      DetectorAggregate d;
      d.name = std::string(res) + "/" + est;
      d.bin_events.assign(a.force_bin_edges_N.size() - 1, 0);
      d.bin_detected.assign(a.force_bin_edges_N.size() - 1, 0);
      d.delay_hist.assign(a.delay_bin_edges_ms.size() - 1, 0);
      const bool momentum = std::string(res) == "momentum";
      d.false_isolations = momentum ? 0 : -1;
      std::vector<double> excess;
      for (const QualityRecord& r : s.records) {
        for (const QualityRun& q : r.runs) {
          if (q.estimator != est) continue;
          const bool det = momentum ? q.detected : q.sigma_detected;
          const double delay = momentum ? q.delay_ms : q.sigma_delay_ms;
          const int fp = momentum ? q.false_positives : q.sigma_false_positives;
          const bool visible = r.draw.visibility >= 1.0;
          ++d.events;
          d.detected += det ? 1 : 0;
          d.visible += visible ? 1 : 0;
          d.visible_detected += visible && det ? 1 : 0;
          const int b = bin_of(a.force_bin_edges_N, r.draw.magnitude_N);
          ++d.bin_events[static_cast<std::size_t>(b)];
          d.bin_detected[static_cast<std::size_t>(b)] += det ? 1 : 0;
          if (det) {
            d.delays_ms.push_back(delay);
            ++d.delay_hist[static_cast<std::size_t>(bin_of(a.delay_bin_edges_ms, delay))];
            if (momentum && r.draw.min_delay_ms >= 0.0) excess.push_back(delay - r.draw.min_delay_ms);
          }
          if (momentum && q.false_isolation) ++d.false_isolations;
          if (momentum && det && q.isolable_link != "none") {
            ++d.isolable_detected;
            d.isolable_mismatch += q.isolated_link != q.isolable_link ? 1 : 0;
          }
          d.false_positives += fp;
          const double h = q.collision_free_s / 3600.0;
          d.collision_free_h += h;
          (r.draw.friction ? d.fp_friction : d.fp_no_friction) += fp;
          (r.draw.friction ? d.free_h_friction : d.free_h_no_friction) += h;
          if (momentum && est == "observer" && visible && !det) a.missed_visible.push_back(r.draw.index);
        }
      }
      d.delay_median_ms = percentile(d.delays_ms, 0.5);
      d.delay_p90_ms = percentile(d.delays_ms, 0.9);
      d.delay_max_ms = d.delays_ms.empty() ? -1.0 : *std::max_element(d.delays_ms.begin(), d.delays_ms.end());
      d.excess_delay_median_ms = percentile(excess, 0.5);
      d.excess_count = static_cast<int>(excess.size());
      a.detectors.push_back(d);
    }
  }
  // ISO/TS 15066 pass rate per body region (the Annex A impact of each draw) and overall
  RegionAggregate all;
  all.region = "all";
  for (const auto& b : sil::kBodyRegions) {
    RegionAggregate g;
    g.region = b.name;
    for (const QualityRecord& r : s.records) {
      if (r.draw.region != g.region) continue;
      for (RegionAggregate* x : {&g, &all}) {
        ++x->draws;
        const bool impact = r.draw.impact.speed_m_s > 0.0 && r.draw.impact.force_N > 0.0;
        x->impacts += impact ? 1 : 0;
        x->impacts_within += impact && r.draw.impact.within_limits ? 1 : 0;
        for (const QualityRun& q : r.runs) {
          if (q.estimator == "observer") x->scripted_within += q.scripted_within_region_limits ? 1 : 0;
        }
        x->max_impact_force_N = std::max(x->max_impact_force_N, r.draw.impact.force_N);
        const double ratio = r.draw.impact.limit_force_N > 0.0
                                 ? r.draw.impact.force_N / r.draw.impact.limit_force_N
                                 : (impact ? std::numeric_limits<double>::infinity() : 0.0);
        x->max_impact_ratio = std::max(x->max_impact_ratio, ratio);
      }
    }
    if (g.draws > 0) a.regions.push_back(g);
  }
  a.regions.push_back(all);
  return a;
}

std::string quality_json(const QualityShard& s, const QualityAggregate& a) {
  json j;
  j["format"] = "momenta-quality/1";
  MOMENTA_JSON_MEMBERS(j, s, runs_total);
  MOMENTA_JSON_MEMBERS(j, a, draws);
  put_sweep_settings(s, j);
  MOMENTA_JSON_MEMBERS(j, a, force_bin_edges_N, delay_bin_edges_ms);
  json dets = json::array();
  for (const DetectorAggregate& d : a.detectors) {
    json x;
    MOMENTA_JSON_MEMBERS(x, d, name, events, detected);
    x["detection_rate"] = d.events > 0 ? static_cast<double>(d.detected) / d.events : 0.0;
    x["visible_events"] = d.visible;
    MOMENTA_JSON_MEMBERS(x, d, visible_detected, bin_events, bin_detected);
    x["delay_histogram"] = d.delay_hist;
    MOMENTA_JSON_MEMBERS(x, d, delay_median_ms, delay_p90_ms, delay_max_ms, excess_delay_median_ms);
    MOMENTA_JSON_MEMBERS_OR_NULL(x, d, false_isolations);
    x["false_isolation_rate"] =
        d.false_isolations >= 0 && d.detected > 0 ? json(static_cast<double>(d.false_isolations) / d.detected)
                                                  : json(nullptr);
    MOMENTA_JSON_MEMBERS(x, d, isolable_detected);
    x["isolated_not_isolable"] = d.isolable_mismatch;
    MOMENTA_JSON_MEMBERS(x, d, false_positives, collision_free_h);
    x["false_positives_per_h"] = d.collision_free_h > 0.0 ? d.false_positives / d.collision_free_h : 0.0;
    x["false_positives_per_h_upper95"] = poisson_upper95(d.false_positives, d.collision_free_h);
    x["false_positives_friction"] = d.fp_friction;
    x["collision_free_h_friction"] = d.free_h_friction;
    x["false_positives_no_friction"] = d.fp_no_friction;
    x["collision_free_h_no_friction"] = d.free_h_no_friction;
    dets.push_back(x);
  }
  j["detectors"] = dets;
  j["missed_visible_draws_momentum_observer"] = a.missed_visible;
  json regs = json::array();
  for (const RegionAggregate& g : a.regions) {
    regs.push_back(json{{"region", g.region},
                        {"draws", g.draws},
                        {"impacts", g.impacts},
                        {"impacts_within_limits", g.impacts_within},
                        {"iso_pass_rate", g.draws > 0 ? json(g.pass_rate()) : json(nullptr)},
                        {"scripted_within_limits_observer", g.scripted_within},
                        {"max_impact_force_N", g.max_impact_force_N},
                        {"max_impact_over_transient_limit",
                         std::isfinite(g.max_impact_ratio) ? json(g.max_impact_ratio) : json("not permitted")}});
  }
  j["body_regions"] = regs;
  json recs = json::parse(quality_shard_json(s))["records"];
  j["records"] = recs;
  return j.dump(1) + "\n";
}

std::string quality_markdown(const QualityShard& s, const QualityAggregate& a) {
  std::ostringstream m;
  m << "# Momenta SIL quality report\n\n";
  m << a.draws << " of " << s.runs_total << " draws (master seed " << s.master_seed << ", base `" << s.base_file
    << "`); each draw is run with the velocity observer and with numerical differentiation; the energy residual "
       "sigma (threshold " << fmt(s.sigma_threshold_W) << " W) runs alongside the momentum residual in the same run.\n\n";
  m << "| detector | detected | visible detected | delay median / p90 / max [ms] | delay - analytic min, median [ms] | "
       "false isolations (vs true link) | isolated != isolable link | false positives | collision-free h | FP per h (95 % upper) |\n";
  m << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const DetectorAggregate& d : a.detectors) {
    m << "| " << d.name << " | " << d.detected << "/" << d.events << " | " << d.visible_detected << "/" << d.visible
      << " | " << (d.delays_ms.empty() ? std::string("-") : fmt(d.delay_median_ms) + " / " + fmt(d.delay_p90_ms) + " / " + fmt(d.delay_max_ms))
      << " | " << (d.excess_count > 0 ? fmt(d.excess_delay_median_ms) : std::string("-"))
      << " | " << (d.false_isolations >= 0 ? std::to_string(d.false_isolations) + "/" + std::to_string(d.detected) : std::string("n/a"))
      << " | " << (d.false_isolations >= 0 ? std::to_string(d.isolable_mismatch) + "/" + std::to_string(d.isolable_detected) : std::string("n/a"))
      << " | " << d.false_positives << " | " << fmt(d.collision_free_h, "%.4f") << " | "
      << fmt(d.collision_free_h > 0.0 ? d.false_positives / d.collision_free_h : 0.0) << " ("
      << fmt(poisson_upper95(d.false_positives, d.collision_free_h)) << ") |\n";
  }
  m << "\nvisible: the analytic residual peak max_j |tau_j| (1 - exp(-K_I D)) reaches the contact threshold "
       "(tau = J_p^T F at the reference pose of the onset); a miss of a visible event is a real miss. "
       "isolable link: the runner's (per event: the most distal joint whose true |tau_ext| reaches its contact "
       "threshold over the isolation window; a force on link k loads no joint beyond k); 'false isolations' is the "
       "runner's (isolated != the isolable link, != the touched link when nothing is isolable), the next column "
       "counts isolated != isolable link over the detections that have one.\n\n";
  m << "ISO/TS 15066 body regions (an extra family next to the scripted pulses, which the columns above keep): "
       "each draw also strikes a body region (uniform over body_regions.h's 12, own seed stream) at its point and "
       "direction with the reference motion at t0; the peak is the Annex A free-impact model F = v sqrt(mu K_H), "
       "mu = (1/m_R + 1/m_H)^-1 (m_R: robot effective mass at the point along the direction, m_H, K_H: Tables A.3 / "
       "A.2), pressure F / 1 cm^2 (sharp-edge worst case), against the region's transient limits (2x the "
       "quasi-static values of Table A.2; skull/forehead and face: no transient contact permitted). A draw whose "
       "point moves away from the region has no impact and passes. The quasi-static (clamping) phase is not "
       "drawn. 'scripted pulse within': the observer run's scripted peak force against the same limits.\n\n";
  m << "| region | draws | impacts | impacts within limits | ISO pass rate | scripted pulse within | max impact [N] | "
       "max impact / transient limit |\n|---|---|---|---|---|---|---|---|\n";
  for (const RegionAggregate& g : a.regions) {
    m << "| " << (g.region == "all" ? std::string("**all**") : g.region) << " | " << g.draws << " | " << g.impacts
      << " | " << g.impacts_within << "/" << g.impacts << " | "
      << (g.draws > 0 ? fmt(100.0 * g.pass_rate(), "%.1f") + " %" : std::string("-")) << " | " << g.scripted_within
      << "/" << g.draws << " | " << fmt(g.max_impact_force_N) << " | "
      << (std::isfinite(g.max_impact_ratio) ? fmt(g.max_impact_ratio) : std::string("not permitted")) << " |\n";
  }
  m << "\n";
  m << "Detection rate vs force magnitude:\n\n| force [N] |";
  for (const DetectorAggregate& d : a.detectors) m << " " << d.name << " |";
  m << "\n|---|";
  for (std::size_t i = 0; i < a.detectors.size(); ++i) m << "---|";
  m << "\n";
  for (std::size_t b = 0; b + 1 < a.force_bin_edges_N.size(); ++b) {
    m << "| " << fmt(a.force_bin_edges_N[b]) << "-" << (b + 2 == a.force_bin_edges_N.size() ? std::string("") : fmt(a.force_bin_edges_N[b + 1])) << " |";
    for (const DetectorAggregate& d : a.detectors) m << " " << d.bin_detected[b] << "/" << d.bin_events[b] << " |";
    m << "\n";
  }
  m << "\nFalse positives by model-error draw (momentum): ";
  for (const DetectorAggregate& d : a.detectors) {
    if (d.false_isolations < 0) continue;
    m << d.name << ": friction on " << d.fp_friction << " in " << fmt(d.free_h_friction, "%.4f") << " h, off "
      << d.fp_no_friction << " in " << fmt(d.free_h_no_friction, "%.4f") << " h; ";
  }
  m << "\n\nMisses of visible events (momentum/observer): ";
  if (a.missed_visible.empty()) m << "none";
  for (int k : a.missed_visible) {
    for (const QualityRecord& r : s.records) {
      if (r.draw.index != k) continue;
      m << "draw " << k << " (" << r.draw.link << ", " << fmt(r.draw.magnitude_N) << " N, " << fmt(r.draw.duration_s)
        << " s, visibility " << fmt(r.draw.visibility) << "); ";
    }
  }
  m << "\n\nPlots: `detection_rate_vs_force.png`, `delay_histogram.png`.\n";
  return m.str();
}

namespace {

std::string plot_data_and_script(const QualityAggregate& a, std::string& data) {
  std::ostringstream d;
  d << "# force_bin_centre";
  for (const DetectorAggregate& x : a.detectors) d << " " << x.name;
  d << "\n";
  for (std::size_t b = 0; b + 1 < a.force_bin_edges_N.size(); ++b) {
    const double lo = std::max(a.force_bin_edges_N[b], 2.0);
    const double hi = std::min(a.force_bin_edges_N[b + 1], 160.0);
    d << std::sqrt(lo * hi);
    for (const DetectorAggregate& x : a.detectors) {
      d << " " << (x.bin_events[b] > 0 ? fmt(static_cast<double>(x.bin_detected[b]) / x.bin_events[b]) : std::string("NaN"));
    }
    d << "\n";
  }
  d << "\n\n# delay_bin_index";
  for (const DetectorAggregate& x : a.detectors) d << " " << x.name;
  d << "\n";
  for (std::size_t b = 0; b + 1 < a.delay_bin_edges_ms.size(); ++b) {
    d << b;
    for (const DetectorAggregate& x : a.detectors) d << " " << x.delay_hist[b];
    d << "\n";
  }
  data = d.str();
  std::ostringstream g;
  g << "set terminal pngcairo size 900,560 noenhanced\nset datafile missing 'NaN'\n";
  g << "set output 'detection_rate_vs_force.png'\nset title 'Detection rate vs force magnitude'\n";
  g << "set logscale x\nset xlabel 'force [N] (bin centre)'\nset ylabel 'detected fraction'\nset yrange [0:1.05]\nset key bottom right\n";
  g << "plot ";
  for (std::size_t i = 0; i < a.detectors.size(); ++i) {
    g << (i ? ", " : "") << "'plot_data.dat' index 0 using 1:" << i + 2 << " with linespoints lw 2 title "
      << gnuplot_string_literal(a.detectors[i].name);
  }
  g << "\nunset logscale x\nset output 'delay_histogram.png'\nset title 'Detection delay (detected events)'\n";
  g << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8\nset yrange [0:*]\n";
  g << "set xlabel 'delay [ms]'\nset ylabel 'events'\nset key top right\nset xtics (";
  for (std::size_t b = 0; b + 1 < a.delay_bin_edges_ms.size(); ++b) {
    const std::string label = b + 2 == a.delay_bin_edges_ms.size() ? ">" + fmt(a.delay_bin_edges_ms[b])
                                                                     : fmt(a.delay_bin_edges_ms[b]) + "-" + fmt(a.delay_bin_edges_ms[b + 1]);
    g << (b ? ", " : "") << gnuplot_string_literal(label) << " " << b;
  }
  g << ")\nplot ";
  for (std::size_t i = 0; i < a.detectors.size(); ++i) {
    g << (i ? ", " : "") << "'plot_data.dat' index 1 using " << i + 2 << " title " << gnuplot_string_literal(a.detectors[i].name);
  }
  g << "\n";
  return g.str();
}

// Writes quality.json, quality.md and the plots into DIR (staged: a failed write leaves DIR
// as it was). A plot failure is not fatal (reported in `warning`).
bool write_report(const std::string& dir, const QualityShard& s, std::string& warning, std::string& error) {
  const QualityAggregate a = aggregate_quality(s);
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path stage = fs::path(dir) / (".staging-quality-" + std::to_string(::getpid()));
  // Removed on SIGINT/SIGTERM/SIGHUP too (staging_cleanup.h); forgotten on every return.
  struct Registration {
    int slot;
    ~Registration() { unregister_staging_dir(slot); }
  } const registration{register_staging_dir(stage.string())};
  fs::remove_all(stage, ec);
  fs::create_directories(stage, ec);
  if (ec) {
    error = stage.string() + ": cannot create: " + ec.message();
    return false;
  }
  std::string data;
  const std::string script = plot_data_and_script(a, data);
  std::vector<std::string> files = {"quality.json", "quality.md", "plot_data.dat", "plots.gp"};
  const std::vector<std::string> texts = {quality_json(s, a), quality_markdown(s, a), data, script};
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::ofstream f(stage / files[i], std::ios::trunc);
    f << texts[i];
    if (!f) {
      error = (stage / files[i]).string() + ": cannot write";
      fs::remove_all(stage, ec);
      return false;
    }
  }
  warning = run_gnuplot_script(stage.string(), "plots.gp");
  if (warning.empty()) {
    files.push_back("detection_rate_vs_force.png");
    files.push_back("delay_histogram.png");
  }
  // quality.json last: its presence means the report is complete
  std::rotate(files.begin(), files.begin() + 1, files.end());
  for (const std::string& f : files) {
    fs::rename(stage / f, fs::path(dir) / f, ec);
    if (ec) {
      error = (fs::path(dir) / f).string() + ": cannot move into place: " + ec.message();
      fs::remove_all(stage, ec);
      return false;
    }
  }
  fs::remove_all(stage, ec);
  return true;
}

int quality_usage(const std::string& why) {
  std::fprintf(stderr,
               "momenta-sil quality: %s\n"
               "usage: momenta-sil quality [--runs N] [--shard i/n] [--out DIR] [--seed S] [--base SCENARIO]\n"
               "                           [--thresholds FILE]\n"
               "       momenta-sil quality --merge DIR_OR_SHARD_FILE... --out DIR\n"
               "  N random collision draws (default 40) on the collision-free base scenario, each with the\n"
               "  observer and numerical differentiation, momentum and energy residual; writes DIR/quality.json,\n"
               "  DIR/quality.md, DIR/*.png. --shard i/n: only the i-th slice (0 <= i < n), writes DIR/shard-i.json.\n"
               "  --merge: combines shard files (or every shard-*.json of the given folders) into the report.\n",
               why.c_str());
  return 2;
}

}  // namespace

int quality_main(int argc, char** argv) {
  QualityOptions o;
  o.out_dir = "build/quality";
  bool sharded = false;
  std::vector<std::string> merge;
  bool merging = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](std::string& v) {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--runs") {
      if (!next(v)) return quality_usage("--runs needs a number");
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || n < 1 || n > 10000000) return quality_usage("--runs needs an integer >= 1, got " + v);
      o.runs = static_cast<int>(n);
    } else if (a == "--shard") {
      if (!next(v)) return quality_usage("--shard needs i/n");
      int si = -1, sn = -1;
      char tail = 0;
      if (std::sscanf(v.c_str(), "%d/%d%c", &si, &sn, &tail) != 2 || sn < 1 || si < 0 || si >= sn)
        return quality_usage("--shard needs i/n with 0 <= i < n, got " + v);
      o.shard_index = si;
      o.shard_count = sn;
      sharded = true;
    } else if (a == "--out") {
      if (!next(o.out_dir)) return quality_usage("--out needs a folder");
    } else if (a == "--seed") {
      if (!next(v)) return quality_usage("--seed needs a number");
      char* end = nullptr;
      o.master_seed = std::strtoull(v.c_str(), &end, 10);
      if (*end != '\0') return quality_usage("--seed needs an integer, got " + v);
    } else if (a == "--base") {
      if (!next(o.base_file)) return quality_usage("--base needs a scenario file");
    } else if (a == "--thresholds") {
      if (!next(o.thresholds_file)) return quality_usage("--thresholds needs a file");
    } else if (a == "--merge") {
      merging = true;
    } else if (a == "-h" || a == "--help") {
      quality_usage("help");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return quality_usage("unknown option " + a);
    } else if (merging) {
      merge.push_back(a);
    } else {
      return quality_usage("unexpected argument " + a);
    }
  }
  std::string error, warning;
  QualityShard report;
  if (merging) {
    if (merge.empty()) return quality_usage("--merge needs shard files or folders");
    std::vector<std::string> files;
    for (const std::string& m : merge) {
      if (fs::is_directory(m)) {
        std::vector<std::string> found;
        for (const auto& e : fs::directory_iterator(m)) {
          const std::string name = e.path().filename().string();
          if (name.rfind("shard-", 0) == 0 && e.path().extension() == ".json") found.push_back(e.path().string());
        }
        if (found.empty()) return quality_usage(m + ": no shard-*.json in this folder");
        std::sort(found.begin(), found.end());
        files.insert(files.end(), found.begin(), found.end());
      } else {
        files.push_back(m);
      }
    }
    std::vector<QualityShard> shards;
    for (const std::string& f : files) {
      std::ifstream in(f);
      if (!in) {
        std::fprintf(stderr, "momenta-sil quality: %s: cannot open\n", f.c_str());
        return 2;
      }
      std::ostringstream t;
      t << in.rdbuf();
      QualityShard s;
      if (!parse_quality_shard(t.str(), f, s, error)) {
        std::fprintf(stderr, "momenta-sil quality: %s\n", error.c_str());
        return 2;
      }
      shards.push_back(s);
    }
    if (!merge_quality_shards(shards, report, error)) {
      std::fprintf(stderr, "momenta-sil quality: %s\n", error.c_str());
      return 2;
    }
  } else {
    if (o.base_file.empty()) return quality_usage("--base SCENARIO is required (./momenta quality gives the default)");
    bool input_error = false;
    if (!run_quality_shard(o, report, error, input_error, stderr)) {
      std::fprintf(stderr, "momenta-sil quality: %s\nnothing was written\n", error.c_str());
      return input_error ? 2 : 3;
    }
    if (sharded) {
      const std::string path = (fs::path(o.out_dir) / ("shard-" + std::to_string(o.shard_index) + ".json")).string();
      if (!write_file_atomic(path, quality_shard_json(report), error)) {
        std::fprintf(stderr, "momenta-sil quality: %s\n", error.c_str());
        return 3;
      }
      std::printf("quality: shard %d/%d: %zu draws -> %s (combine with --merge %s)\n", o.shard_index, o.shard_count,
                  report.records.size(), path.c_str(), o.out_dir.c_str());
      return 0;
    }
  }
  if (!write_report(o.out_dir, report, warning, error)) {
    std::fprintf(stderr, "momenta-sil quality: %s\n", error.c_str());
    return 3;
  }
  if (!warning.empty()) std::fprintf(stderr, "momenta-sil quality: warning: plots not written: %s\n", warning.c_str());
  const QualityAggregate a = aggregate_quality(report);
  std::string md = quality_markdown(report, a);
  // the headline table: the first table of the report
  const std::size_t end = md.find("\nvisible:");
  // and the ISO/TS 15066 headline: the region table's header and its "all" row
  std::string iso;
  const std::size_t h = md.find("| region |"), all = md.find("| **all** |");
  if (h != std::string::npos && all != std::string::npos) {
    const std::size_t h_end = md.find('\n', md.find('\n', h) + 1), all_end = md.find('\n', all);
    iso = "\nISO/TS 15066 body-region family (Annex A impacts; per region in quality.md):\n" +
          md.substr(h, h_end + 1 - h) + md.substr(all, all_end + 1 - all);
  }
  std::printf("%s%s\nreport: %s/quality.md, %s/quality.json, plots %s/*.png\n", md.substr(0, end).c_str(),
              iso.c_str(), o.out_dir.c_str(), o.out_dir.c_str(), o.out_dir.c_str());
  return 0;
}

}  // namespace momenta::sil_runner
