// A campaign's fit window, set once and kept in its database (table
// settings, keys fit.i_min, fit.i_max, fit.alpha, fit.alpha_z), so that
// aggregate, report and refine fit the same window unless told otherwise;
// and the check that a window holds any point at all.
#pragma once

#include <string>
#include <vector>

#include "campaign/result_grid.hpp"

namespace rodflow::db {
class Store;
}  // namespace rodflow::db

namespace rodflow::jobrunner {

// Which fields of a window a command's options gave (the rest come from
// the campaign, or the defaults).
struct FitOverride {
  bool i_min = false, i_max = false, alpha = false, alpha_z = false;
};

// The campaign's window: its stored fields, FitWindow{}'s for the others.
// `stored` (optional) says whether any field was stored.
FitWindow campaign_fit_window(const db::Store& store, bool* stored = nullptr);
// Stores w as the campaign's window (checked first: check_fit_window).
void store_fit_window(db::Store& store, const FitWindow& w);
// The campaign's window with the given fields of `given` in its place.
FitWindow resolve_fit_window(const db::Store& store, const FitWindow& given,
                             const FitOverride& which);

// The I of the grid's points, ascending (any Q).
std::vector<double> grid_inertials(const ResultGrid& grid);
// ParameterError when no point of the grid lies in the window: names the
// window and the I the data have (or that there are no results yet).
void require_points_in_window(const ResultGrid& grid, const FitWindow& w);

// "I in [0.000316, 0.01], alpha 0.4 (Z: 0.5)".
std::string fit_window_text(const FitWindow& w);

}  // namespace rodflow::jobrunner
