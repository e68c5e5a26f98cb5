// `rodflow report`: one self-contained HTML page of a campaign, to open in a
// browser: the task states and the ETA (as `status`, cost_model.hpp), the
// steady-state averages of every done task (as `results`), the quasi-static
// fits (as `aggregate`, over the same fit window) and the figures of `plot`
// embedded as base64 PNG data: URIs. No external file, no network.
//
// Read-only on the campaign: the page is made from a snapshot of the
// database (SQLite's backup API) in a temporary folder; the fits go into the
// snapshot's curves table, from which the plot script draws them, so the
// figures show the fits of the page and the campaign's own curves table is
// left as it is. Workers may run meanwhile.
#pragma once

#include <string>
#include <string_view>

#include "campaign/result_grid.hpp"

namespace rodflow::jobrunner {

struct ReportOptions {
  std::string db;       // an existing SQLite file of the campaign
  std::string out;      // the HTML file; its folder must exist
  std::string workdir;  // the workers' --workdir (optional): the plot's orientation, dissipation
  FitWindow fit;
};

// Writes the page to a temporary file beside `out`, then renames it: a
// failure never leaves a half page (nor touches an existing `out`). Bad
// options throw ParameterError naming the option and its value; a failing
// plot script or an unreadable database throw std::runtime_error. An empty
// campaign (no done task) still gives a page, which says so.
int report(const ReportOptions& o);

// Text for HTML element content and quoted attribute values: & < > " '
// escaped; control bytes other than tab, newline and carriage return shown
// as \xNN (they are not allowed in HTML).
std::string html_escape(std::string_view text);

// RFC 4648 base64 (standard alphabet, '=' padding).
std::string base64_encode(std::string_view bytes);

}  // namespace rodflow::jobrunner
