// Coulomb friction with a tangential spring (contact/tangential_contact.hpp,
// docs/physics.md#friction) through the full time stepper: a pressed pair
// dragged tangentially sticks, then slides at exactly mu_p F_n; oblique
// sphere collisions follow Walton's sticking and sliding regimes; no
// collision of two free bodies gains energy; a sticking pair turned rigidly
// keeps its tangential force; a spinning sphere pressed on another slows
// down at the rate of its friction torque; friction 0 is the frictionless
// engine.
//
// The expectations are formulas. Dragging at a constant tangential speed
// v_t (a sphere of huge inertia spinning against a fixed one, so that the
// geometry stays put) the spring stretches by v_t dt per force evaluation:
// after k evaluations |F_t| = k_t k v_t dt + gamma_t v_t, until that reaches
// mu_p F_n; then |F_t| = mu_p F_n and k_t |xi| = mu_p F_n - gamma_t v_t.
// A collision of two equal free spheres (mass m, radius R, I = 2/5 m R^2)
// that slides throughout changes the tangential velocity of the contact
// point by the tangential impulse mu_p J_n times 1/m + 1/m + 2 R^2 / I = 7/m,
// with J_n = (m/2)(1 + e_n) v_n: Delta v_t = (7/2) mu_p (1 + e_n) v_n
// (Walton 1993, the sliding branch); for small impact angles the contact
// sticks and the spring turns the tangential velocity back (e_t > 0).
// The Coulomb limit is mu_p max(F_n, 0), and the dashpot makes F_n
// attractive (negative) near the end of a contact, so the impulse that
// bounds friction is that of the repulsive part alone: m_eff (v_n + e_+ v_n),
// e_+ v_n the largest separation speed of the damped oscillator, reached
// where F_n = 0 (e_+ = 0.5503 for e = 0.5). The sliding branch is then
// Delta v_t = (7/2) mu_p (1 + e_+) v_n.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "contact/normal_contact.hpp"
#include "contact/tangential_contact.hpp"
#include "geometry/segment_distance.hpp"
#include "kernel/dispatch.hpp"
#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"
#include "support/prepared_packing.hpp"
#include "system/shape.hpp"

namespace rodflow {
namespace {

constexpr double kBox = 20.0;
constexpr double kMid = 0.5 * kBox;
constexpr double kKt = 2.0 / 7.0;  // tangential_stiffness default
constexpr double kXgt = 0.5;       // tangential_damping default

struct Body {
  double radius = 0.5;
  double h = 0.0;
  Vec3 x = Vec3::Constant(kMid);
  Vec3 v = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 omega = Vec3::Zero();  // space frame
  double heavy = 1.0;         // mass and inertia multiplied by this
  double heavy_spin = -1.0;   // inertia multiplied by this instead (< 0: by heavy)
};

Particles make_particles(const std::vector<Body>& bodies) {
  Particles p;
  p.resize(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Body& b = bodies[i];
    const auto in = shape::inertia(b.radius, b.h);
    p.radius[i] = b.radius;
    p.half_length[i] = b.h;
    p.mass[i] = shape::volume(b.radius, b.h) * b.heavy;
    p.inv_mass[i] = 1.0 / p.mass[i];
    const double spin = b.heavy_spin < 0.0 ? b.heavy : b.heavy_spin;
    p.i_par[i] = in.parallel * spin;
    p.i_perp[i] = in.perpendicular * spin;
    p.x[i] = b.x;
    p.v[i] = b.v;
    p.q[i] = b.q;
    // L = I omega in the space frame (u = q e_z the symmetry axis).
    const Vec3 u = b.q * Vec3::UnitZ();
    const double w_par = b.omega.dot(u);
    p.ang_mom[i] = p.i_par[i] * w_par * u + p.i_perp[i] * (b.omega - w_par * u);
  }
  return p;
}

// Two bodies, the normal law of restitution e for two spheres of radius
// 1/2, friction mu_p with the default k_t / k and x_gt, dt = t_c / n.
Simulation two_bodies(const std::vector<Body>& bodies, double e, double mu,
                      ForceBackend backend = ForceBackend::Reference, double steps_per_tc = 100.0) {
  const double m_ref = 0.5 * shape::volume(0.5, 0.0);
  const auto c = contact::NormalContactParams::from_restitution(1.0, e, m_ref);
  StepSettings s;
  s.dt = c.collision_time / steps_per_tc;
  s.control = ShearControl::Volume;
  // Spheres spin on their own path, rods on theirs.
  bool spheres = true;
  for (const Body& body : bodies) spheres = spheres && body.h == 0.0;
  Simulation sim(make_particles(bodies), geometry::ShearedBox{kBox, kBox, kBox, 0.0}, c, s,
                 spheres ? ShapePath::SpinningSphere : ShapePath::Rod);
  sim.set_force_backend(backend);
  sim.set_friction(contact::TangentialContactParams::from_ratios(mu, kKt, kXgt, c));
  return sim;
}

// Geometry of the contact of bodies 0 and 1 from the state alone.
struct Touch {
  double delta;  // overlap (negative: gap)
  Vec3 n;        // unit normal from 1 to 0
  Vec3 arm0, arm1;
};
Touch touch(const Simulation& sim) {
  const Particles& p = sim.particles();
  const Vec3 r = p.x[0] - p.x[1];
  const Vec3 u0 = p.q[0] * Vec3::UnitZ(), u1 = p.q[1] * Vec3::UnitZ();
  const auto cp = geometry::closest_points(r, u0, p.half_length[0], u1, p.half_length[1]);
  const double dist = std::sqrt(cp.dist2);
  Touch t;
  t.delta = p.radius[0] + p.radius[1] - dist;
  t.n = cp.d / dist;
  t.arm0 = cp.s * u0 - (p.radius[0] - 0.5 * t.delta) * t.n;
  t.arm1 = cp.t * u1 + (p.radius[1] - 0.5 * t.delta) * t.n;
  return t;
}
// Relative velocity of the two surfaces at the contact point.
Vec3 contact_velocity(const Simulation& sim, const Touch& t) {
  const Particles& p = sim.particles();
  return (p.v[0] + p.omega[0].cross(t.arm0)) - (p.v[1] + p.omega[1].cross(t.arm1));
}

std::vector<ForceBackend> backends() {
  std::vector<ForceBackend> out = {ForceBackend::Reference, ForceBackend::Scalar};
  if (kernel::available(kernel::Backend::Avx512)) out.push_back(ForceBackend::Avx512);
  return out;
}

// ---------------------------------------------------------------------------
// A pressed pair dragged tangentially: stick, then slide at mu_p F_n.
TEST(Friction, DraggedPairSticksThenSlidesAtExactlyMuFn) {
  constexpr double kDelta = 0.01, kVt = 1e-3, kMu = 0.3;
  const double arm = 0.5 - 0.5 * kDelta;
  for (ForceBackend backend : backends()) {
    SCOPED_TRACE(static_cast<int>(backend));
    Body top, bottom;
    top.x.y() += 1.0 - kDelta;  // normal +y, from 1 (bottom) to 0 (top)
    top.heavy = bottom.heavy = 1e15;
    // omega_z w at the arm -arm y: the contact point of 0 moves at +arm w x.
    top.omega = Vec3(0.0, 0.0, kVt / arm);
    Simulation sim = two_bodies({top, bottom}, 0.5, kMu, backend);
    const double kt = sim.friction_params().stiffness, gt = sim.friction_params().damping;
    const double dt = sim.settings().dt;
    const double fn = kDelta;  // k delta, k = 1, no normal motion
    const double limit = kMu * fn;
    const int stick_steps = static_cast<int>((limit - gt * kVt) / (kt * kVt * dt));
    ASSERT_GT(stick_steps, 100);
    int stuck = 0, slid = 0;
    for (int k = 1; k <= 2 * stick_steps; ++k) {
      sim.step(k % 97 == 0);  // sample steps (the reference loop) among them
      const Vec3 f = sim.particles().f[0];
      const Vec3 n = touch(sim).n;
      const double f_n = f.dot(n);
      const Vec3 f_t = f - f_n * n;
      ASSERT_NEAR(f_n, fn, 1e-12);
      EXPECT_LT(f_t.x(), 0.0) << "friction opposes the motion of the surface of 0";
      const double stretch = kt * k * kVt * dt + gt * kVt;
      const double xi =
          Vec3(sim.contact_history().x[0], sim.contact_history().y[0], sim.contact_history().z[0])
              .norm();
      if (k <= stick_steps) {  // sticks: the spring and the dashpot
        ASSERT_NEAR(f_t.norm(), stretch, 1e-9 * stretch) << "step " << k;
        ASSERT_NEAR(xi, k * kVt * dt, 1e-9 * k * kVt * dt);
        ++stuck;
      } else if (k > stick_steps + 1) {  // slides at the Coulomb limit
        ASSERT_NEAR(f_t.norm(), limit, 1e-13 * limit) << "step " << k;
        ASSERT_NEAR(kt * xi, limit - gt * kVt, 1e-12 * limit);
        ++slid;
      }
    }
    EXPECT_EQ(stuck, stick_steps);
    EXPECT_EQ(slid, stick_steps - 1);
    // Pulled apart: the contact and its history are gone.
    sim.particles_mutable().x[0].y() += 0.05;
    sim.rebuild_neighbors();
    sim.step(false);
    EXPECT_EQ(sim.particles().f[0].norm(), 0.0);
    EXPECT_EQ(sim.contact_history().x[0], 0.0);
    EXPECT_EQ(sim.contact_history().y[0], 0.0);
    EXPECT_EQ(sim.contact_history().z[0], 0.0);
  }
}

// ---------------------------------------------------------------------------
// The same drag, every step a sample step: what a sample measures of the
// tangential law (Simulation::last_friction_sample, docs/physics.md#friction).
// The tangential dissipation is the work -F_t . v_t less the change of
// k_t |xi|^2 / 2 over the step. Sticking after k evaluations: mobilisation
// |F_t| / (mu_p F_n) = (k_t k v_t dt + gamma_t v_t) / (mu_p F_n), no slide,
// and with xi = k v_t dt, F_t = -(k_t xi + gamma_t v_t) the dissipation is
// gamma_t v_t^2 + k_t v_t^2 dt / 2 (the dashpot, and the O(dt) of the
// explicit update of the spring: its force is that of the end of the step).
// Sliding: mobilisation 1, one sliding contact, xi of constant length, so
// the dissipation is the work of the Coulomb force, mu_p F_n v_t. Pulled
// apart, the spring's last energy k_t |xi|^2 / 2 is dissipated in that step.
TEST(Friction, SampleStepsMeasureMobilisationSlidingAndTangentialDissipation) {
  constexpr double kDelta = 0.01, kVt = 1e-3, kMu = 0.3;
  const double arm = 0.5 - 0.5 * kDelta;
  Body top, bottom;
  top.x.y() += 1.0 - kDelta;
  top.heavy = bottom.heavy = 1e15;
  top.omega = Vec3(0.0, 0.0, kVt / arm);
  Simulation sim = two_bodies({top, bottom}, 0.5, kMu);
  const double kt = sim.friction_params().stiffness, gt = sim.friction_params().damping;
  const double dt = sim.settings().dt;
  const double fn = kDelta, limit = kMu * fn;
  const int stick_steps = static_cast<int>((limit - gt * kVt) / (kt * kVt * dt));
  ASSERT_GT(stick_steps, 100);
  const double sticking_power = gt * kVt * kVt + 0.5 * kt * kVt * kVt * dt;
  const double sliding_power = limit * kVt;
  int stuck = 0, slid = 0;
  for (int k = 1; k <= 2 * stick_steps; ++k) {
    sim.step(true);
    const FrictionSample& f = sim.last_friction_sample();
    ASSERT_EQ(f.loaded, 1u) << "step " << k;
    if (k <= stick_steps) {
      const double stretch = kt * k * kVt * dt + gt * kVt;
      ASSERT_EQ(f.sliding, 0u) << "step " << k;
      ASSERT_NEAR(f.mobilisation_sum, stretch / limit, 1e-9 * stretch / limit) << "step " << k;
      ASSERT_NEAR(f.dissipation, sticking_power, 1e-7 * sticking_power) << "step " << k;
      ++stuck;
    } else if (k > stick_steps + 1) {
      ASSERT_EQ(f.sliding, 1u) << "step " << k;
      ASSERT_NEAR(f.mobilisation_sum, 1.0, 1e-12) << "step " << k;
      ASSERT_NEAR(f.dissipation, sliding_power, 1e-7 * sliding_power) << "step " << k;
      ++slid;
    }
    // No normal motion: the total is the tangential part (b v_n^2 = 0 to rounding).
    ASSERT_NEAR(sim.last_dissipation(), f.dissipation, 1e-12 * sliding_power);
  }
  EXPECT_EQ(stuck, stick_steps);
  EXPECT_EQ(slid, stick_steps - 1);
  const double xi2 = std::pow(sim.contact_history().x[0], 2) +
                     std::pow(sim.contact_history().y[0], 2) +
                     std::pow(sim.contact_history().z[0], 2);
  ASSERT_GT(xi2, 0.0);
  sim.particles_mutable().x[0].y() += 0.05;
  sim.rebuild_neighbors();
  sim.step(true);
  EXPECT_EQ(sim.last_friction_sample().loaded, 0u);
  EXPECT_EQ(sim.last_friction_sample().sliding, 0u);
  EXPECT_NEAR(sim.last_friction_sample().dissipation, 0.5 * kt * xi2 / dt, 1e-12 * kt * xi2 / dt);
}

// ---------------------------------------------------------------------------
// A spinning sphere pressed on another (both held in place) slides, and its
// spin decreases at the rate of its friction torque: d omega / dt =
// -a mu_p F_n / I, a = R - delta/2 the lever arm, I = (2/5) m R^2.
TEST(Friction, SpinningSpherePressedOnAnotherDeceleratesAtItsTorqueRate) {
  constexpr double kDelta = 0.01, kMu = 0.3, kSpeed = 0.2;
  const double arm = 0.5 - 0.5 * kDelta;
  for (ForceBackend backend : backends()) {
    SCOPED_TRACE(static_cast<int>(backend));
    Body top, bottom;
    top.x.y() += 1.0 - kDelta;
    top.heavy = bottom.heavy = 1e15;  // held in place
    top.heavy_spin = 1.0;             // but free to spin down
    top.omega = Vec3(0.0, 0.0, kSpeed / arm);
    Simulation sim = two_bodies({top, bottom}, 0.5, kMu, backend);
    const double inertia = sim.particles().i_perp[0];
    EXPECT_NEAR(inertia, 0.4 * shape::volume(0.5, 0.0) * 0.25, 1e-15);
    const double rate = arm * kMu * kDelta / inertia;  // F_n = k delta, k = 1
    const double dt = sim.settings().dt;
    // The spring reaches the limit in mu_p F_n / (k_t v) = 0.05 of time;
    // measure from time 1 to time 10 (the sphere stops near 14).
    const int k1 = static_cast<int>(1.0 / dt), k2 = static_cast<int>(10.0 / dt);
    double w1 = 0.0;
    for (int k = 1; k <= k2; ++k) {
      sim.step(k % 97 == 0);
      if (k == k1) w1 = sim.particles().omega[0].z();
    }
    const double w2 = sim.particles().omega[0].z();
    const double measured = (w1 - w2) / ((k2 - k1) * dt);
    EXPECT_NEAR(measured, rate, 1e-9 * rate);
    EXPECT_GT(w2, 0.0) << "still sliding";
  }
}

// ---------------------------------------------------------------------------
// Oblique collisions of two equal free spheres.
struct Oblique {
  double e_n;  // -v_n after / v_n before
  double e_t;  // -v_t after / v_t before (contact point, along the first tangent)
  double energy_before, energy_after;
};

// Sphere 0 hits sphere 1 (at rest) with normal speed vn, tangential speed
// vt along x at the contact point, spins omega0 and omega1.
Oblique collide(double vn, double vt, double e, double mu, const Vec3& w0 = Vec3::Zero(),
                const Vec3& w1 = Vec3::Zero()) {
  Body a, b;
  a.x.y() += 1.0 + 1e-6;
  a.v = Vec3(vt, -vn, 0.0) - w0.cross(Vec3(0.0, -0.5, 0.0)) + w1.cross(Vec3(0.0, 0.5, 0.0));
  a.omega = w0;
  b.omega = w1;
  Simulation sim = two_bodies({a, b}, e, mu);
  Oblique out;
  const Touch t0 = touch(sim);
  const Vec3 vc0 = contact_velocity(sim, t0);
  const Vec3 tan0 = (vc0 - vc0.dot(t0.n) * t0.n).normalized();
  const double vt0 = (vc0 - vc0.dot(t0.n) * t0.n).norm();
  out.energy_before = sim.kinetic_energy() + sim.potential_energy();
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    sim.step(false);
    const Touch t = touch(sim);
    if (t.delta > 0.0) touched = true;
    if (touched && t.delta < 0.0) break;
  }
  EXPECT_TRUE(touched);
  const Touch t1 = touch(sim);
  // Arms to the surface points (no overlap): R n either side.
  Touch surf = t1;
  surf.arm0 = -0.5 * t1.n;
  surf.arm1 = 0.5 * t1.n;
  const Vec3 vc1 = contact_velocity(sim, surf);
  out.e_n = vc1.dot(t1.n) / vn;
  const Vec3 vt1 = vc1 - vc1.dot(t1.n) * t1.n;
  out.e_t = vt0 > 0.0 ? -vt1.dot(tan0) / vt0 : 0.0;
  out.energy_after = sim.kinetic_energy() + sim.potential_energy();
  return out;
}

// e_+ of the damped oscillator m_eff x'' = -k x - b x' of restitution e:
// with x = (v/w) exp(-beta t) sin(w t) and r = beta / w = -ln(e) / pi, the
// force k x + b x' = -m_eff x'' vanishes at w t* = pi - atan(2r / (1 - r^2)),
// where -x'(t*) / v = -exp(-r w t*) (cos w t* - r sin w t*).
double repulsive_restitution(double e) {
  const double r = -std::log(e) / std::numbers::pi;
  const double wt = std::numbers::pi - std::atan(2.0 * r / (1.0 - r * r));
  return -std::exp(-r * wt) * (std::cos(wt) - r * std::sin(wt));
}

TEST(Friction, ObliqueSphereCollisionsFollowWaltonsStickingAndSlidingBranches) {
  constexpr double kVn = 1e-4, kMu = 0.1, kE = 0.5;
  const double e_plus = repulsive_restitution(kE);
  EXPECT_NEAR(e_plus, 0.5503, 1e-4);
  // The sliding branch: e_t = -1 + (7/2) mu_p (1 + e_+) / psi, psi = v_t / v_n.
  const double slide_change = 3.5 * kMu * (1.0 + kE);
  std::printf("  psi / (7/2 mu (1+e))   e_n     e_t     sliding branch\n");
  for (double ratio : {0.05, 0.1, 0.3, 1.0, 2.0, 4.0, 8.0}) {
    const double psi = ratio * slide_change;
    const Oblique c = collide(kVn, psi * kVn, kE, kMu);
    const double sliding = -1.0 + 3.5 * kMu * (1.0 + e_plus) / psi;
    std::printf("  %8.2f              %.4f  %+.4f  %+.4f\n", ratio, c.e_n, c.e_t, sliding);
    EXPECT_NEAR(c.e_n, kE, 0.02);
    EXPECT_LE(c.e_t, 1.0);
    EXPECT_LE(c.energy_after, c.energy_before);
    if (ratio >= 2.0) {
      // Slides throughout: the formula, to the contact's own rotation of
      // the normal (psi v_n t_c / R, about 1e-3).
      EXPECT_NEAR(c.e_t, sliding, 3e-3) << "psi " << psi;
    } else if (ratio <= 0.1) {
      // Sticks: the tangential spring sends the contact point back.
      EXPECT_GT(c.e_t, 0.2) << "psi " << psi;
      EXPECT_LT(c.e_t, sliding) << "a sticking contact loses less than the sliding formula";
    }
  }
}

// ---------------------------------------------------------------------------
// No collision of two free bodies gains energy: spheres and rods, many
// angles and spins, elastic (e = 1, gamma_t = 0) and damped.
TEST(Friction, NoCollisionOfFreeBodiesGainsEnergy) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const auto unit = [&] {
    Vec3 u;
    do u = Vec3(uni(rng), uni(rng), uni(rng));
    while (u.squaredNorm() > 1.0 || u.squaredNorm() < 0.01);
    return u.normalized();
  };
  int collisions = 0;
  double worst = -1.0;  // largest relative energy change (negative: loss)
  for (double q : {1.0, 2.0}) {
    for (double e : {1.0, 0.5}) {
      for (double mu : {0.1, 0.5, 2.0}) {
        for (int trial = 0; trial < 8; ++trial) {
          Body a, b;
          a.h = b.h = 0.5 * (q - 1.0);
          a.q = Quat::FromTwoVectors(Vec3::UnitZ(), unit());
          b.q = Quat::FromTwoVectors(Vec3::UnitZ(), unit());
          const Vec3 ua = a.q * Vec3::UnitZ(), ub = b.q * Vec3::UnitZ();
          if (q > 1.0 && std::abs(ua.dot(ub)) > 0.95) continue;  // near-parallel: its own limit
          // a starts beyond reach of b, aimed at b's centre with an offset
          // and a tangential part, both spinning.
          const Vec3 dir = unit();
          a.x = b.x + (2.0 * (a.h + 0.5) + 0.05) * dir;
          const Vec3 side = dir.cross(unit()).normalized();
          const double speed = 1e-2;
          a.v = speed * (-dir + 0.8 * uni(rng) * side);
          a.omega = 2.0 * speed * unit() * uni(rng);
          b.omega = 2.0 * speed * unit() * uni(rng);
          // The relative change of energy over the collision at dt = t_c / n
          // (negative: a loss); NaN for a miss.
          const auto change = [&](double steps_per_tc) {
            Simulation sim = two_bodies({a, b}, e, mu, ForceBackend::Reference, steps_per_tc);
            const double before = sim.kinetic_energy();
            bool touched = false;
            for (int k = 0; k < 400000; ++k) {
              sim.step(k % 50 == 0);
              const double d = touch(sim).delta;
              if (d > 0.0) touched = true;
              if (touched && d < 0.0)
                return (sim.kinetic_energy() + sim.potential_energy() - before) / before;
            }
            return touched ? 1e300 : std::nan("");
          };
          const double gain = change(100.0);
          if (std::isnan(gain)) continue;  // a miss
          ++collisions;
          worst = std::max(worst, gain);
          const std::string what = "Q " + std::to_string(q) + " e " + std::to_string(e) + " mu " +
                                   std::to_string(mu) + " trial " + std::to_string(trial);
          if (e < 1.0) {
            EXPECT_LT(gain, 0.0) << what;
          } else {
            // Without damping the contact's only loss is sliding, and the
            // time integration's error (of order (pi dt / t_c)^2 = 1e-3 of
            // the energy in the contact) may show as a small gain: it must
            // then shrink with the step. The law has a kink where the
            // contact switches between sticking and sliding, so the error
            // there is of first order: at most 0.6 of it at half the step.
            EXPECT_LT(gain, 1e-4) << what;
            if (gain > 1e-7) {
              const double finer = change(200.0);
              EXPECT_LT(finer, 0.6 * gain) << what;
            }
          }
        }
      }
    }
  }
  std::printf("  %d collisions, largest relative energy change %.2e\n", collisions, worst);
  EXPECT_GT(collisions, 60);
}

// ---------------------------------------------------------------------------
// A sticking pair turned rigidly keeps |F_t|: its history turns with the
// contact (projected into the new tangent plane, length kept), and the
// force stays in the tangent plane.
TEST(Friction, StickingPairRotatedRigidlyKeepsItsTangentialForce) {
  constexpr double kDelta = 0.01, kVt = 1e-3, kMu = 1.0, kTurn = 0.4;
  const double arm = 0.5 - 0.5 * kDelta, half = 0.5 * (1.0 - kDelta);
  const Vec3 c = Vec3::Constant(kMid);
  for (ForceBackend backend : backends()) {
    SCOPED_TRACE(static_cast<int>(backend));
    Body top, bottom;
    top.x = c + half * Vec3::UnitY();
    bottom.x = c - half * Vec3::UnitY();
    top.heavy = bottom.heavy = 1e15;
    top.omega = Vec3(0.0, 0.0, kVt / arm);
    Simulation sim = two_bodies({top, bottom}, 0.5, kMu, backend);
    const double kt = sim.friction_params().stiffness, dt = sim.settings().dt;
    for (int k = 0; k < 500; ++k) sim.step(false);  // stretch the spring, sticking
    const Vec3 xi0(sim.contact_history().x[0], sim.contact_history().y[0],
                   sim.contact_history().z[0]);
    ASSERT_NEAR(xi0.norm(), 500 * kVt * dt, 1e-9);
    // Then the pair turns about z at rate w, as one rigid body: no relative
    // velocity of the surfaces, the normal turning from +y.
    const double w = 1e-3;
    const int steps = static_cast<int>(kTurn / (w * dt));
    Particles& p = sim.particles_mutable();
    const auto place = [&](double angle) {
      const Vec3 n(-std::sin(angle), std::cos(angle), 0.0);
      const Vec3 spin(0.0, 0.0, w);
      for (int i = 0; i < 2; ++i) {
        const Vec3 to = c + (i == 0 ? half : -half) * n;
        p.v[i] = spin.cross(to - c);
        p.x[i] = to - p.v[i] * dt;  // the drift brings it to `to`
        p.omega[i] = spin;
        p.ang_mom[i] = p.i_perp[i] * spin;
      }
    };
    Vec3 f_t = Vec3::Zero(), n = Vec3::Zero();
    for (int k = 1; k <= steps; ++k) {
      place(k * w * dt);
      sim.step(k % 101 == 0);
      n = touch(sim).n;
      const Vec3 f = sim.particles().f[0];
      f_t = f - f.dot(n) * n;
      ASSERT_NEAR(f_t.norm(), kt * xi0.norm(), 1e-9 * kt * xi0.norm()) << "step " << k;
      ASSERT_LE(std::abs(sim.particles().f[0].dot(n) - kDelta), 1e-12);
    }
    // Turned with the pair: the history at the end is the first one turned
    // by the same angle.
    const Vec3 turned = Eigen::AngleAxisd(steps * w * dt, Vec3::UnitZ()) * xi0;
    const Vec3 xi1(sim.contact_history().x[0], sim.contact_history().y[0],
                   sim.contact_history().z[0]);
    EXPECT_LE((xi1 - turned).norm(), 1e-6 * xi0.norm());
    EXPECT_LE(std::abs(xi1.dot(n)), 1e-6 * xi0.norm()) << "in the tangent plane";
  }
}

// ---------------------------------------------------------------------------
// Friction 0 is the frictionless engine: the same bits, and the task hash
// leaves out every friction parameter.
TEST(Friction, ZeroFrictionIsTheFrictionlessEngineBitForBit) {
  const Simulation start = testing::prepared_packing(2.0, 150, 0.1, 0.6);
  Simulation a = start, b = start;
  b.set_friction(
      contact::TangentialContactParams::from_ratios(0.0, 0.4, 0.7, start.contact_params()));
  EXPECT_FALSE(b.frictional());
  EXPECT_EQ(b.contact_history().size(), 0u) << "no history is kept";
  for (int k = 0; k < 400; ++k) {
    a.step(k % 100 == 0);
    b.step(k % 100 == 0);
  }
  const auto same = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
    return std::memcmp(x.data(), y.data(), x.size() * sizeof(Vec3)) == 0;
  };
  EXPECT_TRUE(same(a.particles().x, b.particles().x));
  EXPECT_TRUE(same(a.particles().f, b.particles().f));
  EXPECT_TRUE(same(a.particles().torque, b.particles().torque));

  RunParams p;
  p.tangential_stiffness = 0.4;  // meaningless without friction
  for (const char* key : {"friction", "tangential_stiffness", "tangential_damping"})
    EXPECT_FALSE(in_canonical_json(*find_parameter(key), p)) << key;
  p.friction = 0.5;
  for (const char* key : {"friction", "tangential_stiffness", "tangential_damping"})
    EXPECT_TRUE(in_canonical_json(*find_parameter(key), p)) << key;
  EXPECT_NO_THROW(validate(p));
  p.friction = -0.1;
  EXPECT_THROW(validate(p), ParameterError);
}

}  // namespace
}  // namespace rodflow
