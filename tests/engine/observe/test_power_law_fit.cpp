// The quasi-static extrapolation fit y = c + a I^alpha.
#include <gtest/gtest.h>

#include <cmath>

#include "observe/power_law_fit.hpp"
#include "system/random.hpp"

namespace rodflow::observe {
namespace {

double gauss(Random& rng) {
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// Seven inertial numbers over the paper's fit range 10^-3.5 .. 10^-2.
std::vector<FitPoint> synthetic(double c, double a, double alpha, double sigma, Random* rng) {
  std::vector<FitPoint> d;
  for (int k = 0; k < 7; ++k) {
    const double i = std::pow(10.0, -3.5 + 0.25 * k);
    d.push_back({i, c + a * std::pow(i, alpha) + (rng ? sigma * gauss(*rng) : 0.0), sigma});
  }
  return d;
}

TEST(PowerLawFit, ExactDataIsRecoveredExactly) {
  const auto f = fit_fixed_alpha(synthetic(0.1, 0.5, 0.4, 0.002, nullptr), 0.4);
  EXPECT_NEAR(f.c, 0.1, 1e-12);
  EXPECT_NEAR(f.a, 0.5, 1e-10);
  EXPECT_NEAR(f.chi2, 0.0, 1e-16);
  EXPECT_EQ(f.points, 7);
}

TEST(PowerLawFit, NoisyDataWithinTheReportedErrors) {
  Random rng(5);
  const auto f = fit_fixed_alpha(synthetic(0.1, 0.5, 0.4, 0.002, &rng), 0.4);
  EXPECT_LT(std::abs(f.c - 0.1), 3.0 * f.c_error);
  EXPECT_LT(std::abs(f.a - 0.5), 3.0 * f.a_error);
  EXPECT_GT(f.reduced_chi2, 0.0);
}

TEST(PowerLawFit, ReportedErrorsMatchTheSpreadOverRealisations) {
  // Over many noise realisations, the scatter of the fitted c and a equals
  // the propagated errors, and the estimates are unbiased.
  Random rng(9);
  const int reps = 400;
  double sc = 0, sc2 = 0, sa = 0, sa2 = 0, ec = 0, ea = 0, chi = 0;
  for (int r = 0; r < reps; ++r) {
    const auto f = fit_fixed_alpha(synthetic(0.1, 0.5, 0.4, 0.002, &rng), 0.4);
    sc += f.c;
    sc2 += f.c * f.c;
    sa += f.a;
    sa2 += f.a * f.a;
    ec = f.c_error / f.error_scale;  // unscaled: the same for every realisation
    ea = f.a_error / f.error_scale;
    chi += f.reduced_chi2;
  }
  const double mc = sc / reps, ma = sa / reps;
  EXPECT_NEAR(std::sqrt(sc2 / reps - mc * mc) / ec, 1.0, 0.12);
  EXPECT_NEAR(std::sqrt(sa2 / reps - ma * ma) / ea, 1.0, 0.12);
  EXPECT_NEAR(mc, 0.1, 4.0 * ec / std::sqrt(reps));
  EXPECT_NEAR(ma, 0.5, 4.0 * ea / std::sqrt(reps));
  EXPECT_NEAR(chi / reps, 1.0, 0.1);  // reduced chi^2 averages to one
}

TEST(PowerLawFit, ErrorsScaleByTheBirgeRatioWhenTheScatterExceedsTheErrorBars) {
  // Error bars 3x too small: chi^2/dof is about 9, and the errors scaled by
  // sqrt(chi^2/dof) match the spread of the fitted values again.
  Random rng(21);
  const int reps = 400;
  double sc = 0, sc2 = 0, ec2 = 0, chi = 0;
  for (int r = 0; r < reps; ++r) {
    auto d = synthetic(0.1, 0.5, 0.4, 0.002, &rng);
    for (auto& p : d) p.sigma = 0.002 / 3.0;
    const auto f = fit_fixed_alpha(d, 0.4);
    EXPECT_DOUBLE_EQ(f.error_scale, std::max(1.0, std::sqrt(f.reduced_chi2)));
    EXPECT_DOUBLE_EQ(f.reduced_chi2, f.chi2 / 5.0);
    sc += f.c;
    sc2 += f.c * f.c;
    ec2 += f.c_error * f.c_error;
    chi += f.reduced_chi2;
  }
  const double mc = sc / reps;
  EXPECT_NEAR(chi / reps, 9.0, 0.9);
  EXPECT_NEAR(std::sqrt(sc2 / reps - mc * mc) / std::sqrt(ec2 / reps), 1.0, 0.12);
  // Consistent data (chi^2/dof < 1) keep their propagated errors.
  const auto exact = fit_fixed_alpha(synthetic(0.1, 0.5, 0.4, 0.002, nullptr), 0.4);
  EXPECT_EQ(exact.error_scale, 1.0);
}

TEST(PowerLawFit, FreeAlphaRecoversTheExponent) {
  const auto exact = fit_free_alpha(synthetic(0.1, 0.5, 0.4, 0.001, nullptr));
  EXPECT_NEAR(exact.alpha, 0.4, 1e-6);
  EXPECT_NEAR(exact.c, 0.1, 1e-6);
  Random rng(3);
  const auto f = fit_free_alpha(synthetic(0.1, 0.5, 0.4, 0.001, &rng));
  EXPECT_LT(std::abs(f.alpha - 0.4), 3.0 * f.alpha_error);
  EXPECT_GT(f.alpha_error, 0.0);
}

TEST(PowerLawFit, TooFewPointsIsAClearError) {
  std::vector<FitPoint> two = {{1e-3, 0.1, 0.01}, {1e-2, 0.2, 0.01}};
  try {
    fit_fixed_alpha(two, 0.4);
    FAIL() << "no error";
  } catch (const FitError& e) {
    EXPECT_NE(std::string(e.what()).find("2 given, 3 needed"), std::string::npos) << e.what();
  }
  std::vector<FitPoint> three = {{1e-3, 0.1, 0.01}, {3e-3, 0.15, 0.01}, {1e-2, 0.2, 0.01}};
  EXPECT_THROW(fit_free_alpha(three), FitError);  // free alpha needs 4
  std::vector<FitPoint> zero = {{1e-3, 0.1, 0.0}, {1e-2, 0.2, 0.01}, {3e-3, 0.15, 0.01}};
  EXPECT_THROW(fit_fixed_alpha(zero, 0.4), FitError);
}

}  // namespace
}  // namespace rodflow::observe
