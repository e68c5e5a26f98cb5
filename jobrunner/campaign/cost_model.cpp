#include "campaign/cost_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rodflow::jobrunner {

namespace {

// (Q, particle-steps per second). Q = 1: the sphere path; 1 < Q: the rod
// path, whose cost rises with the number of neighbours. Measured by
// `rodflow_bench --production` and `scripts/bench_vs_commit.sh`
// (docs/notes/performance.md) and by the error-bar calibration runs (Q = 3).
struct SpeedPoint {
  double q, rate;
};
constexpr SpeedPoint kBuiltinSpeed[] = {{1.0, 1.84e7}, {1.01, 8.9e6}, {1.05, 8.9e6},
                                        {2.0, 7.3e6},  {3.0, 5.5e6},  {6.0, 3.0e6}};

// Preparation (random placement and compression) when no finished cold task
// says otherwise: about 1e5 steps at N = 250-1000.
constexpr double kDefaultPreparationSteps = 1.1e5;

// Finished tasks within this distance in ln Q count as "at this Q".
constexpr double kNearLnQ = 0.02;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool near_q(double a, double b) { return std::abs(std::log(a / b)) <= kNearLnQ; }

}  // namespace

double builtin_particle_steps_per_second(double q) {
  const auto* first = std::begin(kBuiltinSpeed);
  const auto* last = std::end(kBuiltinSpeed) - 1;
  if (q <= first->q) return first->rate;
  if (q >= last->q) return last->rate;
  for (const auto* p = first; p != last; ++p) {
    const auto& a = p[0];
    const auto& b = p[1];
    if (q <= b.q) return a.rate + (b.rate - a.rate) * (q - a.q) / (b.q - a.q);
  }
  return last->rate;
}

std::string format_duration(double seconds) {
  char buf[48];
  if (!std::isfinite(seconds)) return "unknown";
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", seconds);
  } else if (seconds < 3600) {
    std::snprintf(buf, sizeof buf, "%.0fm", seconds / 60);
  } else {
    const double h = std::floor(seconds / 3600);
    std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", h, std::floor((seconds - 3600 * h) / 60));
  }
  return buf;
}

CostModel::CostModel(std::vector<FinishedTask> finished) : finished_(std::move(finished)) {
  finished_.erase(std::remove_if(finished_.begin(), finished_.end(),
                                 [](const FinishedTask& t) {
                                   return !(t.cpu_seconds > 0) || !(t.steps > 0) ||
                                          !(t.particles > 0);
                                 }),
                  finished_.end());
}

double CostModel::steps_for_strain(const RunParams& p, double strain) {
  const double dt = p.dt_fraction * contact_for(p).collision_time;
  const double gamma_dot = p.inertial * std::sqrt(p.pressure);  // d = rho = 1
  return strain / (gamma_dot * dt);
}

std::pair<double, std::string> CostModel::seconds_per_particle_step(double q) const {
  std::vector<double> here, ratio;
  for (const auto& t : finished_) {
    const double s = t.cpu_seconds / (t.steps * t.particles);
    if (near_q(t.q, q)) here.push_back(s);
    // How much slower than the table this machine (and build) is.
    ratio.push_back(s * builtin_particle_steps_per_second(t.q));
  }
  char buf[96];
  if (!here.empty()) {
    std::snprintf(buf, sizeof buf, "measured (%zu task(s) at Q = %g)", here.size(), q);
    return {median(here), buf};
  }
  const double table = 1.0 / builtin_particle_steps_per_second(q);
  if (!ratio.empty()) {
    const double r = median(ratio);
    std::snprintf(buf, sizeof buf, "built-in table x %.2f (this machine, %zu task(s))", r,
                  ratio.size());
    return {table * r, buf};
  }
  return {table, "built-in table"};
}

TaskCost CostModel::estimate(const RunParams& p, bool warm) const {
  TaskCost c;
  double preparation = 0.0;
  if (!warm) {
    std::vector<double> prep;
    for (const auto& t : finished_)
      if (t.preparation_steps > 0 && near_q(t.q, p.q)) prep.push_back(t.preparation_steps);
    preparation = prep.empty() ? kDefaultPreparationSteps : median(prep);
  }
  if (p.target_error <= 0.0) {
    c.strain = c.strain_max = p.strain_equilibrate + p.strain_average;
    c.strain_from = "fixed strains";
  } else {
    c.strain_max = p.strain_max;
    // The nearest finished target runs at this Q (closest in ln I): where
    // they found the steady state and how fast their error fell.
    std::vector<double> steady, density, total;
    double best = INFINITY;
    for (const auto& t : finished_) {
      if (!t.target || !near_q(t.q, p.q) || !(t.error_density > 0)) continue;
      const double d = std::abs(std::log(t.inertial / p.inertial));
      if (d < best - 1e-9) {
        best = d;
        steady.clear();
        density.clear();
        total.clear();
      }
      if (d <= best + 1e-9) {
        steady.push_back(t.strain_steady);
        density.push_back(t.error_density);
        if (std::isfinite(t.strain_total) && t.strain_total > 0) total.push_back(t.strain_total);
      }
    }
    if (density.empty()) {
      c.strain = std::min(p.strain_max,
                          std::max(p.strain_equilibrate, p.strain_steady_min) + p.strain_average);
      c.strain_from = "target error, no finished run at this Q: the fixed strains assumed";
    } else {
      const double needed =
          median(density) / (p.target_error * p.target_error * static_cast<double>(p.particles));
      // At least as long as those runs took to find their steady state
      // (where they stopped): the strain the error needs alone is too short
      // where the slow quantities settle late (long rods: 58 against 19).
      // The averages begin no earlier than strain_steady_min.
      const double by_error =
          std::max(median(steady), p.strain_steady_min) + std::max(p.strain_average, needed);
      const double found = total.empty() ? 0.0 : median(total);
      c.strain = std::min(p.strain_max, std::max(by_error, found));
      char buf[160];
      std::snprintf(buf, sizeof buf, "target error, from %zu finished run(s) at Q = %g%s",
                    density.size(), p.q, found > by_error ? " (their stopping strain)" : "");
      c.strain_from = buf;
    }
  }
  const auto [sps, from] = seconds_per_particle_step(p.q);
  c.speed_from = from;
  const double n = static_cast<double>(p.particles);
  c.steps = preparation + steps_for_strain(p, c.strain);
  c.cpu_seconds = c.steps * n * sps;
  c.cpu_seconds_max = (preparation + steps_for_strain(p, c.strain_max)) * n * sps;
  return c;
}

}  // namespace rodflow::jobrunner
