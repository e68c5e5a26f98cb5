// Conservation laws and exact solutions of the time stepper (sim/simulation.hpp):
// energy without damping, linear and angular momentum with damping, the
// torque-free symmetric top, the sphere shortcut against the general rod path
// at Q = 1, and time reversibility.
//
// Every expectation is a conserved quantity equal to its initial value, a
// closed-form solution, or an independent computation (an RK4 integration of
// the rigid-body equations with the full inertia tensor, the other kernel
// path). Tolerances follow from the time step or from round-off, as stated
// where they are set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "contact/normal_contact.hpp"
#include "geometry/segment_distance.hpp"
#include "geometry/sheared_box.hpp"
#include "integrate/free_rotation.hpp"
#include "sim/packing.hpp"
#include "sim/simulation.hpp"
#include "system/particles.hpp"
#include "system/random.hpp"
#include "system/shape.hpp"

namespace rodflow {
namespace {

// Mass of a mean particle (radius 0.5) of aspect ratio q; the contact law is
// calibrated on half of it (head-on collision of two mean particles).
double mean_mass(double q) { return shape::volume(0.5, shape::half_length(0.5, q)); }

contact::NormalContactParams contact_law(double q, double restitution) {
  return contact::NormalContactParams::from_restitution(1.0, restitution, 0.5 * mean_mass(q));
}

// Volume control, no shear, dt = t_c / steps_per_collision.
StepSettings settings_for(const contact::NormalContactParams& c, double steps_per_collision) {
  StepSettings s;
  s.dt = c.collision_time / steps_per_collision;
  s.gamma_dot = 0.0;
  s.control = ShearControl::Volume;
  s.skin = 0.3;
  return s;
}

// Velocities with components uniform in [-speed, speed]; with `spin`, random
// space-frame angular momenta whose tip speed is of the same order.
void give_random_motion(Particles& p, double speed, bool spin, Random& rng) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v[i] =
        Vec3(rng.uniform(-speed, speed), rng.uniform(-speed, speed), rng.uniform(-speed, speed));
    if (spin) {
      const double tip = p.radius[i] + p.half_length[i];
      p.ang_mom[i] = rng.unit_vector() * (rng.uniform() * speed * p.i_perp[i] / tip);
    }
  }
}

// n particles of aspect ratio q at volume fraction phi in a cubic periodic
// box, at random non-overlapping positions and orientations, in motion.
struct Gas {
  Particles p;
  geometry::ShearedBox box;
};

Gas make_gas(std::size_t n, double q, double phi, double speed, bool spin, std::uint64_t seed) {
  Random rng(seed);
  Gas g{make_particles(n, q, 0.1, rng), {}};
  const double side = std::cbrt(particle_volume(g.p) / phi);
  g.box = geometry::ShearedBox{side, side, side, 0.0};
  place_randomly(g.p, g.box, rng);
  give_random_motion(g.p, speed, spin, rng);
  return g;
}

double total_energy(const Simulation& sim) { return sim.kinetic_energy() + sim.potential_energy(); }

Vec3 total_momentum(const Particles& p) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.mass[i] * p.v[i];
  return sum;
}

// Sum of |m v|: the scale on which round-off in the total momentum is judged.
double momentum_scale(const Particles& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.mass[i] * p.v[i].norm();
  return sum;
}

// Total angular momentum about the fixed point o (meaningful while no particle
// crosses a periodic boundary), and the sum of the magnitudes of its terms.
Vec3 total_angular_momentum(const Particles& p, const Vec3& o) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += (p.x[i] - o).cross(p.mass[i] * p.v[i]) + p.ang_mom[i];
  return sum;
}

double angular_momentum_scale(const Particles& p, const Vec3& o) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += (p.x[i] - o).cross(p.mass[i] * p.v[i]).norm() + p.ang_mom[i].norm();
  return sum;
}

double mean(const std::vector<double>& a, std::size_t begin, std::size_t end) {
  double sum = 0.0;
  for (std::size_t k = begin; k < end; ++k) sum += a[k];
  return sum / static_cast<double>(end - begin);
}

// Largest |a_i - b_i| over positions, through the minimum image (a particle
// may sit on either side of a periodic face after round-off).
double max_position_difference(const Particles& a, const Particles& b,
                               const geometry::ShearedBox& box) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    Vec3 r = a.x[i] - b.x[i];
    box.minimum_image(r);
    worst = std::max(worst, r.lpNorm<Eigen::Infinity>());
  }
  return worst;
}

double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, (a[i] - b[i]).lpNorm<Eigen::Infinity>());
  return worst;
}

// Rotation matrices, so that q and -q compare equal.
double max_orientation_difference(const std::vector<Quat>& a, const std::vector<Quat>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst,
                     (a[i].toRotationMatrix() - b[i].toRotationMatrix()).lpNorm<Eigen::Infinity>());
  return worst;
}

double max_speed(const Particles& p) {
  double v = 0.0;
  for (const Vec3& vi : p.v) v = std::max(v, vi.norm());
  return v;
}

// ---------------------------------------------------------------------------
// 1. Energy without damping (e = 1, b = 0).
//
// Where the energy error comes from. Between contacts the motion is exact.
// Inside a Hookean contact velocity Verlet conserves the shadow energy of the
// harmonic map, and entering a contact at a step instead of at the exact
// instant shifts it: a particle with normal speed v_n that overlaps by
// (1 - eps) v_n dt at its first contact step changes the energy by
// -k dt^2 v_n^2 eps (1 - eps) / 2, and leaving with phase eps' gives back
// +k dt^2 v_n^2 eps' (1 - eps') / 2. With independent uniform phases the
// error of one collision has mean 0 and standard deviation
// k dt^2 v_n^2 / 2 / sqrt(90), so the total energy random-walks:
//   sigma_E = k dt^2 / 2 * sqrt(sum over collisions of v_n^4 / 90).
// At dt = t_c / 100 that walk is about 1e-4 of the total over 1e5 steps for a
// gas of 64 spheres (the walk is checked against this formula below); rods
// add a larger error when two nearly parallel rods in contact pass through
// the parallel configuration: the closest points then cross the whole rod
// within one step (segment_distance.hpp), the torque jumps and the error of
// that step is of order (k delta h) (omega dt); at dt = t_c / 100 the drift
// of a rod gas over 1e5 steps is several 1e-4. The 1e-4 tests therefore use
// dt = t_c / 400, 1e5 steps (still some 50 contact onsets per particle).

struct EnergyRun {
  std::vector<double> e;         // total energy at each sample (e[0]: initial)
  double hookean_sigma = 0.0;    // sigma_E above, from the detected collisions
  std::uint64_t collisions = 0;  // detected contact onsets
};

// Runs `steps` steps; every `every` steps records the energy and looks for
// contact onsets through the neighbour list (every contact is in it), summing
// v_n^4 at each. A contact lasts about t_c / dt >= 100 steps, so sampling
// every few steps still sees each one (v_n is then taken slightly late).
EnergyRun run_energy(Simulation& sim, std::size_t steps, std::size_t every) {
  const Particles& p = sim.particles();
  const std::size_t n = p.size();
  EnergyRun run;
  run.e.reserve(steps / every + 1);
  run.e.push_back(total_energy(sim));
  // Sample (1-based) at which each pair was last seen in contact; "never" is
  // the largest value, so that never + 1 wraps to 0 and reads as an onset.
  std::vector<std::size_t> last_contact(n * n, std::numeric_limits<std::size_t>::max());
  double sum_vn4 = 0.0;
  for (std::size_t k = 1; k <= steps / every; ++k) {
    for (std::size_t sub = 0; sub < every; ++sub) sim.step();
    run.e.push_back(total_energy(sim));
    const auto& first = sim.neighbor_list().first();
    const auto& second = sim.neighbor_list().second();
    for (std::size_t m = 0; m < first.size(); ++m) {
      const std::uint32_t i = first[m], j = second[m];
      Vec3 r = p.x[i] - p.x[j];
      sim.box().minimum_image(r);
      const auto cp =
          geometry::closest_points(r, p.u[i], p.half_length[i], p.u[j], p.half_length[j]);
      const double sum_r = p.radius[i] + p.radius[j];
      if (cp.dist2 >= sum_r * sum_r) continue;
      const bool onset = last_contact[i * n + j] + 1 != k;
      last_contact[i * n + j] = k;
      if (!onset) continue;
      ++run.collisions;
      const Vec3 nrm = cp.d.normalized();
      Vec3 vrel = p.v[i] - p.v[j];
      if (sim.path() == ShapePath::Rod)
        vrel += p.omega[i].cross(cp.s * p.u[i]) - p.omega[j].cross(cp.t * p.u[j]);
      const double vn = vrel.dot(nrm);
      sum_vn4 += vn * vn * vn * vn;
    }
  }
  const double dt = sim.settings().dt, stiffness = sim.contact_params().stiffness;
  run.hookean_sigma = 0.5 * stiffness * dt * dt * std::sqrt(sum_vn4 / 90.0);
  return run;
}

struct Drift {
  double relative_drift;  // (mean of the last window - mean of the first) / first
  double max_deviation;   // max |E - E_0| / E_0
};

Drift drift_of(const std::vector<double>& e, std::size_t window) {
  const double first = mean(e, 0, window);
  const double last = mean(e, e.size() - window, e.size());
  double dev = 0.0;
  for (double x : e) dev = std::max(dev, std::abs(x - e.front()));
  return {(last - first) / first, dev / e.front()};
}

// Measured values go to the test report (--gtest_output=xml), not to stdout.
void record(const char* key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", value);
  ::testing::Test::RecordProperty(key, text);
}

// The energy test: a dense gas without damping keeps its total energy to
// 1e-4 over 1e5 steps. The maximum deviation is allowed 2e-4: the 1e-4
// budget of the walk plus the instantaneous shadow-energy offset of the
// contacts in progress, at most k dt^2 v_n^2 / 8 per contact (far below 1e-4
// of the total at these steps). Energies are sampled every 10 steps.
void expect_energy_conserved(ShapePath path, double q, double phi, double speed,
                             double steps_per_collision, std::uint64_t seed) {
  const std::size_t n = 128, steps = 100000, window = 5000;
  Gas g = make_gas(n, q, phi, speed, path == ShapePath::Rod, seed);
  const auto c = contact_law(q, 1.0);
  ASSERT_EQ(c.damping, 0.0);
  Simulation sim(g.p, g.box, c, settings_for(c, steps_per_collision), path);
  const EnergyRun run = run_energy(sim, steps, 10);
  const Drift d = drift_of(run.e, window / 10);
  record("relative_drift", d.relative_drift);
  record("max_deviation", d.max_deviation);
  record("collisions", static_cast<double>(run.collisions));
  // Many collisions: every particle hits others many times over the run.
  EXPECT_GT(run.collisions, 20 * n);
  EXPECT_LT(std::abs(d.relative_drift), 1e-4);
  EXPECT_LT(d.max_deviation, 2e-4);
}

TEST(EnergyConservation, SphereGasWithoutDampingKeepsTotalEnergy) {
  expect_energy_conserved(ShapePath::Sphere, 1.0, 0.3, 0.05, 400.0, 11);
}

TEST(EnergyConservation, RodGasWithoutDampingKeepsTotalEnergy) {
  expect_energy_conserved(ShapePath::Rod, 2.0, 0.28, 0.05, 400.0, 12);
}

// At the production step dt = t_c / 100 the energy of a sphere gas walks by
// the Hookean entry/exit error estimated above: the observed drift stays
// within 4 sigma_E of the formula (a sign or factor error in a half kick, or
// a missed contact, would be orders of magnitude larger).
TEST(EnergyConservation, SphereEnergyWalkAtProductionStepMatchesHookeanEstimate) {
  const std::size_t n = 64, steps = 100000, window = 2000;
  Gas g = make_gas(n, 1.0, 0.3, 0.08, false, 13);
  const auto c = contact_law(1.0, 1.0);
  Simulation sim(g.p, g.box, c, settings_for(c, 100.0), ShapePath::Sphere);
  const EnergyRun run = run_energy(sim, steps, 1);
  const double e0 = run.e.front();
  const double walk = mean(run.e, run.e.size() - window, run.e.size()) - mean(run.e, 0, window);
  record("relative_drift", walk / e0);
  record("hookean_sigma_relative", run.hookean_sigma / e0);
  EXPECT_GT(run.collisions, 100 * n);
  EXPECT_LT(std::abs(walk), 4.0 * run.hookean_sigma);
}

// ---------------------------------------------------------------------------
// 2. Linear momentum in a periodic box without shear: every pair force enters
// with both signs and the periodic wrap leaves velocities alone (gamma_dot =
// 0), so the total momentum is constant up to round-off, damping included.
// Round-off: each step adds about 1e-16 |m v| per particle at random, so
// after N steps the error is below 1e-16 sqrt(N n) sum |m v| ~ 1e-13 of the
// scale; we allow 1e-12.
TEST(MomentumConservation, DampedRodGasKeepsTotalMomentum) {
  const std::size_t n = 64, steps = 20000;
  Gas g = make_gas(n, 2.0, 0.28, 0.08, true, 21);
  const auto c = contact_law(2.0, 0.5);
  ASSERT_GT(c.damping, 0.0);
  Simulation sim(g.p, g.box, c, settings_for(c, 100.0), ShapePath::Rod);
  const Vec3 p0 = total_momentum(sim.particles());
  const double scale = momentum_scale(sim.particles());
  const double k0 = sim.kinetic_energy();
  ASSERT_GT(p0.norm(), 1e-3 * scale);  // a non-trivial total to keep
  double worst = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    sim.step();
    worst = std::max(worst, (total_momentum(sim.particles()) - p0).norm());
  }
  record("max_momentum_error_relative", worst / scale);
  EXPECT_LT(worst, 1e-12 * scale);
  // The collisions did dissipate (so forces were acting): the kinetic energy
  // in the centre-of-mass frame has dropped well below its initial value.
  const double m_total =
      std::accumulate(sim.particles().mass.begin(), sim.particles().mass.end(), 0.0);
  const double k_cm = p0.squaredNorm() / (2.0 * m_total);
  EXPECT_LT(sim.kinetic_energy() - k_cm, 0.5 * (k0 - k_cm));
}

// ---------------------------------------------------------------------------
// 3. Angular momentum of an isolated cluster: each contact force acts at one
// contact point on both rods, so the pair's torques about any fixed point
// cancel; the leapfrog keeps x_n x v_{n+1/2} = x_{n+1} x v_{n+1/2}, and the
// rotation half kicks L_i by the same torques, so L = sum x_i x m_i v_i + L_i
// is conserved to round-off, with damping. The cluster converges on its
// centre and collides, far from every face of a big box.
TEST(AngularMomentumConservation, DampedRodClusterKeepsTotalAngularMomentum) {
  const double q = 2.0, small = 6.0, big = 40.0;
  const std::size_t n = 40, steps = 3000;
  Random rng(31);
  Particles p = make_particles(n, q, 0.1, rng);
  // Placed without overlap in a periodic box of side 6; since 6 / 2 exceeds
  // every contact distance (2 (R + h) <= 2.4), they do not overlap unwrapped.
  place_randomly(p, geometry::ShearedBox{small, small, small, 0.0}, rng);
  const Vec3 shift = Vec3::Constant(0.5 * (big - small));
  const Vec3 centre = Vec3::Constant(0.5 * big);
  give_random_motion(p, 0.05, true, rng);
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] += shift;
    p.v[i] -= 0.02 * (p.x[i] - centre);  // converging: many collisions
  }
  const auto c = contact_law(q, 0.5);
  Simulation sim(p, geometry::ShearedBox{big, big, big, 0.0}, c, settings_for(c, 100.0),
                 ShapePath::Rod);
  const Vec3 l0 = total_angular_momentum(sim.particles(), centre);
  const double scale = angular_momentum_scale(sim.particles(), centre);
  const double k0 = sim.kinetic_energy();
  std::uint64_t contact_steps = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < steps; ++k) {
    sim.step(true);
    contact_steps += sim.last_contact_total();
    for (const Vec3& x : sim.particles().x) {
      ASSERT_GT(x.minCoeff(), 2.0) << "a particle approached a face at step " << k;
      ASSERT_LT(x.maxCoeff(), big - 2.0) << "a particle approached a face at step " << k;
    }
    worst = std::max(worst, (total_angular_momentum(sim.particles(), centre) - l0).norm());
  }
  record("max_angular_momentum_error_relative", worst / scale);
  EXPECT_LT(worst, 1e-10 * scale);
  // Contacts did act: at least as many pair-steps in contact as three full
  // collisions (100 steps each) per particle, and energy was dissipated.
  record("contact_pair_steps", static_cast<double>(contact_steps));
  EXPECT_GT(contact_steps, n * 3 * 100 / 2);
  EXPECT_LT(sim.kinetic_energy(), 0.9 * k0);
}

// ---------------------------------------------------------------------------
// 4. A lone torque-free rod. With L fixed the rigid-body motion of a
// symmetric top is
//   R(t) = Rot(L_hat, |L| t / I_perp) R(0) Rot(e_z, (1/I_par - 1/I_perp) (L.u) t),
// so u(t) = Rot(L_hat, |L| t / I_perp) u(0). The integrator composes exact
// free rotations, so it must follow this to round-off (1e-9 after thousands
// of steps). The closed form itself is checked against an RK4 integration of
// dq/dt = (0, omega) q / 2 with omega = R I^-1 R^T L from the full inertia
// tensor; RK4 with h = dt / 16 has a global error of order
// T (omega h)^5 / h ~ 1e-10, and we allow 1e-8.

Quat rk4_rotation(Quat q, const Vec3& ang_mom, double i_par, double i_perp, double t, int n) {
  const Eigen::DiagonalMatrix<double, 3> inv_inertia(1.0 / i_perp, 1.0 / i_perp, 1.0 / i_par);
  const auto rate = [&](const Eigen::Vector4d& c) {
    const Quat qq(c[0], c[1], c[2], c[3]);
    const Mat3 r = qq.normalized().toRotationMatrix();
    const Vec3 w = r * (inv_inertia * (r.transpose() * ang_mom));
    const Quat dq = Quat(0.0, w.x(), w.y(), w.z()) * qq;
    return Eigen::Vector4d(0.5 * dq.w(), 0.5 * dq.x(), 0.5 * dq.y(), 0.5 * dq.z());
  };
  const double h = t / n;
  Eigen::Vector4d y(q.w(), q.x(), q.y(), q.z());
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector4d k1 = rate(y);
    const Eigen::Vector4d k2 = rate(y + 0.5 * h * k1);
    const Eigen::Vector4d k3 = rate(y + 0.5 * h * k2);
    const Eigen::Vector4d k4 = rate(y + h * k3);
    y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    y.normalize();
  }
  return Quat(y[0], y[1], y[2], y[3]);
}

TEST(FreeRotation, LoneRodPrecessesAsTheSymmetricTop) {
  const double q = 3.0, side = 10.0;
  Random rng(41);
  Particles p = make_particles(1, q, 0.0, rng);
  p.q[0] = rng.rotation();
  const Vec3 u0 = integrate::axis_of(p.q[0]);
  // L at 60 degrees from the axis: neither along it nor normal to it.
  const Vec3 w = u0.unitOrthogonal();
  const double alpha = std::numbers::pi / 3.0;
  const double precession_rate = 0.5;  // |L| / I_perp, rad per unit time
  const Vec3 ang_mom =
      (std::cos(alpha) * u0 + std::sin(alpha) * w) * (precession_rate * p.i_perp[0]);
  p.ang_mom[0] = ang_mom;
  p.x[0] = Vec3::Constant(0.5 * side);
  p.v[0] = Vec3(0.01, -0.02, 0.015);
  const Quat q0 = p.q[0];
  const Vec3 x0 = p.x[0], v0 = p.v[0];
  const double i_par = p.i_par[0], i_perp = p.i_perp[0];
  ASSERT_LT(i_par, 0.5 * i_perp);  // a long rod: spin and precession differ a lot

  const auto c = contact_law(q, 1.0);
  Simulation sim(p, geometry::ShearedBox{side, side, side, 0.0}, c, settings_for(c, 100.0),
                 ShapePath::Rod);
  const double dt = sim.settings().dt;
  const double k0 = sim.kinetic_energy();
  const double k_expected = 0.5 * p.mass[0] * v0.squaredNorm() +
                            0.5 * (ang_mom.squaredNorm() / i_perp +
                                   (1.0 / i_par - 1.0 / i_perp) * std::pow(ang_mom.dot(u0), 2));
  EXPECT_NEAR(k0, k_expected, 1e-15 * k_expected);

  const int steps = 2000;
  double worst_u = 0.0, worst_q = 0.0, worst_norm = 0.0, worst_energy = 0.0;
  for (int k = 1; k <= steps; ++k) {
    sim.step();
    const double t = k * dt;
    const Particles& s = sim.particles();
    const Eigen::AngleAxisd precess(ang_mom.norm() * t / i_perp, ang_mom.normalized());
    const Eigen::AngleAxisd spin((1.0 / i_par - 1.0 / i_perp) * ang_mom.dot(u0) * t, Vec3::UnitZ());
    const Quat exact = Quat(precess) * q0 * Quat(spin);
    worst_u = std::max(worst_u, (s.u[0] - precess * u0).norm());
    worst_q = std::max(worst_q, max_orientation_difference({s.q[0]}, {exact}));
    worst_norm = std::max(worst_norm, std::abs(s.q[0].norm() - 1.0));
    worst_energy = std::max(worst_energy, std::abs(sim.kinetic_energy() - k0) / k0);
    EXPECT_EQ(s.ang_mom[0], ang_mom) << "no torque, so L is never touched";
    EXPECT_LT((s.x[0] - (x0 + v0 * t)).norm(), 1e-11);  // 2000 roundings of x ~ 5
    EXPECT_EQ(s.v[0], v0);
  }
  record("max_axis_error", worst_u);
  record("max_orientation_error", worst_q);
  record("max_quaternion_norm_error", worst_norm);
  record("max_kinetic_energy_error_relative", worst_energy);
  // Round-off of a few flops per step on O(1) numbers, growing at most
  // linearly: ~1e-13 after 2000 steps, so 1e-9 is generous.
  EXPECT_LT(worst_u, 1e-9);
  EXPECT_LT(worst_q, 1e-9);
  EXPECT_LT(worst_norm, 1e-14);  // renormalised every step
  EXPECT_LT(worst_energy, 1e-12);
  // The closed form is the rigid-body motion: RK4 on the full equations.
  const double t_end = steps * dt;
  const Quat rk4 = rk4_rotation(q0, ang_mom, i_par, i_perp, t_end, 16 * steps);
  const Eigen::AngleAxisd precess(ang_mom.norm() * t_end / i_perp, ang_mom.normalized());
  const Eigen::AngleAxisd spin((1.0 / i_par - 1.0 / i_perp) * ang_mom.dot(u0) * t_end,
                               Vec3::UnitZ());
  const Quat exact = Quat(precess) * q0 * Quat(spin);
  const double rk4_error = max_orientation_difference({rk4}, {exact});
  record("rk4_vs_closed_form", rk4_error);
  EXPECT_LT(rk4_error, 1e-8);
  EXPECT_LT(max_orientation_difference({sim.particles().q[0]}, {rk4}), 1e-8);
}

// ---------------------------------------------------------------------------
// 5. The sphere shortcut is the general path at Q = 1: with h = 0 the closest
// points are the centres, the lever arms are parallel to the normal, so the
// rod path's torques and the spin's share of v_n are round-off (~1e-18).
// Those differences are amplified by the chaotic dynamics of the dense gas
// (about 1e-13 after 2000 steps), still far below 1e-9. Frictionless spheres cannot change their
// spin either.
TEST(SpherePath, EqualsRodPathAtAspectRatioOne) {
  const std::size_t n = 100, steps = 2000;
  Gas g = make_gas(n, 1.0, 0.3, 0.08, true, 51);
  const auto c = contact_law(1.0, 0.5);
  const StepSettings s = settings_for(c, 100.0);
  Simulation sphere(g.p, g.box, c, s, ShapePath::Sphere);
  Simulation rod(g.p, g.box, c, s, ShapePath::Rod);
  const double k0 = sphere.kinetic_energy();
  for (std::size_t k = 0; k < steps; ++k) {
    sphere.step();
    rod.step();
  }
  const double dx = max_position_difference(sphere.particles(), rod.particles(), g.box);
  const double dv = max_difference(sphere.particles().v, rod.particles().v);
  const double dl = max_difference(rod.particles().ang_mom, g.p.ang_mom);
  record("max_position_difference", dx);
  record("max_velocity_difference", dv);
  record("max_spin_change", dl);
  EXPECT_LT(dx, 1e-9);
  EXPECT_LT(dv, 1e-9);
  double spin_scale = 0.0;
  for (const Vec3& l : g.p.ang_mom) spin_scale = std::max(spin_scale, l.norm());
  ASSERT_GT(spin_scale, 0.0);
  EXPECT_LT(dl, 1e-12 * spin_scale);
  // The run was not trivial: damped collisions removed energy.
  EXPECT_LT(sphere.kinetic_energy(), 0.9 * k0);
}

// ---------------------------------------------------------------------------
// 6. Time reversibility without damping: velocity Verlet with exact free
// rotations between torque half kicks is symmetric, so N steps forward, a
// reversal of v and L, and N steps more return to the start up to round-off
// amplified by the chaos of the collisions (kept short for that reason).
void expect_reversible(ShapePath path, double q, std::uint64_t seed) {
  const std::size_t n = 64, steps = 2000;
  Gas g = make_gas(n, q, path == ShapePath::Rod ? 0.28 : 0.3, 0.08, path == ShapePath::Rod, seed);
  const auto c = contact_law(q, 1.0);
  Simulation sim(g.p, g.box, c, settings_for(c, 100.0), path);
  const Particles start = sim.particles();
  const auto reverse = [&] {
    Particles& p = sim.particles_mutable();
    for (std::size_t i = 0; i < n; ++i) {
      p.v[i] = -p.v[i];
      p.ang_mom[i] = -p.ang_mom[i];
      p.omega[i] = -p.omega[i];
    }
  };
  std::uint64_t contact_steps = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    sim.step(true);
    contact_steps += sim.last_contact_total();
  }
  const double moved = max_position_difference(sim.particles(), start, g.box);
  reverse();
  for (std::size_t k = 0; k < steps; ++k) sim.step();
  reverse();
  const Particles& end = sim.particles();
  const double dx = max_position_difference(end, start, g.box);
  const double dv = max_difference(end.v, start.v);
  record("max_position_difference", dx);
  record("max_velocity_difference", dv);
  record("contact_pair_steps", static_cast<double>(contact_steps));
  // The particles went somewhere and collided on the way: at least as many
  // pair-steps in contact as one full collision (100 steps) per particle.
  EXPECT_GT(moved, 1.0);
  EXPECT_GT(contact_steps, 100 * n / 2);
  EXPECT_LT(dx, 1e-8);
  EXPECT_LT(dv, 1e-8 * max_speed(start));
  if (path == ShapePath::Rod) {
    const double dq = max_orientation_difference(end.q, start.q);
    const double dl = max_difference(end.ang_mom, start.ang_mom);
    record("max_orientation_difference", dq);
    record("max_angular_momentum_difference", dl);
    double spin_scale = 0.0;
    for (const Vec3& l : start.ang_mom) spin_scale = std::max(spin_scale, l.norm());
    EXPECT_LT(dq, 1e-8);
    EXPECT_LT(dl, 1e-8 * spin_scale);
  }
}

TEST(TimeReversibility, SphereGasRetracesItsPath) { expect_reversible(ShapePath::Sphere, 1.0, 61); }

TEST(TimeReversibility, RodGasRetracesItsPath) { expect_reversible(ShapePath::Rod, 2.0, 62); }

}  // namespace
}  // namespace rodflow
