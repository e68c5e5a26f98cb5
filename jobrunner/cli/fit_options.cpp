#include "cli/fit_options.hpp"

#include "cli/checks.hpp"

namespace rodflow::jobrunner {

void add_fit_range(CLI::App& cmd, double& i_min, double& i_max) {
  cmd.add_option("--i-min", i_min, "smallest I of the fits")
      ->capture_default_str()
      ->check(fit_inertial());
  cmd.add_option("--i-max", i_max, "largest I of the fits")
      ->capture_default_str()
      ->check(fit_inertial());
}

void add_fit_window(CLI::App& cmd, FitWindow& w) {
  add_fit_range(cmd, w.i_min, w.i_max);
  cmd.add_option("--alpha", w.alpha, "fixed exponent for mu, N1, N2, phi")
      ->capture_default_str()
      ->check(fit_exponent());
  cmd.add_option("--alpha-z", w.alpha_z, "fixed exponent for Z")
      ->capture_default_str()
      ->check(fit_exponent());
}

}  // namespace rodflow::jobrunner
