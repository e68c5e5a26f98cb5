// The results of a campaign as the quasi-static curves see them
// (docs/physics.md#quasi-static-fits): per Q, seeds of the same (Q, I) combined (with the seed
// calibration of their errors), then y(I) = y_c + y_1 I^alpha fitted over
// an I range for mu, N1/p_y, N2/p_y, phi (alpha 0.4) and Z (alpha 0.5), and
// where mu_p > 0 the sliding fraction and the mobilisation (alpha 0.4),
// plus a free-alpha check. What aggregate, refine and report share.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "observe/power_law_fit.hpp"
#include "observe/quantities.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

// The seeds of one (Q, I) combined: mean, and error sqrt(sum err^2) / n (the
// seeds are independent runs), as in the results_by_point view; with 3 or
// more seeds (kMinSeedsForSpread) at least the standard error of their
// spread, sd / sqrt(n), which sees fluctuations slower than any one run.
// With fewer the error is multiplied by single_run_scale (1 unless the Q's
// seed calibration says its single-run errors are too small: below), and
// two seeds' spread (one dof: a floor, never a replacement) is kept as well.
constexpr int kMinSeedsForSpread = 3;
struct SeedStats {
  double sum = 0, sum2 = 0, err2 = 0;
  int n = 0;
  double single_run_scale = 1.0;
  double mean() const { return sum / n; }
  double error() const;
};
using ResultGrid = std::map<double, std::map<double, std::map<std::string, SeedStats>>>;

// The reported errors of one Q and quantity against the spread of its seeds,
// pooled over the Q's points with kMinSeedsForSpread or more seeds (any I):
//   ratio^2 = sum_points (n - 1) sd^2 / rms^2 / dof,  dof = sum_points (n - 1),
// sd the seeds' standard deviation, rms their rms reported error (the table
// of docs/campaign.md, "Error bars against the spread of the seeds"). 1 when
// the single-run errors are right, uncertain by 1/sqrt(2 dof).
struct SeedCalibration {
  double ratio = 1.0;
  int dof = 0;
  int points = 0;
};
using SeedCalibrations = std::map<double, std::map<std::string, SeedCalibration>>;
SeedCalibrations seed_calibrations(const ResultGrid& grid);
// A calibration scales the points with fewer than kMinSeedsForSpread seeds
// of its Q and quantity by max(1, ratio) when it has at least this many
// degrees of freedom (two points of 3 seeds: ratio uncertain by +-0.35) and
// a finite ratio; it never makes an error smaller. Where the true ratio is 1
// the max makes the scaled errors, on average, somewhat too large.
constexpr int kMinCalibrationDof = 4;
double single_run_scale(const SeedCalibration& c);
void apply_seed_calibrations(ResultGrid& grid, const SeedCalibrations& c);
// One line per Q that has points scaled by more than 1: per quantity the
// factor, its calibration's dof and the number of points it scales (what
// aggregate and refine print and report lists).
std::vector<std::string> seed_calibration_lines(const ResultGrid& grid,
                                                const SeedCalibrations& calibrations);

// q -> I -> quantity -> seeds combined, over the done tasks, with the seed
// calibrations applied (returned in `calibrations` when given). Runs that
// never found a steady state (stop_reason max_strain_not_steady: averages
// over the second half, not to be trusted) are left out, and listed in
// `excluded` ("Q = 3, I = 0.01, seed 1 (task 10)") when given.
// Only the runs of one interparticle friction coefficient (mu_p, default 0:
// the frictionless runs) enter a grid: curves are fitted per (Q, mu_p).
// A command that fits several friction coefficients reads the results once
// and passes them to each grid.
ResultGrid result_grid(const std::vector<db::Store::ResultRecord>& results,
                       std::vector<std::string>* excluded = nullptr,
                       SeedCalibrations* calibrations = nullptr, double friction = 0.0);
ResultGrid result_grid(const db::Store& store, std::vector<std::string>* excluded = nullptr,
                       SeedCalibrations* calibrations = nullptr, double friction = 0.0);
// The friction coefficients of the results, ascending ({0} when none).
std::vector<double> result_frictions(const std::vector<db::Store::ResultRecord>& results);

// The fit window of the quasi-static curves (aggregate and report).
struct FitWindow {
  double i_min = 3.1622776601683795e-4;  // 10^-3.5
  double i_max = 1e-2;
  double alpha = 0.4;    // fixed exponent of mu, N1/p_y, N2/p_y, phi
  double alpha_z = 0.5;  // fixed exponent of Z
};
// ParameterError unless 0 < i_min < i_max.
void check_fit_window(const FitWindow& w);
// Whether a point's I lies in the window (ends included, to 1e-9 relative).
inline bool in_fit_window(const FitWindow& w, double inertial) {
  return !(inertial < w.i_min * (1 - 1e-9) || inertial > w.i_max * (1 + 1e-9));
}

// The measures of friction that aggregate fits in the grids of mu_p > 0
// only (after the quantities with a QuasiStaticFit, with --alpha): the
// vocabulary's Applies::Friction quantities with a results column
// (sliding_fraction, mobilisation). They are chosen here, not by a
// QuasiStaticFit in the vocabulary, because that fit is a property of every
// database (its `quantities` table, the reference docs, refine's
// --quantity, the scripts' fitted()): a frictionless campaign's files and
// outputs stay as they were.
constexpr bool fitted_with_friction(const observe::QuantityInfo& q) noexcept {
  return q.applies == observe::Applies::Friction && !q.column.empty() &&
         q.sampling == observe::Sampling::Average && !observe::is_fitted(q);
}

// One quantity of one Q fitted over the window: the fixed-alpha fit (absent
// when impossible: `error` says why, e.g. too few points) and the free-alpha
// check (absent with fewer than 4 points).
struct QuantityFit {
  double q = 0.0;
  double friction = 0.0;  // mu_p of the grid's runs (fit_curves' argument)
  std::string quantity;   // mu, n1, n2, phi, z (sliding_fraction, mobilisation: mu_p > 0)
  double alpha = 0.0;     // the fixed exponent used
  std::optional<observe::PowerLawFit> fixed, free;
  std::string error;
  // The form systematic of the fixed fit's value (docs/physics.md#quasi-static-fits):
  // the largest |y_c' - y_c| over the other forms that could be fitted (the
  // free-alpha fit; alpha - 0.1 and alpha + 0.1 fixed), NaN if none could;
  // form_source names the form that gave it ("free alpha", "alpha 0.3", ...).
  double form_systematic = std::numeric_limits<double>::quiet_NaN();
  std::string form_source;
};
// The step of alpha of the form systematic's fixed-alpha variants.
inline constexpr double kFormAlphaStep = 0.1;
// chi2/dof above this is flagged where a fit is shown (aggregate, report,
// figures): the form y_c + y_1 I^alpha does not describe the points.
inline constexpr double kFlagReducedChi2 = 3.0;
// Per Q (ascending), per quantity in the order mu, n1, n2, phi, z (then, for
// friction > 0, sliding_fraction, mobilisation): the points of the grid
// inside the window fitted. Precondition: check_fit_window(w).
std::vector<QuantityFit> fit_curves(const ResultGrid& grid, const FitWindow& w,
                                    double friction = 0.0);
// The rows of table `curves` for these fits (fixed, then free where present).
std::vector<db::CurveRow> curve_rows(const std::vector<QuantityFit>& fits, const FitWindow& w);

}  // namespace rodflow::jobrunner
