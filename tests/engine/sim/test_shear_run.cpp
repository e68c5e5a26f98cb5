// The simulation protocol: parameter validation, determinism, stress and
// volume control, measured quantities of a short sheared run.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/shear_run.hpp"

namespace rodflow {
namespace {

RunParams small_run() {
  RunParams p;
  p.q = 1.0;
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.5;
  p.strain_average = 0.5;
  p.sample_strain = 0.02;
  return p;
}

// The message of the ParameterError thrown for p (empty if none).
std::string error_of(const RunParams& p) {
  try {
    validate(p);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(Validate, AcceptsTheDefaults) { EXPECT_EQ(error_of(RunParams{}), ""); }

TEST(Validate, RejectsBadValuesNamingThem) {
  RunParams p;
  p.q = 0.9;
  EXPECT_NE(error_of(p).find("aspect ratio q = 0.9"), std::string::npos) << error_of(p);
  p = RunParams{};
  p.inertial = 0.0;
  EXPECT_NE(error_of(p).find("inertial number I = 0"), std::string::npos);
  p = RunParams{};
  p.inertial = -1e-3;
  EXPECT_NE(error_of(p).find("inertial number I = -0.001 is not allowed: must be in (0, 1]"),
            std::string::npos)
      << error_of(p);
  p = RunParams{};
  p.restitution = 0.0;
  EXPECT_NE(error_of(p).find("restitution e = 0"), std::string::npos);
  p.restitution = 1.2;
  EXPECT_NE(error_of(p).find("(0, 1]"), std::string::npos);
  p = RunParams{};
  p.q = NAN;
  EXPECT_NE(error_of(p), "");
  p = RunParams{};
  p.dt_fraction = 0.0;
  EXPECT_NE(error_of(p).find("dt-fraction"), std::string::npos);
  p.dt_fraction = 0.3;  // known to blow up for rods: refused
  EXPECT_NE(error_of(p).find("dt-fraction = 0.3"), std::string::npos);
}

TEST(Validate, RejectsABoxSmallerThanTwiceTheLongestParticle) {
  RunParams p;
  p.q = 3.0;
  p.particles = 50;
  const std::string msg = error_of(p);
  EXPECT_NE(msg.find("twice the longest particle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particles = 50"), std::string::npos) << msg;
  // Passes the cube test but not after compression to a rod packing's
  // volume fraction (collapsed after the preparation before this check).
  p.particles = 130;
  const std::string dense = error_of(p);
  EXPECT_NE(dense.find("twice the longest particle"), std::string::npos) << dense;
  // The N the message suggests is accepted.
  const auto at = dense.find("use at least ");
  ASSERT_NE(at, std::string::npos) << dense;
  p.particles = std::stoul(dense.substr(at + 13));
  EXPECT_EQ(error_of(p), "") << "suggested N = " << p.particles;
  p.particles = 250;
  EXPECT_EQ(error_of(p), "");
}

TEST(ContactLaw, DampingAndCollisionTimeFromRestitution) {
  // docs/physics.md#damping-and-collision-time: e = 0.5, Q = 1: t_c = 1.6461, b = 0.22048 (m =
  // pi/6, m_eff = m/2).
  RunParams p;
  const auto c = contact_for(p);
  const double m_eff = 0.5 * M_PI / 6.0, ln_e = std::log(0.5);
  EXPECT_NEAR(c.collision_time, std::sqrt(M_PI * M_PI + ln_e * ln_e) * std::sqrt(m_eff), 1e-12);
  EXPECT_NEAR(c.damping, -2.0 * ln_e * std::sqrt(m_eff) / std::sqrt(M_PI * M_PI + ln_e * ln_e),
              1e-12);
  EXPECT_NEAR(c.collision_time, 1.6461, 1e-4);
  EXPECT_NEAR(c.damping, 0.22048, 1e-5);
}

TEST(ShearRun, IdenticalInputsGiveBitIdenticalOutputs) {
  const RunParams p = small_run();
  ShearRun a(p), b(p);
  while (!a.done()) a.advance(5000);
  while (!b.done()) b.advance(777);  // chunking must not matter
  ASSERT_EQ(a.series().columns.size(), b.series().columns.size());
  for (std::size_t k = 0; k < a.series().columns.size(); ++k) {
    ASSERT_EQ(a.series().columns[k].size(), b.series().columns[k].size());
    for (std::size_t i = 0; i < a.series().columns[k].size(); ++i)
      ASSERT_EQ(a.series().columns[k][i], b.series().columns[k][i]) << a.series().names[k];
  }
  EXPECT_EQ(a.total_steps(), b.total_steps());
}

TEST(ShearRun, DifferentSeedsGiveDifferentRuns) {
  RunParams p = small_run();
  ShearRun a(p);
  p.seed = 2;
  ShearRun b(p);
  while (!a.done()) a.advance(5000);
  while (!b.done()) b.advance(5000);
  EXPECT_NE(a.result().get("mu").mean, b.result().get("mu").mean);
}

TEST(ShearRun, ShortStressControlledRunGivesPhysicalValues) {
  RunParams p = small_run();
  p.particles = 200;
  p.strain_equilibrate = 1.0;
  p.strain_average = 2.0;
  ShearRun run(p);
  while (!run.done()) run.advance(10000);
  const auto r = run.result();
  // Sheared dense frictionless spheres at I = 0.1: dense, jammed-ish, a
  // positive friction coefficient; loose bounds, not numbers from a run.
  EXPECT_GT(r.get("phi").mean, 0.5);
  EXPECT_LT(r.get("phi").mean, 0.7);
  EXPECT_GT(r.get("mu").mean, 0.05);
  EXPECT_LT(r.get("mu").mean, 0.6);
  EXPECT_GT(r.get("z").mean, 2.0);
  EXPECT_LT(r.get("z").mean, 7.0);
  EXPECT_GE(r.get("z_nr").mean, r.get("z").mean);
  // The controller holds sigma_yy near -p_y (a short run, barely
  // equilibrated: 10 %; the slow group checks 1 % over a long run).
  EXPECT_NEAR(-r.get("syy").mean, p.pressure, 0.1 * p.pressure);
  // sigma is symmetric on average for spheres (no torques).
  EXPECT_NEAR(r.get("sxy").mean, r.get("syx").mean, 1e-12);
  // No shear banding: the velocity profile is linear within 10 % of the
  // velocity difference across the box.
  EXPECT_LT(r.profile_max_deviation, 0.1);
  EXPECT_EQ(r.samples, run.series().columns[0].size());
  EXPECT_GT(r.samples, 50u);
}

// The strain-based feedback holds sigma_yy where the elastic loop alone
// lags by strains of order one: the collisional end (I = 0.3) and a low
// p_y. Measured with the elastic loop only (controller_gain = 0) the same
// runs give -sigma_yy / p_y = 2.2 and 0.0 (the box dilates and stays loose).
TEST(ShearRun, StrainBasedControllerHoldsSigmaYyAtHighIAndLowPressure) {
  struct Case {
    double inertial, pressure;
  };
  for (const Case c : {Case{0.3, 1e-3}, Case{0.1, 1e-5}}) {
    RunParams p = small_run();
    p.particles = 200;
    p.inertial = c.inertial;
    p.pressure = c.pressure;
    p.strain_equilibrate = 1.0;
    p.strain_average = 1.0;
    ShearRun run(p);
    while (!run.done()) run.advance(10000);
    const auto r = run.result();
    EXPECT_NEAR(-r.get("syy").mean / p.pressure, 1.0, 0.03)
        << "I = " << c.inertial << ", p_y = " << c.pressure;
    p.controller_gain = 0.0;
    ShearRun lagging(p);
    while (!lagging.done()) lagging.advance(10000);
    EXPECT_GT(std::abs(-lagging.result().get("syy").mean / p.pressure - 1.0), 0.1)
        << "the elastic loop alone should lag here (else this test shows nothing)";
  }
}

// Automatic stopping on mu that finds its steady state within strain 0.5 or so.
RunParams target_run() {
  RunParams p = small_run();
  p.particles = 200;
  p.target_error = 0.01;
  p.strain_average = 0.5;
  p.strain_max = 20.0;
  return p;
}

ShearRun run_to_the_end(const RunParams& p) {
  ShearRun run(p);
  while (!run.done()) run.advance(20000);
  return run;
}

TEST(AutomaticStopping, StopsWhenTheErrorReachesTheTarget) {
  const RunParams p = target_run();
  const ShearRun run = run_to_the_end(p);
  const auto r = run.result();
  EXPECT_EQ(r.stop_reason, StopReason::TargetError);
  EXPECT_LE(r.get("mu").error, p.target_error);
  EXPECT_TRUE(r.get("mu").converged);
  EXPECT_GE(r.strain_averaged, p.strain_average);
  EXPECT_LT(r.strain_total, p.strain_max);
  EXPECT_NEAR(r.strain_total, r.strain_steady + r.strain_averaged, 0.02);
  // The averages cover only the samples from the detected steady state on.
  const auto& strain = run.series().column("strain");
  std::size_t steady = 0;
  while (strain[steady] < r.strain_steady) ++steady;
  EXPECT_EQ(r.samples, strain.size() - steady);
  EXPECT_GT(r.get("mu").mean, 0.05);
  // The histograms and the profile, reset whenever the steady start moves
  // later, also span the averaging strain at the stop.
  EXPECT_GE(run.strain_accumulated(), p.strain_average - 1e-9);
}

TEST(AutomaticStopping, TheDissipationMapHoldsTheAveragingStrainAtTheStop) {
  // Rods with a map: whatever the steady start did on the way, the stop
  // comes only when the map's samples (reset with the steady start) span
  // the averaging strain, so the map is never empty.
  RunParams p = small_run();
  p.q = 1.5;
  p.particles = 200;
  p.dissipation_map = DissipationMapMode::On;
  p.target_error = 0.02;
  p.strain_average = 0.5;
  p.strain_max = 20.0;
  ShearRun run(p);
  while (!run.done()) run.advance(20000);
  EXPECT_EQ(run.result().stop_reason, StopReason::TargetError);
  EXPECT_GE(run.strain_accumulated(), p.strain_average - 1e-9);
  double total = 0.0;
  for (double x : run.dissipation_map().power_density()) total += x;
  EXPECT_GT(total, 0.0);
}

TEST(AutomaticStopping, TheAveragesNeverBeginBeforeStrainSteadyMin) {
  // With strain_steady_min 1.5 the averages may not begin before 1.5.
  RunParams p = target_run();
  ASSERT_LT(run_to_the_end(p).result().strain_steady, 1.5)
      << "the minimum must bite (else this shows nothing)";
  p.strain_steady_min = 1.5;
  const ShearRun run = run_to_the_end(p);
  const auto r = run.result();
  EXPECT_EQ(r.stop_reason, StopReason::TargetError);
  EXPECT_GE(r.strain_steady, p.strain_steady_min);
  EXPECT_GE(r.strain_averaged, p.strain_average);
  const auto& strain = run.series().column("strain");
  std::size_t steady = 0;
  while (strain[steady] < r.strain_steady) ++steady;
  EXPECT_EQ(r.samples, strain.size() - steady);
  EXPECT_GE(run.strain_accumulated(), p.strain_average - 1e-9);
}

TEST(AutomaticStopping, ReportsAnUnreachableTargetAtTheMaximumStrain) {
  RunParams p = small_run();
  p.target_error = 1e-6;
  p.strain_average = 0.5;
  p.strain_max = 2.0;
  ShearRun run(p);
  while (!run.done()) run.advance(20000);
  const auto r = run.result();
  EXPECT_TRUE(r.stop_reason == StopReason::MaxStrain ||
              r.stop_reason == StopReason::MaxStrainNotSteady);
  EXPECT_GE(r.strain_total, p.strain_max);
  EXPECT_GT(r.get("mu").error, p.target_error);
}

TEST(AutomaticStopping, BadSettingsAreRefusedNamingThem) {
  RunParams p;
  p.target_error = 0.01;
  p.target_quantity = "viscosity";
  EXPECT_NE(error_of(p).find("target-quantity = 'viscosity'"), std::string::npos);
  p.target_quantity = "s";
  EXPECT_NE(error_of(p).find("spheres"), std::string::npos);
  p.target_quantity = "mu";
  p.strain_max = 1.0;
  EXPECT_NE(error_of(p).find("strain-max = 1"), std::string::npos);
  p.strain_max = 50.0;
  p.strain_steady_min = 44.5;  // 44.5 + 100 samples of 0.01 + strain_average 5 > 50
  EXPECT_NE(error_of(p).find("strain-steady-min = 44.5 is not allowed: must be <= strain-max - "
                             "strain-average - 1 (the steady-state detection's 100 samples of "
                             "sample-strain): 50 - 5 - 1"),
            std::string::npos)
      << error_of(p);
  p.strain_steady_min = 44.0;  // just room
  EXPECT_EQ(error_of(p), "");
  p.strain_steady_min = -1.0;
  EXPECT_NE(error_of(p).find("strain-steady-min = -1"), std::string::npos);
  p.strain_steady_min = 0.0;
  p.target_error = -1.0;
  EXPECT_NE(error_of(p).find("target-error = -1"), std::string::npos);
  p.target_error = 0.0;
  p.target_quantity = "anything";  // ignored without a target
  EXPECT_EQ(error_of(p), "");
  p.strain_steady_min = 2.0;  // but not a wait for a steady state that is assumed
  EXPECT_NE(error_of(p).find("strain-steady-min = 2 is not allowed: needs --target-error"),
            std::string::npos)
      << error_of(p);
}

TEST(ShearRun, VolumeControlKeepsTheVolumeFraction) {
  RunParams p = small_run();
  p.volume_fraction = 0.6;
  ShearRun run(p);
  while (!run.done()) run.advance(10000);
  const auto r = run.result();
  EXPECT_NEAR(r.get("phi").mean, 0.6, 1e-12);
  EXPECT_LT(r.get("phi").error, 1e-12);
  EXPECT_GT(-r.get("syy").mean, 0.0);
}

TEST(ShearRun, RodsReportOrientation) {
  RunParams p = small_run();
  p.q = 2.0;
  p.particles = 200;
  ShearRun run(p);
  while (!run.done()) run.advance(10000);
  const auto r = run.result();
  EXPECT_GE(r.get("s").mean, 0.0);
  EXPECT_LE(r.get("s").mean, 1.0);
  EXPECT_GT(r.get("theta_av").mean, -90.0);
  EXPECT_LT(r.get("theta_av").mean, 90.0);
  // The orientation pdf integrates to one over the 180 degrees.
  double integral = 0.0;
  const double width = 180.0 / static_cast<double>(r.theta_pdf.size());
  for (double v : r.theta_pdf) integral += v * width;
  EXPECT_NEAR(integral, 1.0, 1e-12);
}

}  // namespace
}  // namespace rodflow
