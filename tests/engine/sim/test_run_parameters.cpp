// The vocabulary of run parameters (sim/run_parameters.hpp): consistent
// entries, and validate() refusing every number just outside its range by
// name, accepting it at a closed bound.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "observe/quantities.hpp"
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

// A label is unique and spells its key, as the option (dashes) or in words
// (spaces), so that a message's name leads to the key to change.
TEST(RunParameters, LabelsAreUniqueAndSpellTheirKey) {
  std::set<std::string> labels;
  for (const auto& p : kParameters) {
    const std::string label(p.label);
    EXPECT_TRUE(labels.insert(label).second) << label;
    std::string dashes(p.key), spaces(p.key);
    for (char& c : dashes)
      if (c == '_') c = '-';
    for (char& c : spaces)
      if (c == '_') c = ' ';
    EXPECT_TRUE(label.find(dashes) != std::string::npos || label.find(spaces) != std::string::npos)
        << p.key << ": " << label;
  }
}

// Every default (RunParams{}) and every legacy default lies in its range,
// and the default choices are allowed ones.
TEST(RunParameters, DefaultsLieInsideTheirRanges) {
  const RunParams d;
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    EXPECT_NO_THROW(check_range(info, get_number(d, info))) << info.key;
    if (!std::isnan(info.legacy_default)) {
      EXPECT_NO_THROW(check_range(info, info.legacy_default)) << info.key;
    }
  }
  EXPECT_EQ(d.path, PathChoice::Auto);
  const observe::QuantityInfo* target = observe::find_quantity(d.target_quantity);
  ASSERT_NE(target, nullptr);
  EXPECT_TRUE(target->target);
  EXPECT_TRUE(observe::applies_to(*target, d.q, d.friction));
  EXPECT_EQ(error_of(d), "");
}

// The number after "label = " in a refusal.
double value_in(const std::string& message, const std::string& label) {
  const auto at = message.find(label + " = ");
  if (at == std::string::npos) return std::nan("");
  std::istringstream in(message.substr(at + label.size() + 3));
  double v = std::nan("");
  in >> v;
  return v;
}

// A value well outside each finite bound is refused naming the label, the
// value and the range: both bounds, each with its bracket ("[" closed, "("
// open), and the unit.
TEST(RunParameters, ARefusalNamesTheKeyTheValueAndTheRange) {
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    for (const auto& [bound, sign] : {std::pair{info.lo, -1.0}, std::pair{info.hi, 1.0}}) {
      if (!std::isfinite(bound.value)) continue;
      const double outside =
          bound.open ? bound.value : bound.value + sign * std::max(1.0, std::abs(bound.value));
      std::string e;
      try {
        check_range(info, outside);
      } catch (const ParameterError& err) {
        e = err.what();
      }
      SCOPED_TRACE(std::string(info.key) + " = " + short_number(outside) + ": " + e);
      ASSERT_FALSE(e.empty()) << "accepted";
      EXPECT_EQ(value_in(e, std::string(info.label)), outside);
      EXPECT_NE(e.find("is not allowed: must be"), std::string::npos);
      // Integers are shown whole, reals to 6 significant digits.
      const auto text = [&](double x) {
        return info.kind == ParamKind::Integer ? std::to_string(static_cast<long long>(x))
                                               : short_number(x);
      };
      const std::string lo = text(info.lo.value), hi = text(info.hi.value);
      if (std::isfinite(info.lo.value) && std::isfinite(info.hi.value)) {
        EXPECT_NE(e.find((info.lo.open ? "(" : "[") + lo + ", " + hi + (info.hi.open ? ")" : "]")),
                  std::string::npos);
      } else if (std::isfinite(info.lo.value)) {
        EXPECT_NE(e.find((info.lo.open ? "> " : ">= ") + lo), std::string::npos);
      } else {
        EXPECT_NE(e.find((info.hi.open ? "< " : "<= ") + hi), std::string::npos);
      }
      if (info.unit != "1") {
        EXPECT_NE(e.find(std::string(info.unit)), std::string::npos);
      }
    }
  }
}

// The value a refusal shows is the value refused: one just beyond a closed
// bound must not read as the bound itself.
// (Once shown with 6 digits: restitution = 1.0000001 was refused as
// "restitution e = 1 is not allowed: must be in (0, 1]".)
TEST(RunParameters, TheValueARefusalShowsIsOutsideTheRange) {
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real) continue;
    for (const auto& [bound, sign] : {std::pair{info.lo, -1.0}, std::pair{info.hi, 1.0}}) {
      if (!std::isfinite(bound.value) || bound.open) continue;
      const double outside = bound.value + sign * 1e-7 * std::max(1.0, std::abs(bound.value));
      try {
        check_range(info, outside);
        ADD_FAILURE() << info.key << " = " << outside << " accepted";
      } catch (const ParameterError& e) {
        const double shown = value_in(e.what(), std::string(info.label));
        EXPECT_TRUE(sign < 0 ? shown < bound.value : shown > bound.value)
            << info.key << " = " << outside << ": " << e.what();
      }
    }
  }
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

// damping_mass enters the canonical JSON (and so the task hash) only when it
// is not the default: every task of "mean" keeps its hash.
TEST(RunParameters, DampingMassEntersTheHashOnlyWhenNotTheDefault) {
  const ParamInfo& info = *find_parameter("damping_mass");
  EXPECT_EQ(info.kind, ParamKind::Choice);
  EXPECT_EQ(info.hash, InHash::UnlessDefault);
  EXPECT_EQ(&info, &kParameters.back()) << "a new key goes at the end";
  RunParams p;
  EXPECT_EQ(info.get_text(p), "mean");
  EXPECT_FALSE(in_canonical_json(info, p));
  EXPECT_FALSE(pair_damping_for(p).on);
  ASSERT_TRUE(info.set_text(p, "pair"));
  EXPECT_EQ(p.damping_mass, DampingMass::Pair);
  EXPECT_TRUE(in_canonical_json(info, p));
  EXPECT_TRUE(pair_damping_for(p).on);
  EXPECT_NO_THROW(validate(p));
  ASSERT_TRUE(info.set_text(p, "mean"));
  EXPECT_FALSE(in_canonical_json(info, p));
  // A name not allowed is refused and leaves the value.
  p.damping_mass = DampingMass::Pair;
  EXPECT_FALSE(info.set_text(p, "reduced"));
  EXPECT_FALSE(info.set_text(p, ""));
  EXPECT_EQ(p.damping_mass, DampingMass::Pair);
  EXPECT_EQ(info.choices(), "mean, pair");
}

}  // namespace
}  // namespace rodflow
