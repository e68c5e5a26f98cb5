// The dashpot from each pair's reduced mass (run parameter damping_mass =
// pair, contact::PairDampingParams) against the one b of two mean particles
// (damping_mass = mean), in head-on binary collisions through the full time
// stepper (docs/physics.md#damping-and-collision-time).
//
// A head-on collision without lever arms is the damped oscillator
// m_ij x'' = -k x - b x' of the pair's reduced mass m_ij = m_i m_j / (m_i +
// m_j); it ends after t = pi / sqrt(k / m_ij - (b / 2 m_ij)^2) with the
// approach speed times exp(-b t / 2 m_ij). With "pair" b is that of e at
// m_ij, so every pair leaves with e; with "mean" b is that of e at the mean
// particles' m / 2, and a pair of other masses leaves with the oscillator's
// value at m_ij: lighter pairs below e, heavier ones above.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "contact/normal_contact.hpp"
#include "geometry/sheared_box.hpp"
#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"
#include "system/particles.hpp"
#include "system/shape.hpp"

namespace rodflow {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBox = 20.0;      // images never interact
constexpr double kE = 0.5;         // the default restitution
constexpr double kSteps = 1000.0;  // steps per collision time of the mean particles

// Two particles of radii r0, r1 and the shape of Q, side by side along x with
// parallel axes along z (rods: closest points at the middle of both, no
// lever arm), about to collide head-on at relative speed 0.1, centre of mass
// at rest; particle 0 at larger x, so that the normal n = +x.
Particles pair_of(double r0, double r1, double q, double gap) {
  Particles p;
  p.resize(2);
  const double radius[2] = {r0, r1};
  double mass[2];
  for (int i = 0; i < 2; ++i) {
    const double h = shape::half_length(radius[i], q);
    const auto in = shape::inertia(radius[i], h);
    p.radius[i] = radius[i];
    p.half_length[i] = h;
    mass[i] = shape::volume(radius[i], h);
    p.mass[i] = mass[i];
    p.inv_mass[i] = 1.0 / mass[i];
    p.i_par[i] = in.parallel;
    p.i_perp[i] = in.perpendicular;
    p.q[i] = Quat::Identity();
    p.ang_mom[i] = Vec3::Zero();
  }
  const double sep = r0 + r1 + gap, total = mass[0] + mass[1];
  const Vec3 centre = Vec3::Constant(0.5 * kBox);
  p.x[0] = centre + Vec3(sep * mass[1] / total, 0.0, 0.0);
  p.x[1] = centre - Vec3(sep * mass[0] / total, 0.0, 0.0);
  p.v[0] = Vec3(-0.1 * mass[1] / total, 0.0, 0.0);
  p.v[1] = Vec3(0.1 * mass[0] / total, 0.0, 0.0);
  return p;
}

// The run's normal law at Q (RunParams: k = 1, e, two mean particles).
contact::NormalContactParams mean_law(double q) {
  RunParams p;
  p.q = q;
  return contact_for(p);
}

struct Outcome {
  double restitution = 0.0;  // -v_n after / v_n before
  int contacts = 0;
  double spin = 0.0;  // largest |L| of either particle at the end
  Simulation sim;
};

// The collision of the pair with the run's law at Q, the pair damping on or
// off, followed until it has separated.
Outcome collide(double r0, double r1, double q, bool pair_damping) {
  const contact::NormalContactParams law = mean_law(q);
  StepSettings s;
  s.dt = law.collision_time / kSteps;
  s.gamma_dot = 0.0;
  s.control = ShearControl::Volume;
  s.skin = 0.3;
  const ShapePath path = q == 1.0 ? ShapePath::Sphere : ShapePath::Rod;
  // Contact begins 10.3 steps in (between two steps, as in a run).
  Outcome out{0.0, 0, 0.0,
              Simulation(pair_of(r0, r1, q, 0.1 * s.dt * 10.3),
                         geometry::ShearedBox{kBox, kBox, kBox, 0.0}, law, s, path)};
  Simulation& sim = out.sim;
  if (pair_damping) {
    RunParams p;
    p.q = q;
    p.damping_mass = DampingMass::Pair;
    sim.set_pair_damping(pair_damping_for(p));
  }
  const auto overlap = [&] {
    const Particles& pp = sim.particles();
    return pp.radius[0] + pp.radius[1] - std::abs(pp.x[0].x() - pp.x[1].x());
  };
  const auto v_n = [&] { return sim.particles().v[0].x() - sim.particles().v[1].x(); };
  const double before = v_n();
  double prev = overlap();
  for (int k = 0; k < 4 * static_cast<int>(kSteps); ++k) {
    sim.step();
    const double now = overlap();
    if (now > 0.0 && prev <= 0.0) ++out.contacts;
    if (now <= 0.0 && prev > 0.0) {  // separated: no force from here on
      out.restitution = -v_n() / before;
      break;
    }
    prev = now;
  }
  for (int i = 0; i < 2; ++i) out.spin = std::max(out.spin, sim.particles().ang_mom[i].norm());
  return out;
}

// The restitution of the oscillator of mass m with the dashpot b (k = 1).
double oscillator_restitution(double b, double m) {
  const double t = kPi / std::sqrt(1.0 / m - b * b / (4.0 * m * m));
  return std::exp(-b * t / (2.0 * m));
}

double reduced_mass(double r0, double r1, double q) {
  const double m0 = shape::volume(r0, shape::half_length(r0, q));
  const double m1 = shape::volume(r1, shape::half_length(r1, q));
  return m0 * m1 / (m0 + m1);
}

// The dashpot force acts from the first step in contact to the last: the
// restitution is exact to about b dt / m_ij = -2 ln(e) dt / t_c
// (test_collisions: RestitutionErrorIsFirstOrderInTheTimeStep), 0.14 % at
// dt = t_c / 1000; the tolerance is twice that.
constexpr double kTolerance = 2.0 * 2.0 * 0.6931471805599453 / kSteps;

void expect_unequal_pair(double r0, double r1, double q) {
  SCOPED_TRACE(::testing::Message() << "radii " << r0 << ", " << r1 << ", Q = " << q);
  const Outcome pair = collide(r0, r1, q, true);
  const Outcome mean = collide(r0, r1, q, false);
  for (const Outcome* o : {&pair, &mean}) {
    EXPECT_EQ(o->contacts, 1);
    EXPECT_LT(o->spin, 1e-12) << "head-on: no lever arm, no torque";
  }
  // "pair": the restitution e for this pair of unequal masses.
  EXPECT_NEAR(pair.restitution, kE, kTolerance * kE);
  // "mean": the oscillator of the pair's mass with the mean particles' b.
  const double m_ij = reduced_mass(r0, r1, q);
  const double b_mean = mean_law(q).damping;
  const double predicted = oscillator_restitution(b_mean, m_ij);
  std::printf(
      "radii %.2f, %.2f, Q = %g: m_ij %.5f (mean particles' m / 2 %.5f); e pair %.6f, mean %.6f "
      "(formula %.6f)\n",
      r0, r1, q, m_ij, 0.5 * shape::volume(0.5, shape::half_length(0.5, q)), pair.restitution,
      mean.restitution, predicted);
  EXPECT_NEAR(mean.restitution, predicted, kTolerance * predicted);
  // The difference is the formula's, and larger than the integrator's error.
  const double difference = predicted - kE;
  EXPECT_GT(std::abs(difference), 4.0 * kTolerance * kE);
  EXPECT_NEAR(mean.restitution - pair.restitution, difference, 2.0 * kTolerance * kE);
  // These pairs are lighter than two mean particles: "mean" damps them more.
  EXPECT_LT(m_ij, 0.5 * shape::volume(0.5, shape::half_length(0.5, q)));
  EXPECT_LT(mean.restitution, pair.restitution);
}

TEST(PairDamping, UnequalSpheresLeaveWithTheRestitution) { expect_unequal_pair(0.55, 0.45, 1.0); }

TEST(PairDamping, UnequalRodsLeaveWithTheRestitution) { expect_unequal_pair(0.55, 0.45, 2.0); }

// The polydispersity's extremes (radii 0.413 and 0.587 at p = 0.1): a heavy
// pair, with more mass than two mean particles, is damped less by "mean".
TEST(PairDamping, HeavyRodsAreDampedLessByTheMeanParticles) {
  const double q = 2.0;
  const Outcome pair = collide(0.587, 0.56, q, true);
  const Outcome mean = collide(0.587, 0.56, q, false);
  const double m_ij = reduced_mass(0.587, 0.56, q);
  ASSERT_GT(m_ij, 0.5 * shape::volume(0.5, shape::half_length(0.5, q)));
  const double predicted = oscillator_restitution(mean_law(q).damping, m_ij);
  EXPECT_NEAR(pair.restitution, kE, kTolerance * kE);
  EXPECT_NEAR(mean.restitution, predicted, kTolerance * predicted);
  EXPECT_GT(mean.restitution, pair.restitution);
}

// Two mean particles: b_ij is the one b bit for bit (m_ij = m / (1 + m / m)
// = m / 2 exactly), so both options give the same trajectory.
void expect_equal_pair_identical(double q) {
  SCOPED_TRACE(::testing::Message() << "Q = " << q);
  const Outcome pair = collide(0.5, 0.5, q, true);
  const Outcome mean = collide(0.5, 0.5, q, false);
  EXPECT_EQ(pair.contacts, 1);
  EXPECT_NEAR(pair.restitution, kE, kTolerance * kE);
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  EXPECT_EQ(std::memcmp(&pair.restitution, &mean.restitution, sizeof(double)), 0);
  const auto& a = pair.sim.particles();
  const auto& b = mean.sim.particles();
  EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.v.data(), b.v.data(), a.v.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(a.f.data(), b.f.data(), a.f.size() * sizeof(Vec3)), 0);
  // And the law's b itself.
  const double m = shape::volume(0.5, shape::half_length(0.5, q));
  const contact::PairDampingParams d = contact::PairDampingParams::from_restitution(kE, 0.5);
  const double b_pair =
      contact::PairDampingParams::damping<contact::ScalarOps>(m, m, 1.0, d.neg_two_ln_e, d.root);
  const double b_mean = mean_law(q).damping;
  // NOLINTNEXTLINE(bugprone-suspicious-memory-comparison): the same bits is the point
  EXPECT_EQ(std::memcmp(&b_pair, &b_mean, sizeof(double)), 0);
}

TEST(PairDamping, EqualSpheresGiveIdenticalResultsForBoth) { expect_equal_pair_identical(1.0); }

TEST(PairDamping, EqualRodsGiveIdenticalResultsForBoth) { expect_equal_pair_identical(2.0); }

// The pair law's b_ij is the formula at m_ij, and refuses e outside (0, 1].
TEST(PairDamping, DampingIsTheFormulaAtTheReducedMass) {
  const contact::PairDampingParams d = contact::PairDampingParams::from_restitution(kE, 0.5);
  EXPECT_TRUE(d.on);
  const double m0 = 0.7, m1 = 0.3, m_ij = m0 * m1 / (m0 + m1);
  const double b =
      contact::PairDampingParams::damping<contact::ScalarOps>(m0, m1, 1.0, d.neg_two_ln_e, d.root);
  EXPECT_NEAR(b, contact::NormalContactParams::from_restitution(1.0, kE, m_ij).damping, 1e-15);
  EXPECT_THROW(contact::PairDampingParams::from_restitution(0.0, 0.5), std::invalid_argument);
  EXPECT_THROW(contact::PairDampingParams::from_restitution(0.5, -1.0), std::invalid_argument);
  RunParams mean;
  EXPECT_FALSE(pair_damping_for(mean).on) << "the default: one b";
}

}  // namespace
}  // namespace rodflow
