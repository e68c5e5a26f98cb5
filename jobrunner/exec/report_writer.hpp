// `rodflow report`'s work (and `campaign report`'s): a snapshot of the
// database, the report's data and fits, the plot script's figures, and the
// page written atomically (campaign/report_page.hpp).
#pragma once

#include "campaign/report_page.hpp"

namespace rodflow::jobrunner {

// Writes the page to a temporary file beside `out`, then renames it: a
// failure never leaves a half page (nor touches an existing `out`). Bad
// options throw ParameterError naming the option and its value; a failing
// plot script or an unreadable database throw std::runtime_error. An empty
// campaign (no done task) still gives a page, which says so. Exit code.
int write_report(const ReportOptions& o);

}  // namespace rodflow::jobrunner
