// The vocabulary of output quantities (observe/quantities.hpp): the table is
// consistent, and a run samples exactly its entries, every one computed.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "observe/quantities.hpp"
#include "sim/shear_run.hpp"

namespace rodflow {
namespace {

using observe::kQuantities;

TEST(Quantities, NamesAndColumnsAreUniqueIdentifiers) {
  std::set<std::string_view> names, columns;
  for (const auto& q : kQuantities) {
    EXPECT_TRUE(names.insert(q.name).second) << q.name;
    if (!q.column.empty()) {
      EXPECT_TRUE(columns.insert(q.column).second) << q.column;
    }
    for (std::string_view s : {q.name, q.column})
      for (char c : s)
        EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_' || (c >= '0' && c <= '9')) << s;
    EXPECT_FALSE(q.unit.empty()) << q.name;
    EXPECT_FALSE(q.meaning.empty()) << q.name;
  }
}

TEST(Quantities, StrainIsTheFirstColumnAndTheOnlyAxis) {
  EXPECT_EQ(kQuantities[0].name, "strain");
  for (std::size_t k = 0; k < kQuantities.size(); ++k)
    EXPECT_EQ(kQuantities[k].sampling == observe::Sampling::Axis, k == 0) << kQuantities[k].name;
}

TEST(Quantities, TargetsWatchedAndFittedOnesAreResults) {
  for (const auto& q : kQuantities) {
    if (q.target || q.fit != observe::QuasiStaticFit::None) {
      EXPECT_FALSE(q.column.empty()) << q.name << " needs a results column";
    }
    if (q.watched) {
      EXPECT_EQ(q.sampling, observe::Sampling::Average) << q.name;
    }
  }
}

TEST(Quantities, LookupByName) {
  EXPECT_EQ(observe::quantity_index("strain"), 0);
  EXPECT_EQ(observe::quantity_index("no such"), -1);
  EXPECT_EQ(observe::find_quantity("no such"), nullptr);
  static_assert(observe::qi("mu") == 1);
  EXPECT_EQ(observe::find_quantity("theta_av")->unit, "degree");
  EXPECT_FALSE(observe::applies_to(*observe::find_quantity("s"), 1.0, 0.0));
  EXPECT_TRUE(observe::applies_to(*observe::find_quantity("s"), 1.5, 0.0));
  EXPECT_TRUE(observe::applies_to(*observe::find_quantity("mu"), 1.0, 0.0));
  for (const char* name : {"sliding_fraction", "mobilisation", "dissipation_t"}) {
    const observe::QuantityInfo& q = *observe::find_quantity(name);
    EXPECT_FALSE(observe::applies_to(q, 2.0, 0.0)) << name;
    EXPECT_TRUE(observe::applies_to(q, 1.0, 0.5)) << name;
    EXPECT_FALSE(observe::recorded_for(q, 0.0)) << name;
    EXPECT_TRUE(observe::recorded_for(q, 0.5)) << name;
  }
  // Rods-only quantities are recorded (as 0) for spheres, as they always were.
  EXPECT_TRUE(observe::recorded_for(*observe::find_quantity("s"), 0.0));
  EXPECT_EQ(observe::joined_names(observe::is_fitted), "mu, n1, n2, phi, z");
}

// A short run of Q and mu_p: its series has one column per entry it records
// (recorded_for: all but the frictional ones without friction), in the
// table's order, and every sample of every column is a finite number
// (record_sample fills each one: a forgotten computation would be NaN).
void expect_sampled(double q, double friction = 0.0) {
  RunParams p;
  p.q = q;
  p.friction = friction;
  p.inertial = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.2;
  p.strain_average = 0.2;
  p.sample_strain = 0.02;
  ShearRun run(p);
  while (!run.done()) run.advance(100000);
  const TimeSeries& s = run.series();
  std::vector<std::string_view> recorded;
  for (const auto& info : kQuantities)
    if (observe::recorded_for(info, friction)) recorded.push_back(info.name);
  EXPECT_EQ(recorded.size(), friction > 0.0 ? kQuantities.size() : kQuantities.size() - 3);
  ASSERT_EQ(s.names.size(), recorded.size());
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    EXPECT_EQ(s.names[k], recorded[k]);
    ASSERT_FALSE(s.columns[k].empty());
    for (double v : s.columns[k]) ASSERT_TRUE(std::isfinite(v)) << s.names[k] << " at Q = " << q;
  }
  // Every averaged entry it records has an estimate of the same name, and
  // only those.
  const RunResult r = run.result();
  EXPECT_EQ(r.estimates.size(), recorded.size() - 1);
  for (const auto& info : kQuantities) {
    if (info.sampling != observe::Sampling::Average || !observe::recorded_for(info, friction))
      continue;
    EXPECT_TRUE(std::isfinite(r.get(std::string(info.name)).mean)) << info.name;
  }
  if (friction > 0.0) {
    // The measures of friction are what they say: fractions in [0, 1], a
    // tangential dissipation that is part of the total.
    const double sliding = r.get("sliding_fraction").mean, mob = r.get("mobilisation").mean;
    EXPECT_GE(sliding, 0.0);
    EXPECT_LE(sliding, mob + 1e-12) << "a sliding contact is fully mobilised";
    EXPECT_GT(mob, 0.0);
    EXPECT_LE(mob, 1.0 + 1e-12);
    EXPECT_GT(r.get("dissipation_t").mean, 0.0);
    EXPECT_LT(r.get("dissipation_t").mean, r.get("dissipation").mean);
  }
}

TEST(Quantities, ARunSamplesEveryEntryForSpheres) { expect_sampled(1.0); }
TEST(Quantities, ARunSamplesEveryEntryForRods) { expect_sampled(1.5); }
TEST(Quantities, AFrictionalRunSamplesEveryEntryForSpheres) { expect_sampled(1.0, 0.5); }
TEST(Quantities, AFrictionalRunSamplesEveryEntryForRods) { expect_sampled(1.5, 0.5); }

TEST(Quantities, TargetQuantitiesComeFromTheTable) {
  RunParams p;
  p.target_error = 0.01;
  p.strain_max = 10;
  p.friction = 0.5;
  for (const auto& q : kQuantities) {
    p.target_quantity = std::string(q.name);
    p.q = 1.5;
    bool ok = true;
    try {
      validate(p);
    } catch (const ParameterError&) {
      ok = false;
    }
    EXPECT_EQ(ok, q.target) << q.name;
  }
  // A measure of friction is no target without friction.
  p.friction = 0.0;
  p.target_quantity = "sliding_fraction";
  try {
    validate(p);
    FAIL() << "sliding_fraction was accepted as the target of a frictionless run";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("without friction"), std::string::npos) << e.what();
  }
  p.target_quantity = "velocity";
  try {
    validate(p);
    FAIL() << "an unknown target quantity was accepted";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("mu, n1, n2, phi, z, p, theta_av, s"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rodflow
