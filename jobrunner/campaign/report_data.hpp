// What the report page (`rodflow report`) shows of a campaign, gathered
// from a snapshot of its database: the task states and the ETA (as
// `status`, campaign/eta.hpp), the steady-state averages of every done task
// (as `results`), the quasi-static fits (as `aggregate`, over the page's fit
// window) and the figures of `plot` (made by exec/plot_script.hpp).
//
// Read-only on the campaign: the snapshot is a copy (SQLite's backup API);
// the fits go into the snapshot's curves table, from which the plot script
// draws them, so the figures show the fits of the page and the campaign's
// own curves table is left as it is. Workers may run meanwhile.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "campaign/eta.hpp"
#include "campaign/result_grid.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

// A consistent copy of the database at one moment (workers may be writing:
// the backup reads one snapshot under WAL; db::copy_database). A source
// that is not an SQLite database is named as the option --db.
void snapshot_database(const std::string& from, const std::string& to);

// The results of the done tasks, columns taken from the query itself (so a
// column added to the results table shows up here): every quantity X with
// an X_err column as "value +- error", the other columns as run details;
// columns NULL in every row, the key and the extra_json blob left out.
struct ResultsTable {
  std::vector<std::string> quantities, details;
  std::vector<std::vector<std::string>> quantity_rows, detail_rows;  // task, Q, I, seed first
  int unconverged = 0;  // values marked " *": their error had not converged
};
// Read from database file `db` (db::ReadOnly, db/snapshot.hpp).
ResultsTable results_table(const std::string& db);

// One row per (Q, mu_p, I) point: the seeds' mean of each quantity and
// their spread (the seeds' standard deviation with 2 or more seeds, the
// run's own error with one), as "mean +- spread"; the header is Q, mu_p
// (only when a run had friction), I, seeds, then the quantities.
struct PointsTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// One figure of the plot script: its file stem and its PNG bytes.
struct Figure {
  std::string name, png;
};

// Everything the page shows, gathered from the snapshot.
struct ReportData {
  double taken = 0.0;  // unix seconds of the snapshot
  std::map<std::string, int> counts;
  std::vector<db::Task> running, failed;
  CampaignEta eta;
  std::vector<std::string> excluded;
  std::vector<std::string> calibrated;  // seed_calibration_lines
  std::vector<QuantityFit> fits;
  ResultsTable results;
  PointsTable points;
  std::vector<Figure> figures;  // filled by the caller (the plot script)
};

// The page's data from the snapshot `copy` taken at `taken`, the fits over
// `fit` (precondition: check_fit_window(fit)) stored in the snapshot's
// curves table. The figures are left empty.
ReportData report_data(const std::string& copy, const FitWindow& fit, double taken);

// "value \u00b1 error" as the page's tables print it.
std::string plus_minus(double v, double e, const char* fv = "%.4g", const char* fe = "%.2g");

}  // namespace rodflow::jobrunner
