// Binary collisions through the full time stepper (sim/simulation.hpp) with
// the spring-dashpot law of contact/normal_contact.hpp: spheres and
// spherocylinders head-on, side-on, end-on and axially offset; near-parallel
// rods (energy balance, no energy created); momentum balance of an oblique
// collision.
//
// Every expectation is a formula. A head-on collision is the damped
// oscillator m ddelta/dt^2 = -k delta - b ddelta/dt for the overlap, with m
// the effective mass of the contact point (lever s along each axis u, u
// normal to the contact normal n, I_perp the moment about u x n),
//   1/m = 1/m_i + 1/m_j + s_i^2 / I_perp,i + s_j^2 / I_perp,j,
// which ends after t = pi / sqrt(k/m - (b/2m)^2) with the normal velocity
// reversed and scaled by exp(-b t / 2m). For a pure translational collision
// (no lever arm) m is the reduced mass and these are e and
// t_c = sqrt(pi^2 + ln^2 e) sqrt(m/k). Kinematics (contact point, axis,
// angular velocity) are recomputed here from the state, independently of the
// engine's cached u and omega.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "contact/normal_contact.hpp"
#include "geometry/segment_distance.hpp"
#include "geometry/sheared_box.hpp"
#include "sim/simulation.hpp"
#include "system/particles.hpp"
#include "system/random.hpp"
#include "system/shape.hpp"

namespace rodflow {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBox = 20.0;  // box side: images never interact
constexpr double kMid = 0.5 * kBox;

// One particle as the test sets it up.
struct Body {
  double radius = 0.5;
  double h = 0.0;  // half length of the cylinder, R (Q - 1)
  Vec3 x = Vec3::Constant(kMid);
  Vec3 v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 ang_mom = Vec3::Zero();
};

double mass_of(const Body& b) { return shape::volume(b.radius, b.h); }
double reduced_mass(const Body& a, const Body& b) {
  return mass_of(a) * mass_of(b) / (mass_of(a) + mass_of(b));
}

// Orientation whose body z axis points along u.
Quat along(const Vec3& u) { return Quat::FromTwoVectors(Vec3::UnitZ(), u.normalized()); }

Particles make_particles(const std::vector<Body>& bodies) {
  Particles p;
  p.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const auto in = shape::inertia(b.radius, b.h);
    p.radius[i] = b.radius;
    p.half_length[i] = b.h;
    p.mass[i] = mass_of(b);
    p.inv_mass[i] = 1.0 / p.mass[i];
    p.i_par[i] = in.parallel;
    p.i_perp[i] = in.perpendicular;
    p.x[i] = b.x;
    p.v[i] = b.v;
    p.q[i] = b.q;
    p.ang_mom[i] = b.ang_mom;
  }
  return p;
}

Simulation make_simulation(const std::vector<Body>& bodies, double restitution, double m_ref,
                           ShapePath path) {
  const auto c = contact::NormalContactParams::from_restitution(1.0, restitution, m_ref);
  StepSettings s;
  s.dt = c.collision_time / 100.0;
  s.gamma_dot = 0.0;
  s.control = ShearControl::Volume;
  s.skin = 0.3;
  return Simulation(make_particles(bodies), geometry::ShearedBox{kBox, kBox, kBox, 0.0}, c, s,
                    path);
}

// Axis and angular velocity from q and L alone: u = q e_z,
// omega = R diag(1/I_perp, 1/I_perp, 1/I_par) R^T L.
Vec3 axis(const Particles& p, std::size_t i) { return p.q[i] * Vec3::UnitZ(); }
Vec3 spin(const Particles& p, std::size_t i, ShapePath path) {
  if (path == ShapePath::Sphere) return Vec3::Zero();
  const Mat3 rot = p.q[i].normalized().toRotationMatrix();
  const Vec3 inv_i(1.0 / p.i_perp[i], 1.0 / p.i_perp[i], 1.0 / p.i_par[i]);
  return rot * inv_i.asDiagonal() * rot.transpose() * p.ang_mom[i];
}

// Contact geometry of particles 0 and 1: signed overlap (negative: gap),
// unit normal from 1 to 0, lever arms from each centre to the contact point
// (midway through the overlap), normal relative velocity at that point.
struct Probe {
  double delta;
  Vec3 normal;
  Vec3 arm0, arm1;
  double s0, s1;  // axis parameters of the closest points
  double v_n;
};

Probe probe(const Simulation& sim) {
  const Particles& p = sim.particles();
  Vec3 r = p.x[0] - p.x[1];
  sim.box().minimum_image(r);
  const Vec3 u0 = axis(p, 0), u1 = axis(p, 1);
  const auto cp = geometry::closest_points(r, u0, p.half_length[0], u1, p.half_length[1]);
  const double dist = std::sqrt(cp.dist2);
  Probe out;
  out.delta = p.radius[0] + p.radius[1] - dist;
  out.normal = cp.d / dist;
  out.arm0 = cp.s * u0 - (p.radius[0] - 0.5 * out.delta) * out.normal;
  out.arm1 = cp.t * u1 + (p.radius[1] - 0.5 * out.delta) * out.normal;
  out.s0 = cp.s;
  out.s1 = cp.t;
  const Vec3 vc0 = p.v[0] + spin(p, 0, sim.path()).cross(out.arm0);
  const Vec3 vc1 = p.v[1] + spin(p, 1, sim.path()).cross(out.arm1);
  out.v_n = (vc0 - vc1).dot(out.normal);
  return out;
}

double total_energy(const Simulation& sim) { return sim.kinetic_energy() + sim.potential_energy(); }

// One collision followed step by step until the pair has separated.
struct Collision {
  double v_n_before = 0.0;           // normal relative velocity at the contact point, before
  double v_n_after = 0.0;            // ... and at the first step after separation
  double t_in = -1.0, t_out = -1.0;  // interpolated times where the overlap crosses 0
  int contacts = 0;                  // number of separate contact episodes
  double energy_before = 0.0, energy_after = 0.0;
  double kinetic_before = 0.0;
  double max_energy = 0.0;         // largest total energy seen, any step
  double max_kinetic_after = 0.0;  // largest kinetic energy once the first contact is over
  Vec3 l0_after = Vec3::Zero(), l1_after = Vec3::Zero();  // spin angular momenta
  Probe first_contact{};                                  // geometry at the first step in contact
  bool separated = false;                                 // no overlap at the end of the run
};

// Runs until the first contact has ended and then `tail` more steps (which
// catch any second contact of rotating rods); at most max_steps.
Collision run_collision(Simulation& sim, int max_steps, int tail = 0) {
  Collision c;
  const double dt = sim.settings().dt;
  Probe prev = probe(sim);
  c.v_n_before = prev.v_n;
  c.energy_before = total_energy(sim);
  c.kinetic_before = sim.kinetic_energy();
  c.max_energy = c.energy_before;
  int end_step = -1;
  for (int k = 1; k <= max_steps; ++k) {
    sim.step();
    const Probe now = probe(sim);
    const double e = total_energy(sim);
    c.max_energy = std::max(c.max_energy, e);
    if (now.delta > 0.0 && prev.delta <= 0.0) {
      ++c.contacts;
      if (c.contacts == 1) {
        c.t_in = dt * (k - 1 + -prev.delta / (now.delta - prev.delta));
        c.first_contact = now;
      }
    }
    if (now.delta <= 0.0 && prev.delta > 0.0 && c.contacts == 1 && c.t_out < 0.0) {
      c.t_out = dt * (k - 1 + prev.delta / (prev.delta - now.delta));
      c.v_n_after = now.v_n;
      end_step = k;
    }
    if (c.t_out >= 0.0) c.max_kinetic_after = std::max(c.max_kinetic_after, sim.kinetic_energy());
    prev = now;
    if (end_step >= 0 && k >= end_step + tail) break;
  }
  c.separated = prev.delta <= 0.0;
  c.energy_after = total_energy(sim);
  c.l0_after = sim.particles().ang_mom[0];
  c.l1_after = sim.particles().ang_mom[1];
  return c;
}

// Damped oscillator m x'' = -k x - b x' started at x = 0: half period and
// velocity ratio at the next zero crossing.
double oscillator_duration(double k, double b, double m) {
  return kPi / std::sqrt(k / m - b * b / (4.0 * m * m));
}
double oscillator_restitution(double k, double b, double m) {
  return std::exp(-b * oscillator_duration(k, b, m) / (2.0 * m));
}

// The collision time of docs/physics.md#damping-and-collision-time for restitution e and effective
// mass m (k = 1).
double formula_collision_time(double e, double m) {
  return std::sqrt(kPi * kPi + std::log(e) * std::log(e)) * std::sqrt(m / 1.0);
}

// Centre separation D at which the two bodies, with their current
// orientations and x_0 - x_1 = D dir + offset, just touch. The segment
// distance is convex in D (distance from a line to a convex set, the
// Minkowski difference of the axes); it is below R_0 + R_1 at D = 0 for every
// configuration used here, hence increasing through the root, and bisection
// finds it (200 halvings reach rounding).
double touching_distance(const Body& b0, const Body& b1, const Vec3& dir, const Vec3& offset) {
  const Vec3 u0 = b0.q * Vec3::UnitZ(), u1 = b1.q * Vec3::UnitZ();
  const double sum_r = b0.radius + b1.radius;
  const auto dist2 = [&](double d) {
    return geometry::closest_points(d * dir + offset, u0, b0.h, u1, b1.h).dist2;
  };
  double lo = 0.0, hi = sum_r + b0.h + b1.h + offset.norm() + 1.0;
  EXPECT_LT(dist2(lo), sum_r * sum_r) << "bodies do not overlap at D = 0";
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (dist2(mid) < sum_r * sum_r ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Puts the two bodies about the box centre with x_0 - x_1 = D dir + offset
// (dir a unit vector), approaching along dir with relative speed v_rel,
// centre of mass at rest. D is chosen so that contact begins `phase` of a
// step after step `lead`.
void approach(Body& b0, Body& b1, const Vec3& dir, double v_rel, double dt, double lead,
              double phase, const Vec3& offset = Vec3::Zero()) {
  const double sep = touching_distance(b0, b1, dir, offset) + v_rel * dt * (lead + phase);
  const double m0 = mass_of(b0), m1 = mass_of(b1);
  const Vec3 rel = sep * dir + offset;
  const Vec3 centre = Vec3::Constant(kMid);
  b0.x = centre + rel * (m1 / (m0 + m1));
  b1.x = centre - rel * (m0 / (m0 + m1));
  b0.v = -dir * (v_rel * m1 / (m0 + m1));
  b1.v = dir * (v_rel * m0 / (m0 + m1));
}

// Entry phases scanned: where the contact starts between two steps.
const std::vector<double> kPhases = {0.05, 0.2, 0.35, 0.5, 0.65, 0.8, 0.95};

// Steps per collision time. docs/physics.md's dt = t_c / 100, except for e = 0.3:
// the dashpot force is sampled once per step and switches on and off
// between steps, which shifts e by up to b dt / m_eff = -2 ln(e) dt / t_c
// depending on the entry phase (2.4 % at e = 0.3, dt = t_c / 100; see
// RestitutionErrorIsFirstOrderInTheTimeStep). At dt = t_c / 400 that bound
// is 0.6 %, inside the 1 % tolerance.
double steps_per_collision(double e) { return e < 0.5 ? 400.0 : 100.0; }

constexpr double kTolerance = 0.01;  // on e and t_c, relative

// Head-on collision of b0 and b1 along dir, which must be purely
// translational (no lever arm): restitution e and duration t_c of the
// formulas with the reduced mass, at every entry phase. Returns the largest
// spin angular momentum seen after the collision, for the caller to check.
double expect_head_on(Body b0, Body b1, const Vec3& dir, double e, double steps_per_tc,
                      ShapePath path, double tol_e, double tol_t) {
  const double m_eff = reduced_mass(b0, b1);
  const double t_c = formula_collision_time(e, m_eff);
  const double dt = t_c / steps_per_tc;
  const double v_rel = 0.1;
  double max_spin = 0.0;
  for (double phase : kPhases) {
    SCOPED_TRACE(testing::Message()
                 << "e = " << e << ", dt = t_c / " << steps_per_tc << ", entry phase " << phase);
    approach(b0, b1, dir, v_rel, dt, 5.0, phase);
    Simulation sim = make_simulation({b0, b1}, e, m_eff, path);
    sim.settings_mutable().dt = dt;
    const Collision c = run_collision(sim, static_cast<int>(3 * steps_per_tc));
    EXPECT_EQ(c.contacts, 1);
    EXPECT_TRUE(c.separated);
    EXPECT_NEAR(c.v_n_before, -v_rel, 1e-14);
    EXPECT_NEAR(-c.v_n_after / c.v_n_before, e, tol_e * e);
    EXPECT_NEAR(c.t_out - c.t_in, t_c, tol_t * t_c);
    max_spin = std::max({max_spin, c.l0_after.norm(), c.l1_after.norm()});
  }
  return max_spin;
}

// All four restitution coefficients of the issue, each at its time step.
// Returns the largest spin seen relative to the angular momentum scale
// m_eff v_rel (R + h) of a lever arm of the body size.
double expect_head_on_all(const Body& b0, const Body& b1, const Vec3& dir, ShapePath path) {
  double worst = 0.0;
  for (double e : {0.3, 0.5, 0.9, 1.0}) {
    const double spin =
        expect_head_on(b0, b1, dir, e, steps_per_collision(e), path, kTolerance, kTolerance);
    worst = std::max(worst, spin / (reduced_mass(b0, b1) * 0.1 * (b0.radius + b0.h)));
  }
  return worst;
}

// ---------------------------------------------------------------------------
// 1. Spheres.

TEST(SphereHeadOn, EqualSpheresGiveRestitutionAndCollisionTime) {
  const Body b0, b1;  // R = 0.5
  expect_head_on_all(b0, b1, Vec3::UnitX(), ShapePath::Sphere);
  // The general rod kernel with h = 0 must agree.
  expect_head_on_all(b0, b1, Vec3::UnitX(), ShapePath::Rod);
}

TEST(SphereHeadOn, UnequalSpheresUseTheirReducedMass) {
  Body b0, b1;
  b0.radius = 0.6;
  b1.radius = 0.35;
  // m_eff = m_0 m_1 / (m_0 + m_1), b and t_c from it; along an oblique axis.
  expect_head_on_all(b0, b1, Vec3(1.0, 2.0, -0.5).normalized(), ShapePath::Sphere);
}

// At dt = t_c / 100 the restitution error depends on where the contact
// starts and ends between steps; it is bounded by the dashpot impulse of one
// step, b dt / m_eff = -2 ln(e) dt / t_c relative, and halves with dt.
TEST(SphereHeadOn, RestitutionErrorIsFirstOrderInTheTimeStep) {
  const double e = 0.3;
  Body b0, b1;
  const double m_eff = reduced_mass(b0, b1);
  const double b = contact::NormalContactParams::from_restitution(1.0, e, m_eff).damping;
  const double t_c = formula_collision_time(e, m_eff);
  double previous_worst = 0.0;
  for (double steps : {100.0, 200.0, 400.0}) {
    const double dt = t_c / steps;
    double worst = 0.0;
    for (double phase : kPhases) {
      approach(b0, b1, Vec3::UnitX(), 0.1, dt, 5.0, phase);
      Simulation sim = make_simulation({b0, b1}, e, m_eff, ShapePath::Sphere);
      sim.settings_mutable().dt = dt;
      const Collision c = run_collision(sim, static_cast<int>(3 * steps));
      worst = std::max(worst, std::abs(-c.v_n_after / c.v_n_before / e - 1.0));
      // The duration error is second order in the dashpot sampling: 1 % holds.
      EXPECT_NEAR(c.t_out - c.t_in, t_c, kTolerance * t_c);
    }
    EXPECT_LE(worst, b * dt / m_eff) << "dt = t_c / " << steps;
    if (previous_worst > 0.0) {
      EXPECT_LT(worst, 0.6 * previous_worst) << "dt = t_c / " << steps;
    }
    previous_worst = worst;
  }
}

// ---------------------------------------------------------------------------
// 2, 3. Spherocylinders Q = 2 (R = 0.5, h = 0.5) in pure translational
// collisions: the contact point is on the line of centres, so they collide
// like spheres of the rods' mass, and no rotation is produced.

Body rod(double radius, double q, const Vec3& axis_direction) {
  Body b;
  b.radius = radius;
  b.h = shape::half_length(radius, q);
  b.q = along(axis_direction);
  return b;
}

TEST(RodHeadOn, SideOnParallelRodsCollideLikeSpheres) {
  // Axes along z, approach along x, centres aligned: contact at mid-length.
  const Body b0 = rod(0.5, 2.0, Vec3::UnitZ()), b1 = rod(0.5, 2.0, Vec3::UnitZ());
  EXPECT_LT(expect_head_on_all(b0, b1, Vec3::UnitX(), ShapePath::Rod), 1e-12);
  // Unequal rods, axes along y, approach along an axis in the x-z plane.
  const Body c0 = rod(0.55, 2.0, Vec3::UnitY()), c1 = rod(0.4, 2.0, -Vec3::UnitY());
  EXPECT_LT(expect_head_on_all(c0, c1, Vec3(3.0, 0.0, 4.0).normalized(), ShapePath::Rod), 1e-12);
}

TEST(RodHeadOn, EndOnCollinearRodsCollideLikeSpheres) {
  // Axes along the approach direction: the caps meet on the common axis.
  const Vec3 dir = Vec3(1.0, -1.0, 2.0).normalized();
  const Body b0 = rod(0.5, 2.0, dir), b1 = rod(0.5, 2.0, -dir);
  EXPECT_LT(expect_head_on_all(b0, b1, dir, ShapePath::Rod), 1e-12);
}

// ---------------------------------------------------------------------------
// 4. Parallel rods side by side, offset along their axes by `shift` < 2h.
//
// The contact point is the midpoint of the axial overlap, s_0 = shift / 2 on
// rod 0 and s_1 = -shift / 2 on rod 1: symmetric, but off both centres, so
// the contact force F n has a lever s_i u x n and exerts equal torques
// s_0 u x F n = s_1 u x (-F n) on both rods (the resultant of a uniform line
// load over the overlap; the pair's total angular momentum is conserved by
// the orbital part). So the rods do spin, and the normal velocity at the
// contact point rebounds as the oscillator with the contact-point mass
//   1/m_c = 1/m_0 + 1/m_1 + s_0^2 / I_perp + s_1^2 / I_perp,
// with b from the reduced mass: e_c = exp(-b t / 2 m_c), t = pi / omega_c.
// A small approach speed keeps the tilt during contact (proportional to it)
// negligible. The time step is four times finer than in the head-on tests:
// the sampled-dashpot error b dt / m_c (see steps_per_collision) is up to
// 1.7 times b dt / m_eff here, since m_c < m_eff.
TEST(RodOffset, AxiallyOffsetRodsReboundWithTheContactPointMass) {
  const double v_rel = 1e-3;
  for (double e : {0.3, 0.5, 0.9, 1.0}) {
    for (double shift : {0.25, 0.5, 0.9}) {
      Body b0 = rod(0.5, 2.0, Vec3::UnitZ()), b1 = rod(0.5, 2.0, Vec3::UnitZ());
      const double m_eff = reduced_mass(b0, b1);
      const double i_perp = shape::inertia(b0.radius, b0.h).perpendicular;
      const double lever = 0.5 * shift;
      const double m_c =
          1.0 / (1.0 / mass_of(b0) + 1.0 / mass_of(b1) + 2.0 * lever * lever / i_perp);
      const double b = contact::NormalContactParams::from_restitution(1.0, e, m_eff).damping;
      const double e_c = oscillator_restitution(1.0, b, m_c);
      const double t_contact = oscillator_duration(1.0, b, m_c);
      const double dt = formula_collision_time(e, m_eff) / (4.0 * steps_per_collision(e));
      for (double phase : kPhases) {
        SCOPED_TRACE(testing::Message()
                     << "e = " << e << ", shift " << shift << ", phase " << phase);
        approach(b0, b1, Vec3::UnitX(), v_rel, dt, 5.0, phase, Vec3(0.0, 0.0, -shift));
        Simulation sim = make_simulation({b0, b1}, e, m_eff, ShapePath::Rod);
        sim.settings_mutable().dt = dt;
        const Vec3 p0_before = mass_of(b0) * b0.v;
        const Collision c = run_collision(sim, static_cast<int>(12 * steps_per_collision(e)));
        ASSERT_EQ(c.contacts, 1);
        ASSERT_TRUE(c.separated);
        // Contact point at the midpoint of the overlap.
        EXPECT_NEAR(c.first_contact.s0, lever, 1e-9);
        EXPECT_NEAR(c.first_contact.s1, -lever, 1e-9);
        EXPECT_NEAR(c.v_n_before, -v_rel, 1e-15);
        EXPECT_NEAR(-c.v_n_after / c.v_n_before, e_c, kTolerance * e_c);
        EXPECT_NEAR(c.t_out - c.t_in, t_contact, kTolerance * t_contact);
        // Spins: both equal to lever u x (impulse on rod 0).
        const Vec3 impulse0 = mass_of(b0) * sim.particles().v[0] - p0_before;
        const Vec3 expected = lever * Vec3::UnitZ().cross(impulse0);
        EXPECT_LT((c.l0_after - expected).norm(), kTolerance * expected.norm());
        EXPECT_LT((c.l1_after - expected).norm(), kTolerance * expected.norm());
      }
    }
  }
}

// ---------------------------------------------------------------------------
// 5. Near-parallel rods side by side (the case where LAMMPS body rods gain
// energy). Rod 0 along z; rod 1 tilted by `angle` about `tilt_axis`, offset
// along z by `shift`; approach along x at v_rel = 0.1; dt = t_c / steps.
struct NearParallel {
  Vec3 tilt_axis;
  double angle;
  double shift;
};

Collision near_parallel_collision(const NearParallel& np, double e, double steps) {
  Body b0 = rod(0.5, 2.0, Vec3::UnitZ()), b1 = rod(0.5, 2.0, Vec3::UnitZ());
  b1.q = Quat(Eigen::AngleAxisd(np.angle, np.tilt_axis.normalized()));
  const double m_eff = reduced_mass(b0, b1);
  const double dt = formula_collision_time(e, m_eff) / steps;
  approach(b0, b1, Vec3::UnitX(), 0.1, dt, 5.0, 0.3, Vec3(0.0, 0.0, -np.shift));
  Simulation sim = make_simulation({b0, b1}, e, m_eff, ShapePath::Rod);
  sim.settings_mutable().dt = dt;
  // Three collision times after the first separation catch a second contact.
  Collision c = run_collision(sim, static_cast<int>(20 * steps), static_cast<int>(3 * steps));
  EXPECT_GE(c.contacts, 1);
  EXPECT_TRUE(c.separated);
  return c;
}

const std::vector<double> kNearParallelAngles = {1e-14, 1e-10, 1e-6, 1e-4, 1e-2, 0.05};

// Where the potential k delta^2 / 2 stays smooth along the path, velocity
// Verlet conserves energy to O((omega dt)^2) ~ 1e-4 at dt = t_c / 100:
// axes skewed about the approach direction (closest points at both
// centres, no torque), and exactly parallel rods (the midpoint seed keeps
// them parallel, with or without axial offset).
TEST(NearParallelRods, EnergyIsConservedWithoutDampingWhereTheContactIsSmooth) {
  std::vector<NearParallel> cases;
  for (double angle : kNearParallelAngles) cases.push_back({Vec3::UnitX(), angle, 0.0});
  cases.push_back({Vec3::UnitY(), 0.0, 0.5});
  cases.push_back({Vec3::UnitY(), 1e-14, 0.5});  // below kParallelSin2: parallel branch
  for (const auto& np : cases) {
    SCOPED_TRACE(testing::Message() << "angle " << np.angle << " about ("
                                    << np.tilt_axis.transpose() << "), shift " << np.shift);
    const Collision c = near_parallel_collision(np, 1.0, 100.0);
    EXPECT_NEAR(c.energy_after, c.energy_before, 1e-4 * c.energy_before);
    EXPECT_LE(c.max_energy, (1.0 + 1e-4) * c.energy_before);
  }
}

// Rods tilted in the plane of approach (or out of it with an axial offset)
// touch at an end; the torque turns them through parallel during the
// contact, and there the contact point jumps to the other end: delta is
// continuous but its gradient with respect to the relative angle is not
// (a kink |angle| h in the segment distance). Velocity Verlet is only first
// order across that kink: the energy error of the crossing step is of order
// |torque jump| x |rotation in one step|, with a sign set by where the
// crossing falls in the step. We check that the error is bounded by
// 0.03 (100 dt / t_c) -- three times the largest seen at t_c / 100 -- and
// shrinks with dt, as a first-order error must; a non-conservative force or
// the LAMMPS failure (kinetic energy tripled) would not.
TEST(NearParallelRods, EnergyErrorAtTheParallelKinkIsFirstOrder) {
  std::vector<NearParallel> cases;
  for (double angle : kNearParallelAngles) {
    if (angle < 1e-13) continue;  // stays parallel: no kink (previous test)
    for (double shift : {0.0, 0.5}) {
      cases.push_back({Vec3::UnitY(), angle, shift});
      cases.push_back({Vec3(1.0, 1.0, 0.0), angle, shift});
    }
    cases.push_back({Vec3::UnitX(), angle, 0.5});
  }
  for (double steps : {100.0, 1600.0}) {
    const double bound = 0.03 * 100.0 / steps;
    for (const auto& np : cases) {
      SCOPED_TRACE(testing::Message()
                   << "angle " << np.angle << " about (" << np.tilt_axis.transpose() << "), shift "
                   << np.shift << ", dt = t_c / " << steps);
      const Collision c = near_parallel_collision(np, 1.0, steps);
      EXPECT_NEAR(c.energy_after, c.energy_before, bound * c.energy_before);
      EXPECT_LE(c.max_energy, (1.0 + bound) * c.energy_before);
    }
  }
}

// With damping (e = 0.5) no near-parallel collision gains energy: the total
// energy ends lower and never rises above its start (beyond the 1e-4 of the
// integrator), and the kinetic energy after the first contact, second
// contacts included, never exceeds the kinetic energy before.
TEST(NearParallelRods, DampedCollisionNeverGainsEnergy) {
  std::vector<NearParallel> cases;
  for (double angle : {0.0, 1e-14, 1e-10, 1e-6, 1e-4, 1e-2, 0.05}) {
    for (double shift : {0.0, 0.5}) {
      for (const Vec3& axis_dir : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(1.0, 1.0, 0.0)}) {
        cases.push_back({axis_dir, angle, shift});
      }
    }
  }
  for (const auto& np : cases) {
    SCOPED_TRACE(testing::Message() << "angle " << np.angle << " about ("
                                    << np.tilt_axis.transpose() << "), shift " << np.shift);
    const Collision c = near_parallel_collision(np, 0.5, 100.0);
    EXPECT_LT(c.energy_after, c.energy_before);
    EXPECT_LE(c.max_energy, (1.0 + 1e-4) * c.energy_before);
    EXPECT_LE(c.max_kinetic_after, c.kinetic_before);
  }
}

// ---------------------------------------------------------------------------
// 6. Momentum balance of an oblique collision: random orientations, approach
// direction, transverse velocities and spins, unequal rods, e = 0.5. Forces
// are equal and opposite and act at one point, so the total linear momentum
// and the total angular momentum about the origin,
//   sum_i x_i x m_i v_i + L_i,
// are conserved by each kick and drift, up to round-off. The box is large
// and nothing crosses its boundary.
TEST(ObliqueCollision, LinearAndAngularMomentumAreConserved) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    Random rng(seed);
    Body b0 = rod(0.5, 2.0, Vec3::UnitZ()), b1 = rod(0.45, 1.6, Vec3::UnitZ());
    b0.q = rng.rotation();
    b1.q = rng.rotation();
    const double e = 0.5;
    const double m_eff = reduced_mass(b0, b1);
    const double dt = formula_collision_time(e, m_eff) / 100.0;
    approach(b0, b1, rng.unit_vector(), 0.1, dt, 5.0, 0.5);
    for (Body* b : {&b0, &b1}) {
      b->v += 0.02 * rng.unit_vector();
      b->ang_mom = rng.unit_vector() *
                   (0.02 * shape::inertia(b->radius, b->h).perpendicular / (b->radius + b->h));
    }
    Simulation sim = make_simulation({b0, b1}, e, m_eff, ShapePath::Rod);
    const auto momenta = [&](Vec3& p_tot, Vec3& l_tot, double& p_scale, double& l_scale) {
      const Particles& p = sim.particles();
      p_tot = l_tot = Vec3::Zero();
      p_scale = l_scale = 0.0;
      for (std::size_t i = 0; i < 2; ++i) {
        const Vec3 mv = p.mass[i] * p.v[i];
        const Vec3 orbital = p.x[i].cross(mv);
        p_tot += mv;
        l_tot += orbital + p.ang_mom[i];
        p_scale += mv.norm();
        l_scale += orbital.norm() + p.ang_mom[i].norm();
      }
    };
    Vec3 p0, l0;
    double p_scale, l_scale;
    momenta(p0, l0, p_scale, l_scale);
    double max_delta = 0.0, max_dp = 0.0, max_dl = 0.0;
    for (int k = 0; k < 1000; ++k) {
      sim.step();
      const Probe pr = probe(sim);
      max_delta = std::max(max_delta, pr.delta);
      Vec3 p, l;
      double ps, ls;
      momenta(p, l, ps, ls);
      max_dp = std::max(max_dp, (p - p0).norm());
      max_dl = std::max(max_dl, (l - l0).norm());
      // The engine's energies against an independent evaluation.
      const Particles& st = sim.particles();
      double kinetic = 0.0;
      for (std::size_t i = 0; i < 2; ++i) {
        kinetic += 0.5 * st.mass[i] * st.v[i].squaredNorm() +
                   0.5 * st.ang_mom[i].dot(spin(st, i, ShapePath::Rod));
      }
      EXPECT_NEAR(sim.kinetic_energy(), kinetic, 1e-12 * kinetic);
      const double potential = pr.delta > 0.0 ? 0.5 * pr.delta * pr.delta : 0.0;
      EXPECT_NEAR(sim.potential_energy(), potential, 1e-12 * kinetic);
    }
    ASSERT_GT(max_delta, 0.0) << "no collision happened";
    EXPECT_LE(max_dp, 1e-14 * p_scale);
    EXPECT_LE(max_dl, 1e-12 * l_scale);
  }
}

}  // namespace
}  // namespace rodflow
