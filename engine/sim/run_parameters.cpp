#include "sim/run_parameters.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "observe/quantities.hpp"
#include "observe/steady_state.hpp"
#include "system/shape.hpp"

namespace rodflow {

std::string short_number(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

namespace {

// x as short_number does where that reads back as x, else with as many
// digits as it takes (up to 17): a refused value never reads as a bound.
std::string exact_number(double x) {
  std::string text = short_number(x);
  for (int digits = 7; digits <= 17 && std::strtod(text.c_str(), nullptr) != x; ++digits) {
    std::ostringstream os;
    os.precision(digits);
    os << x;
    text = os.str();
  }
  return text;
}

// A value of this parameter as text: integers whole, reals short_number.
std::string value_text(const ParamInfo& info, double x) {
  if (info.kind == ParamKind::Integer && std::isfinite(x) && std::abs(x) < 9e18)
    return std::to_string(static_cast<long long>(x));
  return short_number(x);
}

}  // namespace

const ParamInfo* find_parameter(std::string_view key) noexcept {
  for (const auto& p : kParameters)
    if (p.key == key) return &p;
  return nullptr;
}

std::string option_name(const ParamInfo& p) {
  std::string s = "--" + std::string(p.key);
  for (char& c : s)
    if (c == '_') c = '-';
  return s;
}

double get_number(const RunParams& p, const ParamInfo& info) {
  return std::visit(
      [&](auto m) -> double {
        if constexpr (std::is_same_v<decltype(m), std::monostate>) {
          return std::numeric_limits<double>::quiet_NaN();
        } else {
          return static_cast<double>(p.*m);
        }
      },
      info.member);
}

std::string path_text(const RunParams& p) { return p.path == PathChoice::Rod ? "rod" : "auto"; }
bool set_path(RunParams& p, std::string_view v) {
  if (v != "rod" && v != "auto") return false;
  p.path = v == "rod" ? PathChoice::Rod : PathChoice::Auto;
  return true;
}
std::string path_choices() { return "auto, rod"; }

std::string dissipation_map_text(const RunParams& p) {
  return p.dissipation_map == DissipationMapMode::On ? "1" : "0";
}
bool set_dissipation_map(RunParams& p, std::string_view v) {
  if (v != "0" && v != "1") return false;
  p.dissipation_map = v == "1" ? DissipationMapMode::On : DissipationMapMode::Off;
  return true;
}
std::string switch_choices() { return "0, 1"; }

std::string target_quantity_text(const RunParams& p) { return p.target_quantity; }
bool set_target_quantity(RunParams& p, std::string_view v) {
  const auto* q = observe::find_quantity(v);
  if (q == nullptr || !observe::is_target(*q)) return false;
  p.target_quantity = std::string(v);
  return true;
}
std::string target_quantity_choices() { return observe::joined_names(observe::is_target); }

std::string damping_mass_text(const RunParams& p) {
  return p.damping_mass == DampingMass::Pair ? "pair" : "mean";
}
bool set_damping_mass(RunParams& p, std::string_view v) {
  if (v != "mean" && v != "pair") return false;
  p.damping_mass = v == "pair" ? DampingMass::Pair : DampingMass::Mean;
  return true;
}
std::string damping_mass_choices() { return "mean, pair"; }

long long get_integer(const RunParams& p, const ParamInfo& info) {
  return std::visit(
      [&](auto m) -> long long {
        if constexpr (std::is_same_v<decltype(m), std::monostate> ||
                      std::is_same_v<decltype(m), double RunParams::*>) {
          throw std::logic_error("parameter " + std::string(info.key) + " is not an integer");
        } else {
          return static_cast<long long>(p.*m);
        }
      },
      info.member);
}

void set_number(RunParams& p, const ParamInfo& info, double value) {
  std::visit(
      [&](auto m) {
        if constexpr (!std::is_same_v<decltype(m), std::monostate>) {
          using T = std::remove_reference_t<decltype(p.*m)>;
          p.*m = static_cast<T>(value);
        }
      },
      info.member);
}

std::string range_text(const ParamInfo& info) {
  const auto num = [&](double x) { return value_text(info, x); };
  std::string r;
  const bool lo = std::isfinite(info.lo.value), hi = std::isfinite(info.hi.value);
  if (lo && hi) {
    r = std::string(info.lo.open ? "(" : "[") + num(info.lo.value) + ", " + num(info.hi.value) +
        (info.hi.open ? ")" : "]");
  } else if (lo) {
    r = std::string(info.lo.open ? "> " : ">= ") + num(info.lo.value);
  } else if (hi) {
    r = std::string(info.hi.open ? "< " : "<= ") + num(info.hi.value);
  }
  if (info.unit != "1" && !r.empty()) {
    r += ' ';
    r += info.unit;
  }
  if (!info.note.empty()) {
    if (!r.empty()) r += "; ";
    r += info.note;
  }
  return r;
}

void check_range(const ParamInfo& info, double v) {
  const bool below = info.lo.open ? !(v > info.lo.value) : !(v >= info.lo.value);
  const bool above = info.hi.open ? !(v < info.hi.value) : !(v <= info.hi.value);
  if (!std::isfinite(v) || below || above) {
    const bool interval = std::isfinite(info.lo.value) && std::isfinite(info.hi.value);
    const std::string shown =
        info.kind == ParamKind::Integer ? value_text(info, v) : exact_number(v);
    throw ParameterError(std::string(info.label) + " = " + shown + " is not allowed: must be " +
                         (interval ? "in " : "") + range_text(info));
  }
}

bool in_canonical_json(const ParamInfo& info, const RunParams& p) {
  switch (info.hash) {
    case InHash::Always:
      return true;
    case InHash::WithTargetError:
      return p.target_error > 0.0;
    case InHash::WhenPositive:
      return get_number(p, info) > 0.0;
    case InHash::WithFriction:
      return p.friction > 0.0;
    case InHash::UnlessDefault: {
      static const RunParams defaults{};
      if (info.get_text != nullptr) return info.get_text(p) != info.get_text(defaults);
      return get_number(p, info) != get_number(defaults, info);
    }
  }
  return true;
}

namespace {

[[noreturn]] void bad(const std::string& key, double value, const std::string& allowed) {
  throw ParameterError(key + " = " + exact_number(value) + " is not allowed: " + allowed);
}

}  // namespace

double longest_particle(const RunParams& p) {
  return p.q * (1.0 + p.polydispersity * std::sqrt(3.0));
}

double box_side(const RunParams& p) {
  const double vmean = shape::volume(0.5, shape::half_length(0.5, p.q));
  // Mean volume over the uniform radius distribution scales as <r^3>.
  const double a = p.polydispersity * std::sqrt(3.0);
  const double r3 = (std::pow(1 + a, 4) - std::pow(1 - a, 4)) / (8 * a);  // <(r/R)^3>
  const double phi = p.volume_fraction > 0 ? p.volume_fraction : kPackingGuess;
  return std::cbrt(static_cast<double>(p.particles) * vmean * (a > 0 ? r3 : 1.0) / phi);
}

void validate(const RunParams& p) {
  // Every number within its range (the vocabulary's), in table order.
  // (Those of automatic stopping only when it is on: they mean nothing
  // otherwise and are not part of the task.)
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    if (info.hash == InHash::WithTargetError && p.target_error == 0.0) continue;
    if (info.hash == InHash::WithFriction && !(p.friction > 0.0)) continue;
    check_range(info, get_number(p, info));
  }
  // Then what depends on more than one parameter.
  if (p.sample_strain > p.strain_average)
    bad("sample-strain", p.sample_strain,
        "must be > 0 and <= strain-average (" + short_number(p.strain_average) + ")");
  if (p.dissipation_map == DissipationMapMode::On && p.q <= 1.0)
    bad("aspect ratio q", p.q, "the dissipation map needs Q > 1 (a sphere has no axis)");
  if (p.target_error > 0.0) {
    const observe::QuantityInfo* target = observe::find_quantity(p.target_quantity);
    if (target == nullptr || !target->target)
      throw ParameterError("target-quantity = '" + p.target_quantity + "' is not allowed: one of " +
                           observe::joined_names(observe::is_target));
    if (!observe::applies_to(*target, p.q, p.friction))
      throw ParameterError("target-quantity = '" + p.target_quantity + "' is not allowed " +
                           (target->applies == observe::Applies::Friction
                                ? std::string("without friction (friction = 0): no tangential "
                                              "force")
                                : std::string("for spheres (Q = 1): no orientation")));
    if (p.strain_max < p.strain_average)
      bad("strain-max", p.strain_max,
          "must be >= strain-average (" + short_number(p.strain_average) + ") and <= 1e6");
    // After the wait the detection needs its fewest samples, and the
    // averages (restarted there) strain-average more.
    constexpr std::size_t kDetectSamples = observe::kMserBatch * observe::kMserMinBatches;
    const double detect = static_cast<double>(kDetectSamples) * p.sample_strain;
    if (p.strain_steady_min > 0.0 && p.strain_steady_min + detect + p.strain_average > p.strain_max)
      bad("strain-steady-min", p.strain_steady_min,
          "must be <= strain-max - strain-average - " + short_number(detect) +
              " (the steady-state detection's " + std::to_string(kDetectSamples) +
              " samples of sample-strain): " + short_number(p.strain_max) + " - " +
              short_number(p.strain_average) + " - " + short_number(detect));
  }
  if (p.strain_steady_min > 0.0 && p.target_error == 0.0)
    bad("strain-steady-min", p.strain_steady_min,
        "needs --target-error (the fixed protocol averages after strain-equilibrate)");
  if (p.snapshot_strain > 0.0) {
    // Every frame holds the whole configuration: bound their number.
    const double span =
        p.target_error > 0.0 ? p.strain_max : p.strain_equilibrate + p.strain_average;
    if (span / p.snapshot_strain > 10000.0)
      bad("snapshot-strain", p.snapshot_strain,
          "must be >= " + short_number(span / 10000.0) +
              ": at most 10000 configurations over the run's "
              "shear strain of " +
              short_number(span));
  }
  // The minimum image must be unique for every listed pair: box sides of at
  // least twice (longest particle + skin).
  // Under stress control L_y shrinks from the cube of the packing guess to
  // the sheared packing's volume fraction: up to 0.66 for spheres, 0.75 for
  // 1 < Q <= 3 (campaign and stress test; Q = 3, N = 130 passed the cube
  // test and collapsed after the preparation). Longer rods pack loosely in
  // flow (Q = 6: 0.54 at I = 0.1), and there is too little data to bound
  // them: the cube test only, and the collapse check after the preparation.
  const double phi_dense = p.q == 1.0 ? 0.66 : (p.q <= 3.0 ? 0.75 : kPackingGuess);
  const double side = box_side(p), lmax = longest_particle(p) + p.skin;
  const double smallest =
      p.volume_fraction > 0.0 ? side : side * std::min(1.0, kPackingGuess / phi_dense);
  if (smallest < 2.0 * lmax) {
    // Smallest N whose box is twice that.
    const double need = static_cast<double>(p.particles) * std::pow(2.0 * lmax / smallest, 3.0);
    throw ParameterError(
        "particles = " + std::to_string(p.particles) + " gives a box side " + short_number(side) +
        (smallest < side ? " (L_y about " + short_number(smallest) + " once compressed)"
                         : std::string()) +
        " smaller than twice the longest particle plus skin (" + short_number(lmax) +
        "): too few particles for the box, use at least " +
        std::to_string(static_cast<long long>(std::ceil(need))) +
        " particles for Q = " + short_number(p.q));
  }
}

double reference_mass(double q) { return shape::volume(0.5, shape::half_length(0.5, q)); }

contact::NormalContactParams contact_for(const RunParams& p) {
  return contact::NormalContactParams::from_restitution(1.0, p.restitution,
                                                        0.5 * reference_mass(p.q));
}

contact::PairDampingParams pair_damping_for(const RunParams& p) {
  if (p.damping_mass != DampingMass::Pair) return {};
  return contact::PairDampingParams::from_restitution(p.restitution, p.tangential_damping);
}

contact::TangentialContactParams friction_for(const RunParams& p) {
  return contact::TangentialContactParams::from_ratios(p.friction, p.tangential_stiffness,
                                                       p.tangential_damping, contact_for(p));
}

}  // namespace rodflow
