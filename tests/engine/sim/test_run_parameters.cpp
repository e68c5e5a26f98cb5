// The vocabulary of run parameters (sim/run_parameters.hpp): consistent
// entries, and validate() refusing every number just outside its range by
// name, accepting it at a closed bound.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "sim/run_parameters.hpp"

namespace rodflow {
namespace {

std::string error_of(const RunParams& p) {
  try {
    validate(p);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(RunParameters, KeysOptionsAndLabelsAreUnique) {
  std::set<std::string> keys, options;
  for (const auto& p : kParameters) {
    EXPECT_TRUE(keys.insert(std::string(p.key)).second) << p.key;
    EXPECT_TRUE(options.insert(option_name(p)).second) << p.key;
    EXPECT_FALSE(p.meaning.empty()) << p.key;
    EXPECT_FALSE(p.unit.empty()) << p.key;
    const bool number = p.kind == ParamKind::Real || p.kind == ParamKind::Integer;
    EXPECT_EQ(number, !std::holds_alternative<std::monostate>(p.member)) << p.key;
  }
  EXPECT_EQ(option_name(*find_parameter("strain_average")), "--strain-average");
  EXPECT_EQ(find_parameter("no_such"), nullptr);
}

TEST(RunParameters, GetAndSetReachTheField) {
  RunParams p;
  set_number(p, *find_parameter("restitution"), 0.25);
  EXPECT_EQ(p.restitution, 0.25);
  set_number(p, *find_parameter("theta_bins"), 12);
  EXPECT_EQ(p.theta_bins, 12);
  set_number(p, *find_parameter("seed"), 77);
  EXPECT_EQ(p.seed, 77u);
  EXPECT_EQ(get_number(p, *find_parameter("particles")), static_cast<double>(p.particles));
}

TEST(RunParameters, RangeText) {
  EXPECT_EQ(range_text(*find_parameter("restitution")), "(0, 1]");
  EXPECT_EQ(range_text(*find_parameter("pressure")), "(0, 1] k / d");
  EXPECT_EQ(range_text(*find_parameter("strain_equilibrate")), ">= 0");
  EXPECT_EQ(range_text(*find_parameter("volume_fraction")), "[0, 0.9); 0: stress control");
}

// Each number just beyond a bound is refused with its label and value; an
// open bound itself too, a closed one accepted.
TEST(RunParameters, ValidateRefusesEveryNumberOutsideItsRange) {
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    for (const auto& [bound, sign] : {std::pair{info.lo, -1.0}, std::pair{info.hi, 1.0}}) {
      if (!std::isfinite(bound.value)) continue;
      if (info.key == "seed" && sign > 0) continue;  // the type's own limit
      const double step =
          info.kind == ParamKind::Integer ? 1.0 : 1e-6 * std::max(1.0, std::abs(bound.value));
      RunParams p;
      p.particles = 2000;  // big enough a box for every Q
      // Those of automatic stopping are checked when it is on.
      if (info.hash == InHash::WithTargetError) p.target_error = 0.01;
      // Those of friction when it is on.
      if (info.hash == InHash::WithFriction) p.friction = 0.1;
      const double outside = bound.open ? bound.value : bound.value + sign * step;
      if (info.kind == ParamKind::Integer && outside < 0) continue;  // unsigned fields
      set_number(p, info, outside);
      const std::string e = error_of(p);
      EXPECT_NE(e.find(std::string(info.label) + " = "), std::string::npos)
          << info.key << " = " << outside << ": " << e;
    }
  }
  RunParams p;
  p.strain_max = 2e6;  // without automatic stopping not part of the run: not checked
  EXPECT_EQ(error_of(p), "");
  p.strain_max = 100;
  p.restitution = 1.0;  // closed bound
  EXPECT_EQ(error_of(p), "");
  p.pressure = 0.0;  // open bound
  EXPECT_NE(error_of(p).find("pressure p_y = 0 is not allowed: must be in (0, 1] k / d"),
            std::string::npos)
      << error_of(p);
}

TEST(RunParameters, HashRules) {
  RunParams p;
  EXPECT_TRUE(in_canonical_json(*find_parameter("q"), p));
  EXPECT_FALSE(in_canonical_json(*find_parameter("target_error"), p));
  EXPECT_FALSE(in_canonical_json(*find_parameter("snapshot_strain"), p));
  p.target_error = 0.01;
  p.snapshot_strain = 0.5;
  EXPECT_TRUE(in_canonical_json(*find_parameter("target_quantity"), p));
  EXPECT_TRUE(in_canonical_json(*find_parameter("strain_max"), p));
  EXPECT_TRUE(in_canonical_json(*find_parameter("snapshot_strain"), p));
}

}  // namespace
}  // namespace rodflow
