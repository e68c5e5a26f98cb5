// `rodflow report`'s page: one self-contained HTML page of a campaign, to
// open in a browser, from the data of campaign/report_data.hpp: the task
// states and the ETA, the results of every done task, the quasi-static fits
// and the figures embedded as base64 PNG data: URIs. No external file, no
// network.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "campaign/report_data.hpp"
#include "campaign/result_grid.hpp"

namespace rodflow::jobrunner {

struct ReportOptions {
  std::string db;       // an existing SQLite file of the campaign
  std::string out;      // the HTML file; its folder must exist
  std::string workdir;  // the workers' --workdir (optional): the plot's orientation, dissipation
  FitWindow fit;
  // `campaign report`: the campaign file's summary (study_summary of
  // campaign/study.hpp), label and text, shown at the top; empty for
  // `rodflow report`, whose page has no such block.
  std::vector<std::pair<std::string, std::string>> campaign;
};

// The page (the options name the database, the workdir and the fit window).
std::string report_page(const ReportOptions& o, const ReportData& c);

}  // namespace rodflow::jobrunner
