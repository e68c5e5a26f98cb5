#include "campaign/fit_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "io/text.hpp"
#include "sim/run_parameters.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

struct Field {
  const char* key;
  double FitWindow::*member;
  bool FitOverride::*given;
};
constexpr Field kFields[] = {
    {"fit.i_min", &FitWindow::i_min, &FitOverride::i_min},
    {"fit.i_max", &FitWindow::i_max, &FitOverride::i_max},
    {"fit.alpha", &FitWindow::alpha, &FitOverride::alpha},
    {"fit.alpha_z", &FitWindow::alpha_z, &FitOverride::alpha_z},
};

}  // namespace

FitWindow campaign_fit_window(const db::Store& store, bool* stored) {
  FitWindow w;
  bool any = false;
  for (const Field& f : kFields) {
    const auto text = store.setting(f.key);
    if (!text) continue;
    char* end = nullptr;
    const double v = std::strtod(text->c_str(), &end);
    if (end == text->c_str() || *end != '\0' || !std::isfinite(v))
      throw ParameterError("the database's setting " + std::string(f.key) + " = '" +
                           printable(*text) +
                           "' is not a number; set it again with "
                           "rodflow fit-window");
    w.*f.member = v;
    any = true;
  }
  if (stored != nullptr) *stored = any;
  return w;
}

void store_fit_window(db::Store& store, const FitWindow& w) {
  check_fit_window(w);
  for (const Field& f : kFields) store.set_setting(f.key, number_text(w.*f.member, "%.17g"));
}

FitWindow resolve_fit_window(const db::Store& store, const FitWindow& given,
                             const FitOverride& which) {
  FitWindow w = campaign_fit_window(store);
  for (const Field& f : kFields)
    if (which.*f.given) w.*f.member = given.*f.member;
  return w;
}

std::vector<double> grid_inertials(const ResultGrid& grid) {
  std::vector<double> out;
  for (const auto& [q, by_i] : grid)
    for (const auto& [inertial, by_name] : by_i) out.push_back(inertial);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end(),
                        [](double a, double b) { return std::abs(a - b) <= 1e-9 * b; }),
            out.end());
  return out;
}

void require_points_in_window(const ResultGrid& grid, const FitWindow& w) {
  const std::vector<double> is = grid_inertials(grid);
  for (double i : is)
    if (in_fit_window(w, i)) return;
  std::string have;
  for (double i : is) have += (have.empty() ? "" : ", ") + number_text(i, "%.4g");
  throw ParameterError("no result lies in the fit window I in [" + number_text(w.i_min, "%.4g") +
                       ", " + number_text(w.i_max, "%.4g") + "]: " +
                       (is.empty() ? std::string("the database has no done task yet")
                                   : "the data have I = " + have) +
                       "; give --i-min and --i-max, or set the campaign's window once with "
                       "`rodflow fit-window --db DB --i-min A --i-max B`");
}

std::string fit_window_text(const FitWindow& w) {
  return "I in [" + number_text(w.i_min, "%.4g") + ", " + number_text(w.i_max, "%.4g") +
         "], alpha " + number_text(w.alpha) + " (Z: " + number_text(w.alpha_z) + ")";
}

}  // namespace rodflow::jobrunner
