#include "campaign/report_data.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "campaign/vocabulary.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "snapshot.hpp"

namespace rodflow::jobrunner {

namespace {

std::string fmt(const char* f, double v) { return number_text(v, f); }

using db::Cell;
using db::CellType;

bool is_number(const Cell& c) { return c.type == CellType::Integer || c.type == CellType::Real; }
double number(const Cell& c) {
  return c.type == CellType::Integer ? static_cast<double>(c.integer) : c.real;
}
std::string cell_text(const Cell& c) {
  if (c.type == CellType::Null) return "\u2013";
  if (c.type == CellType::Integer) return std::to_string(c.integer);
  if (c.type == CellType::Real) return fmt("%.6g", c.real);
  return c.text;
}

ResultsTable results_table(const db::Rows& q) {
  const int n = static_cast<int>(q.names.size());
  auto index_of = [&](const std::string& name) {
    for (int c = 4; c < n; ++c)
      if (q.names[c] == name) return c;
    return -1;
  };
  auto any_value = [&](int c) {
    return std::any_of(q.rows.begin(), q.rows.end(),
                       [c](const auto& row) { return row[c].type != CellType::Null; });
  };
  std::vector<std::pair<int, int>> quantity_cols;  // value, error column
  std::vector<int> detail_cols;
  for (int c = 4; c < n; ++c) {
    const std::string& name = q.names[c];
    if (name == "task_id" || name == "extra_json" || !any_value(c)) continue;
    const bool is_error = name.size() > 4 && name.compare(name.size() - 4, 4, "_err") == 0 &&
                          index_of(name.substr(0, name.size() - 4)) >= 0;
    if (is_error) continue;
    const int err = index_of(name + "_err");
    if (err >= 0) {
      quantity_cols.emplace_back(c, err);
    } else {
      detail_cols.push_back(c);
    }
  }
  ResultsTable t;
  for (auto [c, e] : quantity_cols) t.quantities.push_back(q.names[c]);
  for (int c : detail_cols) t.details.push_back(q.names[c]);
  // A quantity whose error had not converged in the run (schema 6) is
  // marked " *" (ResultsTable::unconverged counts them).
  const int flags = index_of("errors_not_converged");
  const auto flagged = [&](const std::vector<Cell>& row, const std::string& column) {
    if (flags < 0 || row[flags].type != CellType::Text) return false;
    std::string name = column;
    for (const auto& info : observe::kQuantities)
      if (info.column == column) name = std::string(info.name);
    return error_not_converged(row[flags].text, name);
  };
  for (const auto& row : q.rows) {
    std::vector<std::string> head = {
        cell_text(row[0]), fmt("%g", number(row[1])), fmt("%.4g", number(row[2])),
        std::to_string(static_cast<std::uint64_t>(row[3].integer))};  // seed: a bit pattern
    auto qrow = head, drow = head;
    for (auto [c, e] : quantity_cols) {
      const bool mark = is_number(row[c]) && flagged(row, q.names[c]);
      t.unconverged += mark ? 1 : 0;
      qrow.push_back((!is_number(row[c])  ? cell_text(row[c])
                      : is_number(row[e]) ? plus_minus(number(row[c]), number(row[e]))
                                          : fmt("%.4g", number(row[c]))) +
                     (mark ? " *" : ""));
    }
    for (int c : detail_cols) drow.push_back(cell_text(row[c]));
    t.quantity_rows.push_back(std::move(qrow));
    t.detail_rows.push_back(std::move(drow));
  }
  return t;
}

}  // namespace

std::string plus_minus(double v, double e, const char* fv, const char* fe) {
  return fmt(fv, v) + " \u00b1 " + fmt(fe, e);
}

void snapshot_database(const std::string& from, const std::string& to) {
  try {
    db::copy_database(from, to);
  } catch (const db::UnreadableDatabase& e) {
    throw std::runtime_error("--db " + from + ": cannot read it as an SQLite database (" +
                             e.what() + ")");
  }
}

ResultsTable results_table(const std::string& file) {
  return results_table(db::ReadOnly(file).done_results());
}

namespace {

PointsTable points_table(const db::Store& store,
                         const std::vector<db::Store::ResultRecord>& results) {
  struct Acc {
    std::vector<std::vector<double>> values, errors;  // per quantity, per seed
  };
  std::vector<std::pair<std::string, std::string>> quantities;  // name, column
  for (const auto& c : store.result_value_columns())
    for (const auto& q : observe::kQuantities)
      if (q.column == c) quantities.emplace_back(std::string(q.name), c);
  std::map<std::tuple<double, double, double>, Acc> points;  // (q, friction, I)
  bool frictional = false;
  for (const auto& r : results) {
    frictional = frictional || r.friction > 0;
    Acc& a = points[{r.q, r.friction, r.inertial}];
    a.values.resize(quantities.size());
    a.errors.resize(quantities.size());
    for (std::size_t k = 0; k < quantities.size(); ++k) {
      const double v = r.value(quantities[k].second);
      if (!std::isfinite(v)) continue;
      a.values[k].push_back(v);
      a.errors[k].push_back(r.value(quantities[k].second + "_err"));
    }
  }
  PointsTable t;
  t.header = {"Q"};
  if (frictional) t.header.emplace_back("mu_p");
  t.header.insert(t.header.end(), {"I", "seeds"});
  std::vector<bool> shown(quantities.size(), false);
  for (const auto& [key, a] : points)
    for (std::size_t k = 0; k < quantities.size(); ++k) shown[k] = shown[k] || !a.values[k].empty();
  for (std::size_t k = 0; k < quantities.size(); ++k)
    if (shown[k]) t.header.push_back(quantities[k].second);
  for (const auto& [key, a] : points) {
    const auto& [q, mu_p, inertial] = key;
    std::vector<std::string> row = {fmt("%g", q)};
    if (frictional) row.push_back(fmt("%g", mu_p));
    std::size_t seeds = 0;
    for (const auto& v : a.values) seeds = std::max(seeds, v.size());
    row.insert(row.end(), {fmt("%.4g", inertial), std::to_string(seeds)});
    for (std::size_t k = 0; k < quantities.size(); ++k) {
      if (!shown[k]) continue;
      const auto& v = a.values[k];
      if (v.empty()) {
        row.emplace_back("\u2013");
        continue;
      }
      double mean = 0.0;
      for (double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      double spread = a.errors[k].front();
      if (v.size() >= 2) {
        double ss = 0.0;
        for (double x : v) ss += (x - mean) * (x - mean);
        spread = std::sqrt(ss / static_cast<double>(v.size() - 1));
      }
      row.push_back(plus_minus(mean, spread));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

ReportData report_data(const std::string& copy, const FitWindow& fit, double taken) {
  ReportData c;
  c.taken = taken;
  {
    db::Store store = open_store(copy);  // with the vocabulary the plot script reads
    c.counts = store.counts();
    db::Filter f;
    f.state = db::TaskState::Running;
    c.running = store.tasks(f);
    f.state = db::TaskState::Failed;
    c.failed = store.tasks(f);
    c.eta = campaign_eta(store);
    // Fits per friction coefficient mu_p (one set for a frictionless campaign).
    const std::vector<db::Store::ResultRecord> results = store.results({});
    for (const double mu_p : result_frictions(results)) {
      SeedCalibrations calibrations;
      const ResultGrid grid = result_grid(results, &c.excluded, &calibrations, mu_p);
      for (auto& line : seed_calibration_lines(grid, calibrations))
        c.calibrated.push_back(mu_p > 0 ? "mu_p = " + number_text(mu_p) + ": " + line : line);
      const auto these = fit_curves(grid, fit, mu_p);
      c.fits.insert(c.fits.end(), these.begin(), these.end());
    }
    store.replace_curves(curve_rows(c.fits, fit));  // the snapshot's: what the figures draw
    c.points = points_table(store, results);
  }
  c.results = results_table(copy);
  return c;
}

}  // namespace rodflow::jobrunner
