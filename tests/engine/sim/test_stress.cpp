// Stability stress tests (label "stress", not in the default run:
// `ctest -L stress`, about 5 minutes on one core). Every corner of the
// parameter space either runs stably (finite results, bounded kinetic
// energy, sigma_yy held at -p_y, a linear velocity profile) or stops with
// the blow-up guard's error, or is refused by validation; none returns a
// garbage result. scripts/stress_test.sh prints the same corners as a table
// through the command line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim/packing.hpp"
#include "sim/shear_run.hpp"
#include "sim/simulation.hpp"
#include "system/shape.hpp"

namespace rodflow {
namespace {

enum class Expect { Stable, BlowUp, Refused, StableOrBlowUp };

struct Case {
  const char* name;
  Expect expect;
  RunParams p;
  // e = 1 dissipates nothing: the shear work heats the flow without end (no
  // steady state, physically), so sigma_yy trails the rising pressure.
  double syy_tolerance = 0.05;
};

RunParams base() {
  RunParams p;
  p.inertial = 0.1;
  p.particles = 200;
  p.strain_equilibrate = 1.5;
  p.strain_average = 1.0;
  return p;
}

template <class F>
Case make(const char* name, Expect e, F&& edit) {
  RunParams p = base();
  edit(p);
  return {name, e, p, p.restitution == 1.0 ? 0.15 : 0.05};
}

// Runs one case and checks its outcome; returns a line for the log.
void check_case(const Case& c) {
  SCOPED_TRACE(c.name);
  try {
    ShearRun run(c.p);
    while (!run.done()) run.advance(20000);
    const RunResult r = run.result();
    ASSERT_TRUE(c.expect == Expect::Stable || c.expect == Expect::StableOrBlowUp)
        << "expected the guard or a refusal, but it ran";
    for (const auto& e : r.estimates) {
      EXPECT_TRUE(std::isfinite(e.value.mean) && std::isfinite(e.value.error)) << e.name;
    }
    const double p_y = c.p.pressure;
    // Kinetic energy per particle: velocity fluctuations of order
    // gamma_dot d, so of order I^2 p_y d^3: p_y is a generous bound.
    EXPECT_LT(r.get("ke").mean, p_y) << "kinetic energy per particle";
    if (c.p.volume_fraction <= 0.0) {
      EXPECT_NEAR(-r.get("syy").mean / p_y, 1.0, c.syy_tolerance) << "sigma_yy not held";
    }
    EXPECT_LT(r.profile_max_deviation, 0.2) << "velocity profile not linear";
    std::printf("| %s | stable | mu %.3g, phi %.3g, -sigma_yy/p_y %.3g, ke/p_y %.2g |\n", c.name,
                r.get("mu").mean, r.get("phi").mean, -r.get("syy").mean / p_y,
                r.get("ke").mean / p_y);
  } catch (const NumericalBlowUp& e) {
    EXPECT_TRUE(c.expect == Expect::BlowUp || c.expect == Expect::StableOrBlowUp)
        << "unexpected blow-up: " << e.what();
    EXPECT_NE(std::string(e.what()).find("step"), std::string::npos) << e.what();
    std::printf("| %s | blow-up reported | %s |\n", c.name, e.what());
  } catch (const ParameterError& e) {
    EXPECT_EQ(c.expect, Expect::Refused) << "unexpected refusal: " << e.what();
    std::printf("| %s | refused | %s |\n", c.name, e.what());
  }
}

class Corners : public ::testing::TestWithParam<Case> {};

TEST_P(Corners, StableOrReported) { check_case(GetParam()); }

// clang-format off
INSTANTIATE_TEST_SUITE_P(Stress, Corners, ::testing::Values(
    make("spheres I = 0.3", Expect::Stable, [](RunParams& p) { p.inertial = 0.3; }),
    make("rods Q = 2, I = 0.3", Expect::Stable, [](RunParams& p) {
      p.q = 2; p.inertial = 0.3; p.particles = 300; }),
    make("spheres I = 1e-3", Expect::Stable, [](RunParams& p) {
      p.inertial = 1e-3; p.strain_equilibrate = 0.5; p.strain_average = 0.3; }),
    make("dt = t_c/5", Expect::Stable, [](RunParams& p) { p.dt_fraction = 0.2; }),
    make("dt = t_c/4", Expect::Stable, [](RunParams& p) { p.dt_fraction = 0.25; }),
    make("rods Q = 2, dt = t_c/5", Expect::Stable, [](RunParams& p) {
      p.q = 2; p.particles = 300; p.dt_fraction = 0.2; }),
    make("dt = t_c/3 refused", Expect::Refused, [](RunParams& p) { p.dt_fraction = 1.0 / 3; }),
    make("e = 0.05", Expect::Stable, [](RunParams& p) { p.restitution = 0.05; }),
    make("e = 1 (no damping)", Expect::Stable, [](RunParams& p) { p.restitution = 1.0; }),
    make("rods Q = 2, e = 1", Expect::Stable, [](RunParams& p) {
      p.q = 2; p.particles = 300; p.restitution = 1.0; }),
    make("p_y = 1e-5", Expect::Stable, [](RunParams& p) { p.pressure = 1e-5; }),
    make("p_y = 1e-1", Expect::Stable, [](RunParams& p) { p.pressure = 1e-1; }),
    make("p_y = 0.5, dt = t_c/4", Expect::BlowUp, [](RunParams& p) {
      p.pressure = 0.5; p.dt_fraction = 0.25; }),
    make("Q = 6", Expect::Stable, [](RunParams& p) { p.q = 6; p.particles = 500; }),
    make("N = 50 spheres", Expect::Stable, [](RunParams& p) { p.particles = 50; }),
    make("N = 20000 spheres", Expect::Stable, [](RunParams& p) {
      p.particles = 20000; p.strain_equilibrate = 0.3; p.strain_average = 0.2; }),
    make("box barely larger (Q = 3, N = 250)", Expect::Stable, [](RunParams& p) {
      p.q = 3; p.particles = 250; }),
    make("box too small after compression (Q = 3, N = 130)", Expect::Refused, [](RunParams& p) {
      p.q = 3; p.particles = 130; }),
    make("box too small (Q = 3, N = 100)", Expect::Refused, [](RunParams& p) {
      p.q = 3; p.particles = 100; }),
    make("overcompressed, phi = 0.85 (volume control)", Expect::StableOrBlowUp,
         [](RunParams& p) { p.volume_fraction = 0.85; })),
    [](const ::testing::TestParamInfo<Case>& info) {
      std::string s;
      for (const char* c = info.param.name; *c; ++c)
        s += std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_';
      return s;
    });
// clang-format on

// Initial overlaps, set up by hand: two spheres pushed into each other.
Simulation two_spheres(double overlap_fraction) {
  Particles p;
  p.resize(2);
  for (std::size_t i = 0; i < 2; ++i) {
    p.radius[i] = 0.5;
    p.half_length[i] = 0.0;
    p.mass[i] = shape::volume(0.5, 0.0);
    p.inv_mass[i] = 1.0 / p.mass[i];
    const auto in = shape::inertia(0.5, 0.0);
    p.i_par[i] = in.parallel;
    p.i_perp[i] = in.perpendicular;
    p.q[i] = Quat::Identity();
    p.v[i] = Vec3::Zero();
    p.ang_mom[i] = Vec3::Zero();
  }
  const double d = 1.0 - overlap_fraction * 0.5;  // overlap_fraction of the radius
  p.x[0] = Vec3(5.0, 5.0, 5.0);
  p.x[1] = Vec3(5.0 + d, 5.0, 5.0);
  const auto c = contact::NormalContactParams::from_restitution(1.0, 0.5, 0.5 * p.mass[0]);
  StepSettings s;
  s.dt = c.collision_time / 100.0;
  s.control = ShearControl::Volume;
  return Simulation(std::move(p), geometry::ShearedBox{10.0, 10.0, 10.0, 0.0}, c, s,
                    ShapePath::Sphere);
}

TEST(InitialOverlap, ModerateOverlapSeparatesWithBoundedEnergy) {
  Simulation sim = two_spheres(0.3);
  const double stored = sim.potential_energy();
  ASSERT_GT(stored, 0.0);
  for (int k = 0; k < 2000; ++k) sim.step(false);
  // Pushed apart by the spring, damped: out of contact, with less kinetic
  // energy than the overlap stored.
  EXPECT_EQ(sim.potential_energy(), 0.0);
  EXPECT_GT(sim.kinetic_energy(), 0.0);
  EXPECT_LT(sim.kinetic_energy(), stored);
}

TEST(InitialOverlap, OverlapBeyondTheLimitIsReportedAtOnce) {
  try {
    // Limit 0.5 of the smaller radius: the first force evaluation, in the
    // constructor, reports it.
    Simulation sim = two_spheres(0.6);
    sim.step(false);
    FAIL() << "no blow-up reported";
  } catch (const NumericalBlowUp& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("overlap of particles 0 and 1"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace rodflow
