#include "campaign/error_windows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/h5_archive.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "observe/window_check.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

namespace {

// The averaged quantities this file has a series of: those it can check.
std::vector<std::string> averaged_series(hid_t f) {
  std::vector<std::string> names;
  for (const auto& q : observe::kQuantities)
    if (q.sampling == observe::Sampling::Average && h5_exists(f, "series/" + std::string(q.name)))
      names.emplace_back(q.name);
  return names;
}

}  // namespace

int error_windows(const ErrorWindowsOptions& o) {
  if (!(o.window_strain > 0.0) || !std::isfinite(o.window_strain))
    throw ParameterError("--window-strain = " + number_text(o.window_strain) +
                         ": must be a finite strain > 0");
  H5File file(o.output, H5File::Mode::Read);
  const hid_t f = file.id();
  const std::vector<std::string> allowed = averaged_series(f);
  for (const auto& q : o.quantities) {
    if (std::find(allowed.begin(), allowed.end(), q) != allowed.end()) continue;
    std::string names;
    for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
    throw ParameterError("--quantities: '" + q + "' is not an averaged series of " + o.output +
                         " (allowed: " + names + ")");
  }
  const std::vector<double> strain = h5_read_doubles(f, o.output, "series/strain");
  if (strain.size() < 8)
    throw ParameterError("--input " + o.output + " has " + std::to_string(strain.size()) +
                         " samples: at least 8 are needed");
  double from = o.from_strain;
  if (from < 0.0) {
    const std::vector<double> begin = h5_exists(f, "averages/strains")
                                          ? h5_read_doubles(f, o.output, "averages/strains")
                                          : std::vector<double>{};
    if (begin.empty() || !std::isfinite(begin[0]))
      throw ParameterError("--input " + o.output +
                           " does not say where its averages begin (no averages/strains): give "
                           "--from-strain");
    from = begin[0];
  }
  std::size_t first = 0;
  while (first < strain.size() && strain[first] < from) ++first;
  const std::size_t n = strain.size() - first;
  if (n < 8)
    throw ParameterError("--from-strain = " + number_text(from) + ": " + std::to_string(n) +
                         " samples after it (the series ends at strain " +
                         number_text(strain.back()) + "); at least 8 are needed");
  const double span = strain.back() - strain[first];
  const double ds = span / static_cast<double>(n - 1);
  // Windows are whole numbers of samples, so the samples must be evenly
  // spaced in strain (a run samples every --sample-strain).
  for (std::size_t i = first + 1; i < strain.size(); ++i) {
    const double step = strain[i] - strain[i - 1];
    if (!(ds > 0.0) || !(std::abs(step - ds) <= 1e-3 * ds))
      throw ParameterError(
          "--input " + o.output + ": series/strain is not evenly spaced (samples " +
          std::to_string(i - 1) + " and " + std::to_string(i) + " at strain " +
          number_text(strain[i - 1]) + " and " + number_text(strain[i]) + ", the mean step " +
          number_text(ds) + "): windows need evenly spaced samples");
  }
  const double w_samples = o.window_strain / ds;
  const std::size_t window =
      w_samples < static_cast<double>(n) ? static_cast<std::size_t>(std::llround(w_samples)) : n;
  const std::size_t widest = n / 2;  // samples of the widest window (2 windows)
  if (window < 4 || n / window < 2)
    throw ParameterError(
        "--window-strain = " + number_text(o.window_strain) + ": the averaged part (strain " +
        number_text(strain[first]) + " to " + number_text(strain.back()) + ", " +
        std::to_string(n) + " samples " + number_text(ds) +
        " apart) must hold at least 2 windows of at least 4 samples: allowed " +
        number_text(3.5 * ds) + " to " + number_text((static_cast<double>(widest) + 0.5) * ds) +
        " (a window is a whole number of samples, 4 to " + std::to_string(widest) + ")");
  const std::size_t windows = n / window;  // whole windows; the rest of the samples is left out
  const bool csv = o.format == WindowsFormat::Csv;
  if (csv) {
    std::printf(
        "quantity,mean,error,correlation_strain,windows,window_strain,sd_of_window_means,"
        "rms_window_error,ratio,note\n");
  } else {
    std::printf(
        "%s: %zu samples from strain %.4g to %.4g, %zu windows of strain %.4g (%zu "
        "samples); ratio = sd of the window means / rms window error (1 within about "
        "%.2f when the errors are right)\n\n",
        o.output.c_str(), n, strain[first], strain.back(), windows,
        static_cast<double>(window) * ds, window,
        1.0 / std::sqrt(2.0 * static_cast<double>(windows - 1)));
    std::printf(
        "| quantity | mean | error (whole) | correlation time (strain) | windows | sd of "
        "window means | rms window error | ratio |\n|---|---|---|---|---|---|---|---|\n");
  }
  for (const auto& q : o.quantities) {
    const std::vector<double> x = h5_read_doubles(f, o.output, "series/" + q);
    if (x.size() != strain.size())
      throw std::runtime_error(o.output + ": series/" + q + " has " + std::to_string(x.size()) +
                               " values, series/strain " + std::to_string(strain.size()));
    bool finite = true, constant = true;
    for (std::size_t i = first; i < x.size(); ++i) {
      finite = finite && std::isfinite(x[i]);
      constant = constant && x[i] == x[first];
    }
    if (!finite || constant) {  // constant: e.g. the orientation of spheres
      const char* why = finite ? "constant: nothing to check" : "not finite: not checked";
      if (csv)
        std::printf("%s,%s,,,,,,,,%s\n", q.c_str(), finite ? number_text(x[first]).c_str() : "",
                    finite ? "constant" : "not finite");
      else
        std::printf("| %s | %s | %s | | | | | |\n", q.c_str(),
                    finite ? number_text(x[first]).c_str() : "", why);
      continue;
    }
    const observe::WindowCheck c = observe::window_check(x, first, window);
    const double tau = c.whole.correlation_time * ds;
    if (csv) {
      std::printf("%s,%.17g,%.17g,%.17g,%zu,%.17g,%.17g,%.17g,%.17g,\n", q.c_str(), c.whole.mean,
                  c.whole.error, tau, c.windows, static_cast<double>(window) * ds, c.sd_of_means,
                  c.rms_error, c.ratio);
    } else {
      std::printf("| %s | %.6g | %.3g | %.3g | %zu | %.3g | %.3g | %.2f |\n", q.c_str(),
                  c.whole.mean, c.whole.error, tau, c.windows, c.sd_of_means, c.rms_error, c.ratio);
    }
  }
  return 0;
}

}  // namespace rodflow::jobrunner
