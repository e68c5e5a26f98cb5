// Weighted least-squares fit of y(I) = c + a I^alpha (docs/physics.md#quasi-static-fits:
// mu(I) = mu_c + mu_1 I^alpha, alpha fixed to 0.4, 0.5 for Z), and a
// free-alpha variant as a check.
//
// With alpha fixed the model is linear in (c, a): the normal equations give
// the estimate and its covariance (errors propagated from the data's error
// bars, weights 1/sigma^2). Free alpha minimises chi^2 over alpha by a
// bracketing search; its error comes from the curvature of chi^2 (delta
// chi^2 = 1).
//
// Where the reduced chi^2 exceeds 1 the scatter of the points is larger than
// their error bars say, and every parameter error is multiplied by
// sqrt(chi^2/dof) (the Birge ratio, as the PDG scales inconsistent data);
// error_scale records the factor (1 where chi^2/dof <= 1 or there is no dof).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rodflow::observe {

struct FitPoint {
  double x;      // inertial number I > 0
  double y;      // measured value
  double sigma;  // its error bar, > 0
};

struct PowerLawFit {
  double c = 0.0, c_error = 0.0;          // the quasi-static value (I -> 0)
  double a = 0.0, a_error = 0.0;          // the coefficient
  double alpha = 0.0, alpha_error = 0.0;  // alpha_error 0 when alpha was fixed
  double chi2 = 0.0;
  double reduced_chi2 = 0.0;  // chi2 / (points - parameters); 0 with no dof
  double error_scale = 1.0;   // max(1, sqrt(reduced_chi2)): already in the errors above
  int points = 0;
};

// Thrown when a fit is impossible (too few points, bad errors); the message
// says how many points there are and how many are needed.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Needs at least 3 points (one degree of freedom) with sigma > 0.
PowerLawFit fit_fixed_alpha(const std::vector<FitPoint>& data, double alpha);
// Needs at least 4 points; alpha searched in [alpha_min, alpha_max].
PowerLawFit fit_free_alpha(const std::vector<FitPoint>& data, double alpha_min = 0.05,
                           double alpha_max = 2.0);

}  // namespace rodflow::observe
