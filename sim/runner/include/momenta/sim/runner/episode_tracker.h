// momenta-sil — the contact episodes of a run: what summary.json's events and the "expect"
// block are judged on (definitions: run.cpp header comment, tests/sil/SCENARIO_FORMAT.md
// "Per-event evidence").
//
// Per control cycle, in this order: contacts() (open/close episodes on the plant's contact
// reports, peak force, ISO/TS 15066 region verdicts, the contact point estimate), then
// detections() (the ideal residual on the true τ_ext, the detector's first flag and the
// isolation masks per episode; returns whether the sample lies inside an episode), then
// reactions() once the reaction manager has run. finish() writes the events into RunResult.
#pragma once

#include <momenta/sim/runner/isolable.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/suite_control.h>

#include <momenta/detection/collision_detector.h>
#include <momenta/detection/contact_point.h>
#include <momenta/sim/plant/body_regions.h>
#include <momenta/sim/plant/plant.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace momenta::sil_runner {

// One sample of an open episode's contact, after the contact-point estimate (the listeners
// of EpisodeTracker::on_contact_sample; the "methods" contact-force identification).
template <class Robot>
struct EpisodeContactSample {
  using V = typename Robot::template Vector<double>;
  int contact = 0;            // index into the scenario's contacts
  double peak_force_N = 0.0;  // the episode's running peak, this sample included
  const sil::ContactReport* report = nullptr;
  V r_tared = V::Zero();      // r minus the residual of the cycle before the contact
  V q_m = V::Zero();          // measured positions (the estimators' Jacobians)
  V q_true = V::Zero();       // the plant's (the true point in the body frame)
  bool momentum_residual = false;
  double t = 0.0;
};

template <class Robot>
class EpisodeTracker {
 public:
  using V = typename Robot::template Vector<double>;

  // window: an episode closes this long after its force ended (5/K_I + 0.1 s); n_iso: the
  // isolation window in samples; analytic: whether the analytic minimum is defined (not for a
  // closed architecture's current detection); threshold: the contact thresholds γ.
  EpisodeTracker(const Scenario& s, double T, long long n_iso, bool analytic, const V& threshold)
      : s_(s),
        T_(T),
        window_s_(5.0 / s.detector.residual_gain_per_s + 0.1),
        n_iso_(n_iso),
        analytic_(analytic),
        a_ideal_(std::exp(-s.detector.residual_gain_per_s * T)),
        threshold_(threshold),
        open_episode_(s.contacts.size(), -1) {}

  // Optional listeners (run.cpp forwards them to the extensions, extension.h): an episode
  // opened (its index in order of opening, its contact time); a sample of an open episode.
  std::function<void(int, double)> on_episode_opened;
  std::function<void(const EpisodeContactSample<Robot>&)> on_contact_sample;
  // The episodes open at the last detections() call (indices in order of opening).
  const std::vector<int>& open_episodes() const { return open_now_; }

  struct ContactsNow {
    double force_N = 0.0;  // sum over the contacts
    bool any_active = false;
  };

  // Contact episodes: open at the first force > 0, close W after the force ended. r: the
  // residual decided on; iso_body: this cycle's isolated body; momentum_residual: whether r
  // is the rigid momentum residual (the contact point needs r = J_pᵀ F).
  ContactsNow contacts(double t, const sil::Plant<Robot>& plant, const V& r, const V& q_m, int iso_body,
                       bool momentum_residual) {
    ContactsNow now;
    for (std::size_t c = 0; c < s_.contacts.size(); ++c) {
      const sil::ContactReport& rep = plant.contacts().report(static_cast<int>(c));
      now.force_N += rep.force_N;
      now.any_active = now.any_active || rep.active;
      if (rep.active && open_episode_[c] < 0) {
        Episode e;
        e.event.contact_index = static_cast<int>(c);
        e.event.true_link = Robot::kBodyLinkNames[static_cast<std::size_t>(rep.body)];
        e.event.t_contact_s = t;
        e.event.t_release_s = s_.duration_s;
        e.r_before = r_previous_cycle_;
        if (rep.body_region >= 0) {
          const auto region = static_cast<sil::BodyRegion>(rep.body_region);
          e.event.body_region = sil::body_region_data(region).name;
          e.iso.reset(region, s_.contacts[c].contact_area_cm2);
        }
        if (on_episode_opened) on_episode_opened(static_cast<int>(episodes_.size()), t);
        open_episode_[c] = static_cast<int>(episodes_.size());
        episodes_.push_back(e);
      }
      if (open_episode_[c] >= 0) {
        Episode& e = episodes_[static_cast<std::size_t>(open_episode_[c])];
        e.event.peak_force_N = std::max(e.event.peak_force_N, rep.force_N);
        if (!e.event.body_region.empty()) {
          e.iso.sample(t, rep.force_N);
          e.event.iso = e.iso.verdict();
          e.event.peak_pressure_N_per_cm2 = std::max(e.event.peak_pressure_N_per_cm2, rep.pressure_N_per_cm2);
        }
        if (rep.active && e.event.detected && rep.force_N >= e.event.peak_force_N)
          estimate_contact_point(e.event, plant, rep, V(r - e.r_before), q_m, iso_body, momentum_residual, t);
        if (on_contact_sample) {
          EpisodeContactSample<Robot> x;
          x.contact = static_cast<int>(c);
          x.peak_force_N = e.event.peak_force_N;
          x.report = &rep;
          x.r_tared = r - e.r_before;
          x.q_m = q_m;
          x.q_true = plant.q();
          x.momentum_residual = momentum_residual;
          x.t = t;
          on_contact_sample(x);
        }
        if (rep.active) {
          e.last_force_s = t;
          e.event.t_release_s = s_.duration_s;
        } else if (e.event.t_release_s >= s_.duration_s) {
          e.event.t_release_s = t;
        }
        if (!rep.active && t - e.last_force_s > window_s_) {
          e.open = false;
          open_episode_[c] = -1;
        }
      }
    }
    r_previous_cycle_ = r;
    contact_now_ = now.any_active;
    return now;
  }

  // The ideal residual at t_k (its input: the true τ_ext over (t_{k-1}, t_k]), then the
  // detector's verdict per open episode. Returns whether t_k lies inside an episode window.
  bool detections(long long k, double t, const V& tau_ext, const typename CollisionDetector<Robot>::Output& d,
                  bool intentional) {
    if (k > 0) {
      const V u = contact_prev_ ? V(0.5 * (tau_ext_prev_ + tau_ext)) : V(V::Zero());
      r_ideal_ = a_ideal_ * r_ideal_ + (1.0 - a_ideal_) * u;
    }
    tau_ext_prev_ = tau_ext;
    contact_prev_ = contact_now_;
    const bool ideal_over = over_threshold_mask<Robot::kDof>(r_ideal_, threshold_) != 0u;
    const std::uint32_t truth_over = over_threshold_mask<Robot::kDof>(tau_ext, threshold_);
    bool in_episode = false;
    open_now_.clear();
    for (Episode& e : episodes_) {
      if (e.open) {
        in_episode = true;
        open_now_.push_back(static_cast<int>(&e - episodes_.data()));
        if (d.detected && !e.event.detected) {
          e.event.detected = true;
          e.event.t_detect_s = t;
          e.event.delay_ms = 1e3 * (t - e.event.t_contact_s);
          e.k_detect = k;
          e.mask_at_detection = d.contact_joints;
          e.event.classification = intentional ? "intentional" : "collision";
          e.reaction_pending = true;  // filled after this cycle's reaction (reactions())
        }
        if (analytic_ && ideal_over && e.k_min_detect < 0) {
          // first sample over a threshold, then debounce_on - 1 more samples over it
          e.k_min_detect = k + (s_.detector.debounce_on_samples - 1);
          e.event.t_min_detect_s = static_cast<double>(e.k_min_detect) * T_;
          e.event.min_delay_ms = 1e3 * (e.event.t_min_detect_s - e.event.t_contact_s);
        }
      }
      if (e.k_detect >= 0 && k < e.k_detect + n_iso_) e.mask |= d.contact_joints;
      if (e.k_min_detect >= 0 && k >= e.k_min_detect && k < e.k_min_detect + n_iso_) e.truth_mask |= truth_over;
    }
    return in_episode;
  }

  // An episode's reaction: the strategy latched by the first manager event during the
  // episode from its detection on (an escalation counts), else the one already engaged.
  void reactions(const suite::ReactionPath<Robot>& reaction) {
    const std::uint32_t events = reaction.manager().state().event_count;
    for (Episode& e : episodes_) {
      if (e.reaction_pending) {
        e.reaction_pending = false;
        e.event.reaction = to_string(reaction.strategy());
        e.latch = events;
      } else if (e.open && e.event.detected && e.latch != kSettled && events != e.latch) {
        e.event.reaction = to_string(reaction.strategy());
        e.latch = kSettled;
      }
    }
  }

  // The events with their isolation verdicts, and the run's counts over them.
  void finish(RunResult& out) const {
    auto link_of = [](std::uint32_t mask) { return link_of_mask<Robot>(mask); };
    for (const Episode& e : episodes_) {
      ContactEvent ev = e.event;
      ev.isolated_link = ev.detected ? link_of(e.mask) : "none";
      ev.isolated_link_at_detection = ev.detected ? link_of(e.mask_at_detection) : "none";
      ev.isolable_link = e.k_min_detect >= 0 ? link_of(e.truth_mask) : "none";
      const bool isolable = e.k_min_detect >= 0 && e.truth_mask != 0u;
      ev.false_isolation_vs_true_link = ev.detected && ev.isolated_link != ev.true_link;
      ev.false_isolation_vs_isolable_link = ev.detected && isolable && ev.isolated_link != ev.isolable_link;
      ev.false_isolation = isolable ? ev.false_isolation_vs_isolable_link : ev.false_isolation_vs_true_link;
      out.false_isolations += ev.false_isolation ? 1 : 0;
      out.false_isolations_vs_true_link += ev.false_isolation_vs_true_link ? 1 : 0;
      out.detected_events += ev.detected ? 1 : 0;
      out.peak_contact_force_N = std::max(out.peak_contact_force_N, ev.peak_force_N);
      out.events.push_back(ev);
    }
  }

 private:
  static constexpr std::uint32_t kSettled = ~0u;
  struct Episode {
    ContactEvent event;
    long long k_detect = -1;      // detection sample of the detector
    long long k_min_detect = -1;  // analytic detection sample (ideal residual + debounce)
    std::uint32_t mask = 0;       // detector contact masks, OR over [k_detect, k_detect + n_iso)
    std::uint32_t mask_at_detection = 0;
    std::uint32_t truth_mask = 0;  // |tau_ext,j| >= threshold_j, OR over [k_min_detect, k_min_detect + n_iso)
    sil::BodyRegionMonitor iso;    // human body region contacts only
    bool open = true;
    double last_force_s = 0.0;
    V r_before = V::Zero();        // residual of the cycle before the contact (the tare)
    bool reaction_pending = false;  // detected this cycle: the reaction is read after the manager ran
    std::uint32_t latch = kSettled;  // manager event count at the detection (kSettled: none / settled)
  };

  // Contact point on the isolated link (core detection/contact_point.h), momentum residual only.
  void estimate_contact_point(ContactEvent& ev, const sil::Plant<Robot>& plant, const sil::ContactReport& rep,
                              const V& r_tared, const V& q_m, int body, bool momentum_residual, double t_s) {
    ev.contact_point_t_s = t_s;
    ev.contact_point_error_m = -1.0;
    if (!momentum_residual) {
      ev.contact_point_outcome = "not_momentum_residual";
      return;
    }
    FaultWord own;  // its refusals are reported in the event, not in the run's fault word
    contact_point_.estimate(r_tared, body, q_m, own);
    const ContactPointOutcome o = contact_point_.result().outcome;
    static constexpr const char* kNames[] = {"ok", "chain_too_short", "ill_conditioned", "no_force",
                                             "no_geometry", "misses_geometry", "invalid_input"};
    ev.contact_point_outcome = kNames[static_cast<int>(o)];
    if (o != ContactPointOutcome::kOk) return;
    if (body != rep.body) {
      ev.contact_point_outcome = "other_link";
      return;
    }
    // the true point in the true body frame (plant's kinematics at its true q)
    typename Robot::template BodyPoses<double> poses;
    Robot::forward_kinematics(plant.q(), poses);
    const auto& pose = poses[static_cast<std::size_t>(rep.body)];
    const Eigen::Vector3d truth = pose.R.transpose() * (rep.point_root_m - pose.p);
    ev.contact_point_error_m = (contact_point_.result().point_in_body - truth).norm();
  }

  const Scenario& s_;
  double T_;
  double window_s_;
  long long n_iso_;
  bool analytic_;
  double a_ideal_;
  V threshold_;
  std::vector<Episode> episodes_;
  std::vector<int> open_episode_;  // per contact: its open episode (-1: none)
  std::vector<int> open_now_;      // the episodes open at the last detections() call
  V r_previous_cycle_ = V::Zero();
  V r_ideal_ = V::Zero(), tau_ext_prev_ = V::Zero();
  bool contact_prev_ = false, contact_now_ = false;
  ContactPointEstimator<Robot> contact_point_;
};

}  // namespace momenta::sil_runner
