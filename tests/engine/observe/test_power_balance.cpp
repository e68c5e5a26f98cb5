// Power balance of Lees-Edwards shear in volume control (L_y fixed, so
// sigma_yy does no work): the work of the shear stress equals the dashpot
// dissipation plus the rate of change of the mechanical energy, for spheres
// and rods (Q = 2), dense (phi = 0.6, I = 0.1) and dilute (phi = 0.3,
// I = 0.5). Dense, the kinetic stress is 1e-3 of the total; dilute, it is a
// fifth to a quarter, and the flow still heats after the warm-up (dE/dt up
// to a tenth of the power in), so the dilute cases also test the kinetic
// stress and the energy term.
//
// Derivation. Let c_i = v_i - gamma_dot (y_i - L_y/2) e_x be the peculiar
// velocity: it is continuous across the Lees-Edwards boundary (a crossing
// shifts y by L_y and v_x by gamma_dot L_y), and an image of j has the same
// c_j. The lab-frame kinetic energy sum m v^2 / 2 = E_pec + gamma_dot
// sum m c_x (y - L_y/2) + gamma_dot^2 sum m (y - L_y/2)^2 / 2 jumps at every
// crossing and is not the energy of this balance. With Newton's equations,
//   m dc_i/dt = F_i - m gamma_dot c_iy e_x,   d(L_i . w_i / 2)/dt = w_i . tau_i,
// and, per contact (F on i, -F on the image j' of j, r = x_i - x_j'),
//   F . (c_i - c_j) + torque terms = F . (relative velocity of the contact
//   points) - gamma_dot r_y F_x = (k delta - b v_n) v_n - gamma_dot r_y F_x,
// where d delta / dt = -v_n, so k delta v_n = -dU/dt. Summing, with
// E = sum m c^2 / 2 + sum L . w / 2 + U and D = sum b v_n^2,
//   dE/dt = -D - gamma_dot (sum r_y F_x + sum m c_x c_y) = gamma_dot V sigma_yx - D,
// sigma = -(sum r (x) F + sum m c (x) c) / V, tension positive (docs/physics.md#stress-tensor;
// sigma_ab = -(1/V) sum r_a F_b). The shear work gamma_dot V sigma_xy is
// positive (mu = sigma_xy / p_y > 0): "-sigma_xy" would be the
// compression-positive convention. For rods the virial is not symmetric:
// V (sigma_xy - sigma_yx) = -(sum r x F)_z = sum tau_z = d L_z / dt, L_z the
// total spin, so equivalently
//   gamma_dot V sigma_xy = D + d(E + gamma_dot L_z)/dt.
// Both forms are checked; in a steady state the derivatives average out and
// <gamma_dot V sigma_xy> = <D>.
//
// Measurement: after a warm-up, a sample every 5 steps of P = gamma_dot V
// sigma (contact + kinetic, InstantStress::sigma()) and D
// (last_dissipation()); E at the ends of the window (sim.kinetic_energy()
// turned into the peculiar frame, plus potential_energy()). The mean of
// P - D over the window is compared with (Delta E [+ gamma_dot Delta L_z]) / T.
// Its error bar is the block-averaged error of the series P - D (P and D
// are strongly correlated, so this is the combined error); as Delta E of the
// same window is subtracted, most of that noise cancels in the mismatch.
// What remains is the integrator's: velocity Verlet gives the dashpot the
// half-step velocity, and the linear dashpot force jumps to -b v_n when a
// contact opens, so the balance holds to O(dt / t_c) (measured: -0.7 to
// -1.2 dt / t_c of the power in over the cases and seeds tried, halved with
// dt). Hence the second bound, |mismatch| <= 3 dt / t_c of the power in.
//
// With friction (mu_p = 0.5, phi = 0.55: flowing, spheres on their spinning
// path and Q = 2) the contact force has the tangential part F_t too, and per
// contact
//   F . (relative velocity) = F_n v_n + F_t . v_t,
//   F_t . v_t = -dE_t/dt - D_t,   E_t = k_t |xi|^2 / 2,
// D_t the tangential dissipation, which the engine measures as the work
// -F_t . v_t less the change of E_t over the step (docs/physics.md#friction;
// gamma_t |v_t|^2 while the contact sticks, the work of the Coulomb force
// less what the spring stores while it slides, E_t when the pair separates).
// So the same balance holds with E including sum E_t (potential_energy())
// and D = sum b v_n^2 + sum D_t (last_dissipation()); the spheres' stress is
// then not symmetric either (their spins take up the torques), and the spin
// term L_z enters for them too. The frictional cases are measured at dt and
// at dt / 2, both held to the bounds above (measured: mismatch 0.9 and
// 1.0 % of the power in for spheres, 0.3 and 0.05 % for Q = 2): an error
// that does not shrink with dt cannot hide in the O(dt) bound. Counting
// instead the whole work -F_t . v_t of a sliding contact as dissipated (and
// gamma_t |v_t|^2 of a sticking one), which ignores what the spring stores
// and releases while the contact slides, leaves a mismatch of 6 to 12 % of
// the power in, at both steps (measured while choosing the definition).
// (last_stress() takes the centre-of-mass drift out of the kinetic stress;
// momentum conservation keeps that drift at rounding level.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "observe/block_average.hpp"
#include "sim/shear_run.hpp"
#include "support/prepared_packing.hpp"

namespace rodflow {
namespace {

// E = peculiar translational + rotational kinetic energy + potential energy.
double mechanical_energy(const Simulation& sim) {
  const Particles& p = sim.particles();
  const double gd = sim.settings().gamma_dot, ly = sim.box().ly;
  double lab = 0.0, peculiar = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 c = p.v[i];
    c.x() -= gd * (p.x[i].y() - 0.5 * ly);
    lab += 0.5 * p.mass[i] * p.v[i].squaredNorm();
    peculiar += 0.5 * p.mass[i] * c.squaredNorm();
  }
  return sim.kinetic_energy() - lab + peculiar + sim.potential_energy();
}

// Total spin angular momentum about z (frictionless spheres carry none).
double spin_z(const Simulation& sim) {
  if (!sim.spins()) return 0.0;
  double l = 0.0;
  for (const Vec3& a : sim.particles().ang_mom) l += a.z();
  return l;
}

struct Case {
  const char* name;
  double q, phi, inertial;
  double warm_strain, measure_strain;
  double min_kinetic_share;   // least share of the kinetic stress in the power in (-1: none)
  double friction = 0.0;      // mu_p
  bool pair_damping = false;  // each pair's b from its reduced mass (damping_mass = pair)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// One measurement of the balance: after the warm-up, the window's averages.
struct Balance {
  observe::Estimate in_xy, in_yx, kin, out, bal_xy, bal_yx, tangential, sliding;
  double de_dt = 0.0, spin_term = 0.0, mismatch_xy = 0.0, mismatch_yx = 0.0;
  double dt_over_tc = 0.0;
};

// Shears a copy of the prepared packing at dt_factor times its time step.
Balance measure(Simulation sim, const Case& c, double dt_factor) {
  sim.settings_mutable().dt *= dt_factor;
  const double gd = sim.settings().gamma_dot, dt = sim.settings().dt;
  const double volume = sim.box().volume();
  Balance b;
  b.dt_over_tc = dt / sim.contact_params().collision_time;

  const auto warm_steps = static_cast<long>(c.warm_strain / (gd * dt));
  for (long k = 0; k < warm_steps; ++k) sim.step(false);

  const int every = 5;
  const long samples = static_cast<long>(c.measure_strain / (gd * dt) / every);
  const double e0 = mechanical_energy(sim), l0 = spin_z(sim), t0 = sim.time();
  std::vector<double> p_xy, p_yx, p_kin, diss, diss_t, sliding, net_xy, net_yx;
  for (long m = 0; m < samples; ++m) {
    for (int k = 1; k < every; ++k) sim.step(false);
    sim.step(true);
    const InstantStress st = sim.last_stress();
    const Mat3 sigma = st.sigma();
    p_xy.push_back(gd * st.volume * sigma(0, 1));
    p_yx.push_back(gd * st.volume * sigma(1, 0));
    p_kin.push_back(-gd * st.kinetic(0, 1));
    diss.push_back(sim.last_dissipation());
    const FrictionSample& fs = sim.last_friction_sample();
    diss_t.push_back(fs.dissipation);
    sliding.push_back(
        fs.loaded > 0 ? static_cast<double>(fs.sliding) / static_cast<double>(fs.loaded) : 0.0);
    net_xy.push_back(p_xy.back() - diss.back());
    net_yx.push_back(p_yx.back() - diss.back());
  }
  const double time = sim.time() - t0;
  EXPECT_NEAR(time, samples * every * dt, 1e-9 * time);
  EXPECT_DOUBLE_EQ(sim.box().volume(), volume) << "volume control";
  b.de_dt = (mechanical_energy(sim) - e0) / time;
  b.spin_term = gd * (spin_z(sim) - l0) / time;

  b.in_xy = observe::block_average(p_xy);
  b.in_yx = observe::block_average(p_yx);
  b.kin = observe::block_average(p_kin);
  b.out = observe::block_average(diss);
  b.bal_xy = observe::block_average(net_xy);
  b.bal_yx = observe::block_average(net_yx);
  b.tangential = observe::block_average(diss_t);
  b.sliding = observe::block_average(sliding);
  b.mismatch_xy = b.bal_xy.mean - (b.de_dt + b.spin_term);
  b.mismatch_yx = b.bal_yx.mean - b.de_dt;
  std::printf(
      "%s, dt = %.4f t_c: %ld samples; power in (gd V sigma_xy) %.5e +- %.2e (kinetic part "
      "%.3e), gd V sigma_yx %.5e +- %.2e, dissipation %.5e +- %.2e, dE/dt %.4e, gd dL_z/dt "
      "%.4e\n"
      "  xy: in - D = %.5e +- %.2e, mismatch %.3e = %.2f sigma = %.4f of the power in\n"
      "  yx: in - D = %.5e +- %.2e, mismatch %.3e = %.2f sigma = %.4f of the power in\n",
      c.name, b.dt_over_tc, samples, b.in_xy.mean, b.in_xy.error, b.kin.mean, b.in_yx.mean,
      b.in_yx.error, b.out.mean, b.out.error, b.de_dt, b.spin_term, b.bal_xy.mean, b.bal_xy.error,
      b.mismatch_xy, b.mismatch_xy / b.bal_xy.error, b.mismatch_xy / b.in_xy.mean, b.bal_yx.mean,
      b.bal_yx.error, b.mismatch_yx, b.mismatch_yx / b.bal_yx.error, b.mismatch_yx / b.in_yx.mean);
  if (c.friction > 0.0)
    std::printf(
        "  tangential dissipation %.5e +- %.2e (%.3f of the dissipation), sliding "
        "fraction %.3f\n",
        b.tangential.mean, b.tangential.error, b.tangential.mean / b.out.mean, b.sliding.mean);
  return b;
}

class PowerBalance : public ::testing::TestWithParam<Case> {};

TEST_P(PowerBalance, ShearWorkEqualsDissipationPlusEnergyChange) {
  const Case c = GetParam();
  Simulation start = testing::prepared_packing(c.q, 300, c.inertial, c.phi, 2, c.friction);
  if (c.pair_damping)  // the dissipation then sums each contact's own b v_n^2
    start.set_pair_damping(contact::PairDampingParams::from_restitution(
        RunParams{}.restitution, RunParams{}.tangential_damping));
  ASSERT_EQ(start.frictional(), c.friction > 0.0);
  ASSERT_EQ(start.settings().control, ShearControl::Volume);
  ASSERT_EQ(start.settings().imposed_box_rate, 0.0);
  const Balance b = measure(start, c, 1.0);

  // The test measures something: positive shear work, measured to better
  // than 15 %, with the kinetic stress's share this case is meant to have.
  EXPECT_GT(b.in_xy.mean, 0.0);
  EXPECT_GT(b.out.mean, 0.0);
  EXPECT_LT(b.in_xy.error, 0.15 * b.in_xy.mean);
  EXPECT_GT(b.kin.mean, c.min_kinetic_share * b.in_xy.mean);
  // The balance, in both forms (frictional: at dt and dt / 2).
  std::vector<Balance> runs = {b};
  if (c.friction > 0.0) runs.push_back(measure(start, c, 0.5));
  for (const Balance& m : runs) {
    SCOPED_TRACE("dt / t_c = " + std::to_string(m.dt_over_tc));
    EXPECT_LE(std::abs(m.mismatch_xy), 4.0 * m.bal_xy.error);
    EXPECT_LE(std::abs(m.mismatch_yx), 4.0 * m.bal_yx.error);
    EXPECT_LE(std::abs(m.mismatch_xy), 3.0 * m.dt_over_tc * m.in_xy.mean);
    EXPECT_LE(std::abs(m.mismatch_yx), 3.0 * m.dt_over_tc * m.in_yx.mean);
  }
  if (c.friction == 0.0) {
    EXPECT_EQ(b.tangential.mean, 0.0);
    if (c.q == 1.0) {
      EXPECT_EQ(b.spin_term, 0.0);
      EXPECT_NEAR(b.in_xy.mean, b.in_yx.mean, 1e-9 * b.in_xy.mean) << "spheres: symmetric stress";
    }
    return;
  }
  // Friction carries a real share of the dissipation, and some contacts
  // slide while others stick: both parts of D_t are exercised.
  EXPECT_GT(b.tangential.mean, 0.2 * b.out.mean);
  EXPECT_LT(b.tangential.mean, b.out.mean);
  EXPECT_GT(b.sliding.mean, 0.05);
  EXPECT_LT(b.sliding.mean, 0.95);
}

INSTANTIATE_TEST_SUITE_P(
    VolumeControl, PowerBalance,
    ::testing::Values(Case{"spheres_dense", 1.0, 0.6, 0.1, 1.0, 2.0, -1.0},
                      Case{"rods_q2_dense", 2.0, 0.6, 0.1, 1.0, 2.0, -1.0},
                      Case{"spheres_dilute", 1.0, 0.3, 0.5, 2.0, 3.0, 0.1},
                      Case{"rods_q2_dilute", 2.0, 0.3, 0.5, 2.0, 3.0, 0.1},
                      Case{"spheres_dense_friction", 1.0, 0.55, 0.1, 1.0, 4.0, -1.0, 0.5},
                      Case{"rods_q2_dense_friction", 2.0, 0.55, 0.1, 1.0, 2.0, -1.0, 0.5},
                      Case{"rods_q2_dense_pair_damping", 2.0, 0.6, 0.1, 1.0, 2.0, -1.0, 0.0, true},
                      Case{"spheres_dense_friction_pair_damping", 1.0, 0.55, 0.1, 1.0, 4.0, -1.0,
                           0.5, true}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace rodflow
