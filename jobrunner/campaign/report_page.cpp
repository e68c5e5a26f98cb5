#include "campaign/report_page.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <string_view>
#include <vector>

#include "io/html.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

namespace {

std::string fmt(const char* f, double v) { return number_text(v, f); }

constexpr const char* kStyle = R"css(
body { font: 14px/1.45 system-ui, sans-serif; margin: 1.5em 2em; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
.meta, .note { color: #555; }
.empty { font-weight: bold; color: #a40; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ddd; padding: 2px 8px; text-align: left; white-space: nowrap;
         font-variant-numeric: tabular-nums; }
th { background: #f2f2f2; position: sticky; top: 0; cursor: pointer; }
tbody tr:nth-child(even) { background: #fafafa; }
pre { white-space: pre-wrap; margin: 0; font-size: 12px; max-width: 70em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; }
)css";

// The campaign block: label and text rows that wrap within the page.
constexpr const char* kCampaignStyle = R"css(
#campaign { width: 100%; max-width: 100em; table-layout: fixed; }
#campaign td { white-space: normal; overflow-wrap: anywhere; vertical-align: top; }
#campaign td.label { width: 7em; font-weight: bold; background: #f2f2f2; }
)css";

// On load the body records how many images there are and how many decoded
// (naturalWidth > 0): a test, or a reader, sees a broken figure at once.
constexpr const char* kScript = R"js(
window.addEventListener('load', function () {
  // Every table sorts by a column when its head is clicked (numbers by the
  // value before any +-, the rest as text; a second click reverses).
  var heads = document.querySelectorAll('th');
  for (var h = 0; h < heads.length; ++h) heads[h].addEventListener('click', function () {
    var th = this, table = th.closest('table'), body = table.tBodies[0];
    var col = Array.prototype.indexOf.call(th.parentNode.children, th);
    var up = th.getAttribute('data-sorted') !== 'up';
    var rows = Array.prototype.slice.call(body.rows);
    var key = function (r) {
      var t = r.cells[col] ? r.cells[col].textContent : '';
      var x = parseFloat(t);
      return isNaN(x) ? t : x;
    };
    rows.sort(function (a, b) {
      var x = key(a), y = key(b);
      var d = (typeof x === typeof y) ? (x < y ? -1 : x > y ? 1 : 0) : (typeof x === 'number' ? -1 : 1);
      return up ? d : -d;
    });
    for (var k = 0; k < rows.length; ++k) body.appendChild(rows[k]);
    th.setAttribute('data-sorted', up ? 'up' : 'down');
  });
  var images = document.querySelectorAll('img'), loaded = 0;
  for (var k = 0; k < images.length; ++k)
    if (images[k].complete && images[k].naturalWidth > 0) ++loaded;
  document.body.setAttribute('data-figures', images.length);
  document.body.setAttribute('data-figures-loaded', loaded);
});
)js";

std::string utc_text(double unix_seconds) {
  const auto t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

void page_head(Html& h, const ReportOptions& o, const ReportData& c) {
  h.raw("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
  h.element("title", "rodflow report: " + o.db);
  h.raw("\n<style>").raw(kStyle);
  if (!o.campaign.empty()) h.raw(kCampaignStyle);
  h.raw("</style>\n<script>").raw(kScript).raw("</script>\n");
  h.raw("</head>\n<body>\n");
  h.element("h1", "rodflow report");
  h.element("p",
            "database " + o.db + (o.workdir.empty() ? "" : ", workdir " + o.workdir) +
                "; snapshot " + utc_text(c.taken) + " by rodflow " + build::version + " (git " +
                build::git_hash + ")",
            "class=\"meta\"");
}

// What the campaign file states (campaign report only), before any result.
void campaign_block(Html& h, const ReportOptions& o) {
  if (o.campaign.empty()) return;
  h.raw("<table id=\"campaign\"><tbody>\n");
  for (const auto& [label, text] : o.campaign) {
    h.raw("<tr>").element("td", label, "class=\"label\"").element("td", text).raw("</tr>\n");
  }
  h.raw("</tbody></table>\n");
}

void figures_section(Html& h, const ReportData& c) {
  h.element("h2", "Figures");
  if (c.figures.empty()) h.element("p", "No figures (no finished task).", "class=\"empty\"");
  for (const auto& f : c.figures) {
    std::string caption = f.name;
    std::replace(caption.begin(), caption.end(), '_', ' ');
    h.raw("<figure><img alt=\"").text(f.name).raw("\" src=\"data:image/png;base64,");
    h.raw(base64_encode(f.png)).raw("\">");
    h.element("figcaption", caption).raw("</figure>\n");
  }
}

// The curves table's rows (friction column included), the notes of the
// fits that failed, and how many fixed fits have chi2/dof > kFlagReducedChi2.
struct CurvesTable {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> notes;
  int flagged = 0;
};

CurvesTable curves_table(const std::vector<QuantityFit>& fits) {
  CurvesTable t;
  for (const auto& f : fits) {
    if (!f.fixed) {
      t.notes.push_back("Q = " + fmt("%g", f.q) +
                        (f.friction > 0 ? ", mu_p = " + fmt("%g", f.friction) : std::string()) +
                        ", " + f.quantity + ": no fit: " + f.error);
      continue;
    }
    const auto& x = *f.fixed;
    const bool bad_form = x.reduced_chi2 > kFlagReducedChi2;
    t.flagged += bad_form ? 1 : 0;
    t.rows.push_back(
        {fmt("%g", f.q), fmt("%g", f.friction), f.quantity, plus_minus(x.c, x.c_error, "%.5g"),
         std::isfinite(f.form_systematic)
             ? fmt("%.2g", f.form_systematic) + " (" + f.form_source + ")"
             : "\u2013",
         plus_minus(x.a, x.a_error), fmt("%g", f.alpha), std::to_string(x.points),
         fmt("%.3g", x.reduced_chi2) + (bad_form ? " !" : ""), fmt("%.3g", x.error_scale),
         f.free ? plus_minus(f.free->alpha, f.free->alpha_error, "%.3g") : "(needs 4 points)",
         f.free ? plus_minus(f.free->c, f.free->c_error) : ""});
  }
  return t;
}

// The measures of friction at I -> 0 (fitted for mu_p > 0 only): one row per
// (Q, mu_p), one column per quantity; nothing for a frictionless campaign.
void friction_table(Html& h, const std::vector<QuantityFit>& fits) {
  std::vector<std::string> names;  // in the order of the fits (the vocabulary's)
  std::map<std::pair<double, double>, std::map<std::string, std::string>> cells;
  for (const auto& f : fits) {
    const observe::QuantityInfo* info = observe::find_quantity(f.quantity);
    if (!f.fixed || info == nullptr || !fitted_with_friction(*info)) continue;
    if (std::find(names.begin(), names.end(), f.quantity) == names.end())
      names.push_back(f.quantity);
    cells[{f.friction, f.q}][f.quantity] = plus_minus(f.fixed->c, f.fixed->c_error) +
                                           (f.fixed->reduced_chi2 > kFlagReducedChi2 ? " !" : "");
  }
  if (cells.empty()) return;
  std::vector<std::string> head = {"mu_p", "Q"};
  for (const auto& n : names) head.push_back(n + " (I\u21920)");
  std::vector<std::vector<std::string>> rows;
  for (const auto& [key, by_name] : cells) {
    std::vector<std::string> row = {fmt("%g", key.first), fmt("%g", key.second)};
    for (const auto& n : names) row.push_back(by_name.count(n) ? by_name.at(n) : "\u2013");
    rows.push_back(std::move(row));
  }
  h.element("h3", "Friction at I \u2192 0");
  h.element("p",
            "The quasi-static sliding fraction (contacts at the Coulomb limit) and mobilisation "
            "(mean |F_t| / (mu_p F_n)) per mu_p > 0, from the fits above (alpha as for mu).",
            "class=\"note\"");
  h.table("friction-curves", head, rows);
}

// Curves: as `rodflow aggregate`, over the same window.
void curves_section(Html& h, const ReportOptions& o, const ReportData& c, bool done) {
  h.element("h2", "Quasi-static curves");
  if (!done) {
    h.element("p", "No finished task yet: no curves.", "class=\"empty\"");
    return;
  }
  h.element("p",
            "Fits of y(I) = y_c + y_1 I^alpha per Q over I in [" + fmt("%g", o.fit.i_min) + ", " +
                fmt("%g", o.fit.i_max) + "], alpha = " + fmt("%g", o.fit.alpha) + " (" +
                fmt("%g", o.fit.alpha_z) +
                " for z); seeds of one (Q, I) combined, the errors of points with fewer "
                "than 3 seeds calibrated by the seeds' spread at the Q's points with 3 or "
                "more (as aggregate prints: listed below); errors scaled by sqrt(chi2/dof) where "
                "it exceeds 1 "
                "(err x). The free-alpha fit is a check.",
            "class=\"note\"");
  CurvesTable t = curves_table(c.fits);
  // The friction column only where a run had friction.
  const bool frictional = std::any_of(c.fits.begin(), c.fits.end(),
                                      [](const QuantityFit& f) { return f.friction > 0; });
  std::vector<std::string> head = {
      "Q",           "mu_p",      "quantity", "value (I\u21920)", "form systematic",
      "coefficient", "alpha",     "points",   "chi2/dof",         "err x",
      "free alpha",  "free value"};
  if (!frictional) {
    head.erase(head.begin() + 1);
    for (auto& r : t.rows) r.erase(r.begin() + 1);
  }
  h.table("curves", head, t.rows);
  h.element("p",
            "Form systematic: the largest shift of the value under another form of the fit "
            "(the free-alpha fit, alpha \u2213 " +
                fmt("%g", kFormAlphaStep) + "), beside its statistical error." +
                (t.flagged > 0 ? " ! marks chi2/dof > " + fmt("%g", kFlagReducedChi2) + " (" +
                                     std::to_string(t.flagged) +
                                     " fit(s)): the form does not describe the points; read "
                                     "the value with its form systematic."
                               : std::string()),
            "class=\"note\" id=\"form-systematic\"");
  friction_table(h, c.fits);
  if (!t.notes.empty() || !c.excluded.empty() || !c.calibrated.empty()) {
    h.raw("<ul class=\"note\" id=\"curve-notes\">\n");
    for (const auto& n : t.notes) h.element("li", n);
    for (const auto& n : c.calibrated) h.element("li", n);
    for (const auto& e : c.excluded)
      h.element("li", "left out: " + e +
                          " never found a steady state (stop_reason max_strain_not_steady)");
    h.raw("</ul>\n");
  }
}

// Results: one row per (Q, mu_p, I) point, every task's row behind it.
void results_section(Html& h, const ReportData& c, bool done) {
  h.element("h2", "Results");
  if (!done) {
    h.element("p", "No finished task yet.", "class=\"empty\"");
    return;
  }
  h.element("p",
            "One row per point: the seeds' mean of each quantity \u00b1 their spread (the "
            "standard deviation of the seeds; with one seed, the run's own error). Click a "
            "column's head to sort.",
            "class=\"note\"");
  h.table("points", c.points.header, c.points.rows);
  h.raw(
      "<details id=\"every-task\"><summary>Every task: its steady-state averages with their "
      "statistical errors (block averages), as <code>rodflow results</code></summary>\n");
  std::vector<std::string> head = {"task", "Q", "I", "seed"};
  auto qh = head, dh = head;
  qh.insert(qh.end(), c.results.quantities.begin(), c.results.quantities.end());
  dh.insert(dh.end(), c.results.details.begin(), c.results.details.end());
  h.table("results", qh, c.results.quantity_rows);
  if (c.results.unconverged > 0)
    h.element("p",
              "* error not converged (" + std::to_string(c.results.unconverged) +
                  " value(s)): the run was too short for the correlation time of that "
                  "quantity, so its error bar is a lower bound; average longer.",
              "class=\"note\" id=\"not-converged\"");
  h.raw("</details>\n");
  h.raw("<details><summary>Run details (strains, steps, CPU, stop reason, build)</summary>\n");
  h.table("run-details", dh, c.results.detail_rows);
  h.raw("</details>\n");
}

void task_counts_table(Html& h, const ReportData& c) {
  std::vector<std::string> header, row;
  int total = 0;
  for (const char* s : {"queued", "running", "done", "failed", "cancelled"}) {
    header.emplace_back(s);
    const int n = c.counts.count(s) ? c.counts.at(s) : 0;
    row.push_back(std::to_string(n));
    total += n;
  }
  header.emplace_back("total");
  row.push_back(std::to_string(total));
  h.table("task-counts", header, {row});
}

void running_table(Html& h, const ReportData& c) {
  h.element("h3", "Running");
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : c.running)
    rows.push_back({std::to_string(t.id), fmt("%g", t.q), fmt("%.4g", t.inertial),
                    std::to_string(t.seed), t.lease_owner,
                    t.heartbeat > 0 ? fmt("%.0f s ago", c.taken - t.heartbeat) : "never",
                    fmt("%.0f %%", 100.0 * t.progress), t.progress_text});
  h.table("running", {"task", "Q", "I", "seed", "on", "heartbeat", "progress", "status"}, rows);
}

// Failed tasks, each error in a <pre> (its lines kept).
void failed_table(Html& h, const ReportData& c) {
  h.element("h3", "Failed");
  h.raw("<div class=\"scroll\"><table id=\"failed\"><thead><tr>");
  for (const char* th : {"task", "Q", "I", "seed", "attempts", "error"}) h.element("th", th);
  h.raw("</tr></thead><tbody>\n");
  for (const auto& t : c.failed) {
    h.raw("<tr>");
    for (const std::string& cell : {std::to_string(t.id), fmt("%g", t.q), fmt("%.4g", t.inertial),
                                    std::to_string(t.seed), std::to_string(t.attempts)})
      h.element("td", cell);
    h.raw("<td>").element("pre", t.last_error).raw("</td></tr>\n");
  }
  h.raw("</tbody></table></div>\n");
}

// Tasks: as `rodflow status` (last: what a reader came for is above).
void tasks_section(Html& h, const ReportData& c) {
  h.element("h2", "Tasks");
  task_counts_table(h, c);
  const std::string eta = eta_text(c.eta);
  h.element("p", eta.empty() ? "No task queued or running." : eta, "id=\"eta\"");
  if (!c.running.empty()) running_table(h, c);
  if (!c.failed.empty()) failed_table(h, c);
}

}  // namespace

std::string report_page(const ReportOptions& o, const ReportData& c) {
  Html h;
  page_head(h, o, c);
  campaign_block(h, o);
  const bool done = !c.results.quantity_rows.empty();
  if (!done)
    h.element("p", "No finished task yet: no results, no curves, no figures.",
              "class=\"empty\" id=\"no-results\"");
  figures_section(h, c);
  curves_section(h, o, c, done);
  results_section(h, c, done);
  tasks_section(h, c);
  h.raw("</body></html>\n");
  return h.str();
}

}  // namespace rodflow::jobrunner
