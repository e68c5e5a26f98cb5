// Long physics validations (label "slow", not in the default run):
// `cd build && ctest -L slow`.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/shear_run.hpp"

namespace rodflow {
namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// Stress control holds the mean sigma_yy within 1 % of -p_y in the steady
// state, for spheres and for rods.
void check_controller(double q, std::size_t n) {
  RunParams p;
  p.q = q;
  p.inertial = 0.05;
  p.particles = n;
  p.strain_equilibrate = 3.0;
  p.strain_average = 20.0;
  p.sample_strain = 0.005;
  ShearRun run(p);
  while (!run.done()) run.advance(100000);
  const auto& syy = run.series().column("syy");
  const double mean = mean_of(syy);
  EXPECT_NEAR(-mean, p.pressure, 0.01 * p.pressure) << "Q = " << q;
  // The integral feedback pins the time average harder than the block
  // error suggests, as long as L_y stays bounded: its mean over the first
  // and the second half of the average agree within 1 % (no drift). (Two
  // single samples differ by more with the strain-based term, which moves
  // L_y to hold sigma_yy: the box breathes by about 0.5 %.)
  const auto& ly = run.series().column("ly");
  const std::size_t half = ly.size() / 2;
  const std::vector<double> first(ly.begin(), ly.begin() + static_cast<std::ptrdiff_t>(half));
  const std::vector<double> second(ly.begin() + static_cast<std::ptrdiff_t>(half), ly.end());
  EXPECT_LT(std::abs(mean_of(second) / mean_of(first) - 1.0), 0.01);
}

TEST(SlowValidation, StressControllerHoldsSigmaYySpheres) { check_controller(1.0, 250); }
TEST(SlowValidation, StressControllerHoldsSigmaYyRods) { check_controller(2.0, 250); }

}  // namespace
}  // namespace rodflow
