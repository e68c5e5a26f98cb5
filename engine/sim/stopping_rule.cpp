#include "sim/stopping_rule.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "observe/block_average.hpp"
#include "observe/quantities.hpp"
#include "observe/steady_state.hpp"

namespace rodflow {

const char* stop_reason_name(StopReason r) noexcept {
  switch (r) {
    case StopReason::FixedStrain:
      return "fixed_strain";
    case StopReason::TargetError:
      return "target_error";
    case StopReason::MaxStrain:
      return "max_strain";
    case StopReason::MaxStrainNotSteady:
      return "max_strain_not_steady";
  }
  return "?";
}

const std::vector<double>& TimeSeries::column(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return columns[k];
  throw std::out_of_range("no time series named " + name);
}

StoppingRule::StoppingRule(const RunParams& params)
    : check_every_(std::max<std::uint64_t>(
          20, static_cast<std::uint64_t>(std::llround(0.5 / params.sample_strain)))) {}

double StoppingRule::total_strain(const RunParams& params,
                                  const TimeSeries& series) const noexcept {
  if (!(params.target_error > 0.0)) return params.strain_equilibrate + params.strain_average;
  if (!steady_found_ || last_error_ <= 0.0) return params.strain_max;
  const auto& strain = series.columns[0];
  const double start = strain[steady_index_];
  const double averaged = std::max(strain.back() - start, params.sample_strain);
  const double ratio = last_error_ / params.target_error;
  const double needed = std::max(params.strain_average, averaged * ratio * ratio);
  return std::min(params.strain_max, start + needed);
}

StoppingRule::Decision StoppingRule::check(const RunParams& params, const TimeSeries& series,
                                           double strain_now) {
  Decision d;
  const std::size_t n = series.columns[0].size();
  // The transient ends where the slowest of these has settled.
  std::vector<std::string> watched;
  for (const auto& q : observe::kQuantities)
    if (q.watched && observe::applies_to(q, params.q, params.friction))
      watched.emplace_back(q.name);
  if (std::find(watched.begin(), watched.end(), params.target_quantity) == watched.end())
    watched.push_back(params.target_quantity);
  // Nothing before strain_steady_min is a candidate: the detection looks at
  // the samples from there on.
  const auto& strain = series.columns[0];
  const std::size_t from = static_cast<std::size_t>(
      std::lower_bound(strain.begin(), strain.end(), params.strain_steady_min) - strain.begin());
  std::size_t index = from;
  bool steady = from < n;
  for (const auto& name : watched) {
    if (!steady) break;
    const auto t =
        observe::mser_truncation(std::span<const double>(series.column(name)).subspan(from));
    steady = steady && t.steady;
    index = std::max(index, from + t.index);
  }
  if (steady) {
    steady_found_ = 1;
    steady_index_ = index;
    // The accumulations must not hold transient samples.
    if (steady_index_ > accumulated_from_) {
      d.reset_accumulated = true;
      accumulated_from_ = n;
    }
    const auto& column = series.column(params.target_quantity);
    const std::vector<double> tail(column.begin() + static_cast<std::ptrdiff_t>(steady_index_),
                                   column.end());
    const auto e = observe::block_average(tail);
    last_error_ = e.error;
    // The histograms, profile and dissipation map (from accumulated_from_,
    // which the reset above keeps >= steady_index_) must span the averaging
    // strain, and with them the averages: a run that stopped right after
    // such a reset wrote empty maps and histograms.
    const bool long_enough = strain_accumulated(series) >= params.strain_average;
    if (long_enough && e.converged && e.error <= params.target_error) {
      stop_reason_ = StopReason::TargetError;
      d.done = true;
      return d;
    }
  }
  if (strain_now >= params.strain_max) {
    if (!steady_found_) {
      steady_index_ = std::min(std::max(n / 2, from), n - 1);
      stop_reason_ = StopReason::MaxStrainNotSteady;
    } else {
      stop_reason_ = StopReason::MaxStrain;
    }
    d.done = true;
  }
  return d;
}

}  // namespace rodflow
