#include "sim/run_parameters.hpp"

#include <cmath>
#include <sstream>

namespace rodflow {

namespace {

std::string num(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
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
  const auto num = [&](double x) {
    return info.kind == ParamKind::Integer ? std::to_string(static_cast<long long>(x))
                                           : rodflow::num(x);
  };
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
    const std::string shown = info.kind == ParamKind::Integer && std::isfinite(v) &&
                                      std::abs(v) < 9e18
                                  ? std::to_string(static_cast<long long>(v))
                                  : num(v);
    throw ParameterError(std::string(info.label) + " = " + shown + " is not allowed: must be " +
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
