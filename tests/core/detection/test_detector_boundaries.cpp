// CollisionDetector at its comparison boundaries, joint by joint, double and float: every
// level is "|r_j| >= its threshold" (collision_detector.h), so a residual exactly at the
// threshold counts as over and the next representable value towards 0 does not. The
// thresholds compared are the ones the header defines: γ_contact,j and γ_collision,j as given,
// the release levels hysteresis_ratio·γ (rounded once, as the header's products), the severity
// edges γ_collision,j·e. Each joint has its own thresholds (prime multiples), so a level read
// from the wrong joint or the wrong row, or a strict comparison, fails here.
#include <momenta/detection/collision_detector.h>
#include <momenta/robots/panda.h>

#include <cmath>
#include <cstdint>

#include <CppUTest/TestHarness.h>

namespace {
using Panda = momenta::robots::panda;
using momenta::CollisionDetector;
using momenta::ContactLevel;
using momenta::FaultWord;
using momenta::MotionPhase;
using momenta::Status;

template <class S>
struct Boundaries {
  using Detector = CollisionDetector<Panda, S>;
  using V = Panda::Vector<S>;

  static typename Detector::Params params() {
    typename Detector::Params p;
    for (int j = 0; j < Panda::kDof; ++j) {
      // contact 0.7, 1.1, 1.3, ... (·1/4 + offset: not powers of two), collision ~2.3x
      p.cruising.contact(j) = S(0.7f) + S(0.4f) * static_cast<S>(j);
      p.cruising.collision(j) = S(2.3f) * p.cruising.contact(j);
    }
    p.cruising.sigma_contact = S(1);
    p.cruising.sigma_collision = S(2);
    p.accelerating = p.cruising;
    p.hysteresis_ratio = S(0.8f);
    return p;
  }
  static S below(S x) { return std::nextafter(x, S(0)); }
  static V at(int joint, S value) {
    V r = V::Zero();
    r(joint) = value;
    return r;
  }
  static void update(Detector& d, const V& r) {
    FaultWord f;
    CHECK(d.update(r, MotionPhase::kCruising, f) == Status::kOk);
    CHECK_FALSE(f.any());
  }

  static void run() {
    const typename Detector::Params p = params();
    Detector d(p);
    for (int j = 0; j < Panda::kDof; ++j) {
      const std::uint32_t bit = 1u << static_cast<unsigned>(j);
      const S c = p.cruising.contact(j), k = p.cruising.collision(j);
      for (const S sign : {S(1), S(-1)}) {
        // plain contact threshold: at it -> contact (mask bit j), below -> nothing
        d.reset();
        update(d, at(j, sign * below(c)));
        CHECK_FALSE(d.output().detected);
        CHECK_EQUAL(0u, d.output().contact_joints);
        update(d, at(j, sign * c));
        CHECK(ContactLevel::kContact == d.output().level);
        CHECK_EQUAL(bit, d.output().contact_joints);
        CHECK_EQUAL(0u, d.output().collision_joints);
        CHECK_EQUAL(1, d.output().severity);
        // released below hysteresis_ratio·γ_contact, held at it
        const S held_c = p.hysteresis_ratio * c;
        update(d, at(j, sign * held_c));
        CHECK(ContactLevel::kContact == d.output().level);
        update(d, at(j, sign * below(held_c)));
        CHECK_FALSE(d.output().detected);

        // plain collision threshold: at it -> collision, below -> contact
        d.reset();
        update(d, at(j, sign * below(k)));
        CHECK(ContactLevel::kContact == d.output().level);
        CHECK_EQUAL(bit, d.output().contact_joints);
        CHECK_EQUAL(0u, d.output().collision_joints);
        update(d, at(j, sign * k));
        CHECK(ContactLevel::kCollision == d.output().level);
        CHECK_EQUAL(bit, d.output().collision_joints);
        const S held_k = p.hysteresis_ratio * k;
        update(d, at(j, sign * held_k));
        CHECK(ContactLevel::kCollision == d.output().level);
        update(d, at(j, sign * below(held_k)));
        CHECK(ContactLevel::kContact == d.output().level);  // held_k > γ_contact here

        // severity edges γ_collision·{1, 2, 4}: 1 + the number reached
        for (int e = 0; e < Detector::kMaxSeverity - 1; ++e) {
          const S edge = k * p.severity_ratio_edges[static_cast<std::size_t>(e)];
          d.reset();
          update(d, at(j, sign * edge));
          CHECK_EQUAL(2 + e, d.output().severity);
          update(d, at(j, sign * below(edge)));
          CHECK_EQUAL(1 + e, d.output().severity);
        }
      }
    }
    // every joint over at once: the masks are the union; the other joints below do not
    // count (a joint exactly at its threshold next to joints just below)
    d.reset();
    V r;
    for (int j = 0; j < Panda::kDof; ++j) r(j) = j % 2 == 0 ? p.cruising.contact(j) : below(p.cruising.contact(j));
    update(d, r);
    CHECK_EQUAL(0x55u, d.output().contact_joints);
  }
};
}  // namespace

TEST_GROUP(DetectorBoundaries){};

TEST(DetectorBoundaries, EveryLevelOfEveryJointCountsAtItsThresholdNotBelowDouble) { Boundaries<double>::run(); }

TEST(DetectorBoundaries, EveryLevelOfEveryJointCountsAtItsThresholdNotBelowFloat) { Boundaries<float>::run(); }
