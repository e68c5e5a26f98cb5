// The vocabulary of output quantities (observe/quantities.hpp): the table is
// consistent, and a run samples exactly its entries, every one computed.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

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
  EXPECT_FALSE(observe::applies_to(*observe::find_quantity("s"), 1.0));
  EXPECT_TRUE(observe::applies_to(*observe::find_quantity("s"), 1.5));
  EXPECT_TRUE(observe::applies_to(*observe::find_quantity("mu"), 1.0));
  EXPECT_EQ(observe::joined_names(observe::is_fitted), "mu, n1, n2, phi, z");
}

// A short run of Q: its series has one column per entry, in order, and
// every sample of every column is a finite number (record_sample fills
// each one: a forgotten computation would be NaN).
void expect_sampled(double q) {
  RunParams p;
  p.aspect_ratio = q;
  p.inertial_number = 0.1;
  p.particles = 150;
  p.strain_equilibrate = 0.2;
  p.strain_average = 0.2;
  p.sample_strain = 0.02;
  ShearRun run(p);
  while (!run.done()) run.advance(100000);
  const TimeSeries& s = run.series();
  ASSERT_EQ(s.names.size(), kQuantities.size());
  for (std::size_t k = 0; k < kQuantities.size(); ++k) {
    EXPECT_EQ(s.names[k], kQuantities[k].name);
    ASSERT_FALSE(s.columns[k].empty());
    for (double v : s.columns[k]) ASSERT_TRUE(std::isfinite(v)) << s.names[k] << " at Q = " << q;
  }
  // Every averaged entry has an estimate of the same name.
  const RunResult r = run.result();
  for (const auto& info : kQuantities) {
    if (info.sampling != observe::Sampling::Average) continue;
    EXPECT_TRUE(std::isfinite(r.get(std::string(info.name)).mean)) << info.name;
  }
}

TEST(Quantities, ARunSamplesEveryEntryForSpheres) { expect_sampled(1.0); }
TEST(Quantities, ARunSamplesEveryEntryForRods) { expect_sampled(1.5); }

TEST(Quantities, TargetQuantitiesComeFromTheTable) {
  RunParams p;
  p.target_error = 0.01;
  p.strain_max = 10;
  for (const auto& q : kQuantities) {
    p.target_quantity = std::string(q.name);
    p.aspect_ratio = 1.5;
    bool ok = true;
    try {
      validate(p);
    } catch (const ParameterError&) {
      ok = false;
    }
    EXPECT_EQ(ok, q.target) << q.name;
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
