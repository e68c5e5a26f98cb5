// `rodflow aggregate`: from the results of a campaign to the quasi-static
// curves (SPEC.md aggregation): per Q, seeds of the same (Q, I) combined,
// then y(I) = y_c + y_1 I^alpha fitted over an I range for mu, N1/p_y,
// N2/p_y, phi (alpha 0.4) and Z (alpha 0.5), plus a free-alpha check. The
// fitted values go into the `curves` table and are printed.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace rodflow::db {
class Store;
}

namespace rodflow::jobrunner {

// The seeds of one (Q, I) combined: mean, and error sqrt(sum err^2) / n (the
// seeds are independent runs), as in the results_by_point view; with 3 or
// more seeds at least the standard error of their spread, sd / sqrt(n),
// which sees fluctuations slower than any one run.
struct SeedStats {
  double sum = 0, sum2 = 0, err2 = 0, cpu = 0;
  int n = 0;
  double mean() const { return sum / n; }
  double error() const;
};
// q -> I -> quantity -> seeds combined, over the done tasks. Runs that never
// found a steady state (stop_reason max_strain_not_steady: averages over the
// second half, not to be trusted) are left out, and listed in `excluded`
// ("Q = 3, I = 0.01, seed 1 (task 10)") when given.
using ResultGrid = std::map<double, std::map<double, std::map<std::string, SeedStats>>>;
ResultGrid result_grid(const db::Store& store, std::vector<std::string>* excluded = nullptr);

struct AggregateOptions {
  std::string db;
  double i_min = 3.1622776601683795e-4;  // 10^-3.5
  double i_max = 1e-2;
  double alpha = 0.4;
  double alpha_z = 0.5;
  std::string format = "table";
};

int aggregate(const AggregateOptions& o);

}  // namespace rodflow::jobrunner
