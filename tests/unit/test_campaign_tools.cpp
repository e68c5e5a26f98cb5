// The job runner's campaign tools: the cost model (steps and CPU from the
// parameters and the measured speed) and the CSV format of exported results.
#include <gtest/gtest.h>

#include <cmath>

#include "campaign_data.hpp"
#include "cost_model.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {
namespace {

RunParams small(double q, double inertial) {
  RunParams p;
  p.aspect_ratio = q;
  p.inertial_number = inertial;
  p.particles = 60;
  p.strain_equilibrate = 0.02;
  p.strain_average = 0.02;
  p.sample_strain = 0.005;
  return p;
}

TEST(CostModel, StepsForStrainIsStrainOverShearRateTimesDt) {
  // gamma_dot = I sqrt(p_y) (d = rho = 1), dt = dt_fraction t_c.
  RunParams p = small(1.0, 1e-2);
  const double dt = p.dt_fraction * contact_for(p).collision_time;
  EXPECT_NEAR(CostModel::steps_for_strain(p, 5.0), 5.0 / (1e-2 * std::sqrt(1e-3) * dt), 1e-6);
  // ... and a real run's shear phase takes that many steps.
  ShearRun run(p);
  while (!run.done()) run.advance(100000);
  const auto r = run.result();
  const double predicted = CostModel::steps_for_strain(p, r.strain_total);
  EXPECT_NEAR(static_cast<double>(r.steps - r.preparation_steps), predicted, 2.0);
}

TEST(CostModel, MeasuredSpeedAtTheSameQReplacesTheTable) {
  const RunParams p = small(2.0, 1e-3);
  const CostModel empty;
  const auto builtin = empty.estimate(p, true);
  const double steps = CostModel::steps_for_strain(p, p.strain_equilibrate + p.strain_average);
  EXPECT_NEAR(builtin.steps, steps, 1e-6 * steps);
  EXPECT_NEAR(builtin.cpu_seconds, steps * 60 / builtin_particle_steps_per_second(2.0),
              1e-9 * builtin.cpu_seconds);
  // A finished task at Q = 2 that ran at 1e6 particle-steps per CPU second.
  FinishedTask t;
  t.q = 2.0;
  t.inertial = 1e-2;
  t.particles = 500;
  t.steps = 2e6;
  t.cpu_seconds = 1000.0;
  const CostModel measured({t});
  const auto c = measured.estimate(p, true);
  EXPECT_NEAR(c.cpu_seconds, steps * 60 / 1e6, 1e-9 * c.cpu_seconds);
  EXPECT_NE(c.speed_from.find("measured"), std::string::npos);
  // At another Q: the table, scaled by how much slower this machine was.
  const auto other = measured.estimate(small(3.0, 1e-3), true);
  const double ratio = 1e6 / builtin_particle_steps_per_second(2.0);
  EXPECT_NEAR(other.cpu_seconds,
              CostModel::steps_for_strain(small(3.0, 1e-3), 0.04) * 60 /
                  (builtin_particle_steps_per_second(3.0) * ratio),
              1e-9 * other.cpu_seconds);
  // A cold start adds the preparation.
  EXPECT_GT(measured.estimate(p, false).steps, c.steps);
}

TEST(CostModel, TargetErrorStrainFromTheErrorDensityOfFinishedRuns) {
  RunParams p = small(2.0, 1e-3);
  p.target_error = 0.002;
  p.strain_average = 1.0;
  p.strain_max = 50.0;
  FinishedTask t;
  t.q = 2.0;
  t.inertial = 3e-3;
  t.particles = 500;
  t.steps = 1e6;
  t.cpu_seconds = 100;
  t.target = true;
  t.strain_steady = 1.5;
  t.strain_averaged = 4.0;
  t.error_density = 0.003 * 0.003 * 4.0 * 500;  // error 0.003 after strain 4 at N = 500
  const auto c = CostModel({t}).estimate(p, true);
  // error^2 strain N constant (0.018): 0.002 at N = 60 needs 0.018 / (0.002^2 * 60)
  // = 75 strain, capped at strain_max.
  EXPECT_DOUBLE_EQ(c.strain, 50.0);
  p.particles = 2000;  // 2.25 after the steady state at 1.5
  const auto big = CostModel({t}).estimate(p, true);
  EXPECT_NEAR(big.strain, 1.5 + 0.018 / (0.002 * 0.002 * 2000), 1e-9);
  EXPECT_DOUBLE_EQ(big.strain_max, 50.0);
  p.particles = 20000;  // 0.225 < strain_average: at least strain_average
  EXPECT_NEAR(CostModel({t}).estimate(p, true).strain, 1.5 + 1.0, 1e-9);
}

TEST(CampaignCsv, FieldsRoundTripThroughQuoting) {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"hi\"", "two\nlines", "", "{\"q\": 2}"};
  std::string line;
  for (std::size_t k = 0; k < fields.size(); ++k) line += (k ? "," : "") + csv_field(fields[k]);
  const std::string text = "h1,h2,h3,h4,h5,h6\n" + line + "\r\n";
  const auto rows = parse_csv(text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], fields);
}

TEST(CampaignCsv, ATruncatedQuotedFieldIsAnErrorNamingItsLine) {
  try {
    parse_csv("a,b\n1,\"{\"\"q\"\": 2\n");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

TEST(CostModel, DurationsAreReadable) {
  EXPECT_EQ(format_duration(42), "42s");
  EXPECT_EQ(format_duration(600), "10m");
  EXPECT_EQ(format_duration(3 * 3600 + 12 * 60 + 5), "3h12m");
}

}  // namespace
}  // namespace rodflow::jobrunner
