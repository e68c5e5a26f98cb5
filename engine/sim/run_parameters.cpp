#include "sim/run_parameters.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rodflow {

std::string short_number(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

namespace {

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
    throw ParameterError(std::string(info.label) + " = " + value_text(info, v) +
                         " is not allowed: must be " +
                         (interval ? "in " : "") + range_text(info));
  }
}

bool in_canonical_json(const ParamInfo& info, const RunParams& p) {
  switch (info.hash) {
    case InHash::Always: return true;
    case InHash::WithTargetError: return p.target_error > 0.0;
    case InHash::WhenPositive: return get_number(p, info) > 0.0;
  }
  return true;
}

}  // namespace rodflow
