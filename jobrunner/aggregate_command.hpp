// `rodflow aggregate`: from the results of a campaign to the quasi-static
// curves (SPEC.md aggregation): per Q, seeds of the same (Q, I) combined,
// then y(I) = y_c + y_1 I^alpha fitted over an I range for mu, N1/p_y,
// N2/p_y, phi (alpha 0.4) and Z (alpha 0.5), plus a free-alpha check. The
// fitted values go into the `curves` table and are printed.
#pragma once

#include <string>

namespace rodflow::jobrunner {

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
