#include "cli/report_command.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "exec/plot_script.hpp"
#include "campaign/queue.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"
#include "version.hpp"
#include "campaign/vocabulary.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        if ((c < 0x20 && ch != '\n' && ch != '\t' && ch != '\r') || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out;
}

std::string base64_encode(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t k = 0;
  for (; k + 3 <= bytes.size(); k += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[k]) << 16 |
                       static_cast<unsigned char>(bytes[k + 1]) << 8 |
                       static_cast<unsigned char>(bytes[k + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  const std::size_t rest = bytes.size() - k;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[k]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[k + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string pm(double v, double e, const char* fv = "%.4g", const char* fe = "%.2g") {
  return fmt(fv, v) + " \u00b1 " + fmt(fe, e);
}

// A folder under $TMPDIR (or /tmp), removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "rodflow-report-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot create a temporary folder " + pattern + ": " +
                               std::strerror(errno));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct CloseDb {
  void operator()(sqlite3* db) const noexcept { sqlite3_close(db); }
};
using Db = std::unique_ptr<sqlite3, CloseDb>;

Db open_db(const std::string& path, int flags) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  Db db(raw);
  if (rc != SQLITE_OK)
    throw std::runtime_error("cannot open database " + path + ": " +
                             (raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
  sqlite3_busy_timeout(db.get(), 10000);
  return db;
}

// A consistent copy of the database at one moment (workers may be writing:
// the backup reads one snapshot under WAL).
void snapshot_database(const std::string& from, const std::string& to) {
  Db src = open_db(from, SQLITE_OPEN_READONLY);
  Db dst = open_db(to, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3_backup* b = sqlite3_backup_init(dst.get(), "main", src.get(), "main");
  if (b == nullptr)
    throw std::runtime_error("cannot copy database " + from + ": " + sqlite3_errmsg(dst.get()));
  int rc = SQLITE_OK;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
    if (std::chrono::steady_clock::now() > give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE)
    throw std::runtime_error("--db " + from + ": cannot read it as an SQLite database (" +
                             sqlite3_errstr(rc) + ")");
}

// One cell of a query, as SQLite typed it.
struct Cell {
  int type = SQLITE_NULL;
  double real = 0.0;
  long long integer = 0;
  std::string text;
};
struct Query {
  std::vector<std::string> names;
  std::vector<std::vector<Cell>> rows;
};

Query run_query(sqlite3* db, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK)
    throw std::runtime_error(std::string("report: ") + sqlite3_errmsg(db) + " in " + sql);
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  Query q;
  const int n = sqlite3_column_count(raw);
  for (int c = 0; c < n; ++c) q.names.emplace_back(sqlite3_column_name(raw, c));
  int rc;
  while ((rc = sqlite3_step(raw)) == SQLITE_ROW) {
    std::vector<Cell> row(n);
    for (int c = 0; c < n; ++c) {
      Cell& cell = row[c];
      cell.type = sqlite3_column_type(raw, c);
      if (cell.type == SQLITE_INTEGER) cell.integer = sqlite3_column_int64(raw, c);
      if (cell.type == SQLITE_FLOAT) cell.real = sqlite3_column_double(raw, c);
      if (cell.type == SQLITE_TEXT || cell.type == SQLITE_BLOB) {
        const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(raw, c));
        cell.text.assign(t ? t : "", static_cast<std::size_t>(sqlite3_column_bytes(raw, c)));
      }
    }
    q.rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE)
    throw std::runtime_error(std::string("report: ") + sqlite3_errmsg(db) + " in " + sql);
  return q;
}

bool is_number(const Cell& c) { return c.type == SQLITE_INTEGER || c.type == SQLITE_FLOAT; }
double number(const Cell& c) {
  return c.type == SQLITE_INTEGER ? static_cast<double>(c.integer) : c.real;
}
std::string cell_text(const Cell& c) {
  if (c.type == SQLITE_NULL) return "\u2013";
  if (c.type == SQLITE_INTEGER) return std::to_string(c.integer);
  if (c.type == SQLITE_FLOAT) return fmt("%.6g", c.real);
  return c.text;
}

// The results of the done tasks, columns taken from the query itself (so a
// column added to the results table shows up here): every quantity X with
// an X_err column as "value +- error", the other columns as run details;
// columns NULL in every row, the key and the extra_json blob left out.
struct ResultsTable {
  std::vector<std::string> quantities, details;
  std::vector<std::vector<std::string>> quantity_rows, detail_rows;  // task, Q, I, seed first
};

ResultsTable results_table(sqlite3* db) {
  const Query q = run_query(db,
                            "SELECT t.id AS task, t.q AS q, t.inertial_number AS inertial, "
                            "t.seed AS seed, r.* FROM results r JOIN tasks t ON t.id = r.task_id "
                            "WHERE t.state = 'done' ORDER BY t.id");
  const int n = static_cast<int>(q.names.size());
  auto index_of = [&](const std::string& name) {
    for (int c = 4; c < n; ++c)
      if (q.names[c] == name) return c;
    return -1;
  };
  auto any_value = [&](int c) {
    return std::any_of(q.rows.begin(), q.rows.end(),
                       [c](const auto& row) { return row[c].type != SQLITE_NULL; });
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
  for (const auto& row : q.rows) {
    std::vector<std::string> head = {
        cell_text(row[0]), fmt("%g", number(row[1])), fmt("%.4g", number(row[2])),
        std::to_string(static_cast<std::uint64_t>(row[3].integer))};  // seed: a bit pattern
    auto qrow = head, drow = head;
    for (auto [c, e] : quantity_cols)
      qrow.push_back(!is_number(row[c])  ? cell_text(row[c])
                     : is_number(row[e]) ? pm(number(row[c]), number(row[e]))
                                         : fmt("%.4g", number(row[c])));
    for (int c : detail_cols) drow.push_back(cell_text(row[c]));
    t.quantity_rows.push_back(std::move(qrow));
    t.detail_rows.push_back(std::move(drow));
  }
  return t;
}

// The plot script's "wrote ..." lines name the temporary folder: they go to
// stderr, so that stdout says only where the page is.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::fflush(stdout);
    saved_ = dup(STDOUT_FILENO);
    if (saved_ >= 0) dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StdoutToStderr() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      dup2(saved_, STDOUT_FILENO);
      close(saved_);
    }
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;

 private:
  int saved_ = -1;
};

struct Figure {
  std::string name, png;  // file stem, file bytes
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read figure " + p.string());
  return s.str();
}

std::vector<Figure> make_figures(const std::string& db, const fs::path& dir,
                                 const std::string& workdir) {
  PlotOptions p;
  p.db = db;
  p.out = dir.string();
  p.workdir = workdir;
  int rc;
  {
    StdoutToStderr redirect;
    rc = plot(p);
  }
  if (rc != 0)
    throw std::runtime_error("the plot script failed (exit " + std::to_string(rc) +
                             ", its message above); no page written");
  // Every PNG the script made, in the order it wrote them (its order of
  // presentation), whatever their names.
  std::vector<std::pair<fs::file_time_type, fs::path>> pngs;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".png")
        pngs.emplace_back(e.last_write_time(), e.path());
  std::sort(pngs.begin(), pngs.end());
  std::vector<Figure> out;
  for (const auto& [time, path] : pngs) out.push_back({path.stem().string(), read_file(path)});
  return out;
}

// Small HTML builders; every text goes through html_escape.
class Html {
 public:
  Html& raw(std::string_view s) {
    out_ += s;
    return *this;
  }
  Html& text(std::string_view s) {
    out_ += html_escape(s);
    return *this;
  }
  Html& element(std::string_view tag, std::string_view content, std::string_view attrs = "") {
    out_ += "<" + std::string(tag) + (attrs.empty() ? "" : " ") + std::string(attrs) + ">";
    text(content);
    out_ += "</" + std::string(tag) + ">";
    return *this;
  }
  // A table with a header row and text cells.
  Html& table(std::string_view id, const std::vector<std::string>& header,
              const std::vector<std::vector<std::string>>& rows) {
    raw("<div class=\"scroll\"><table id=\"").text(id).raw("\"><thead><tr>");
    for (const auto& h : header) element("th", h);
    raw("</tr></thead><tbody>\n");
    for (const auto& r : rows) {
      raw("<tr>");
      for (const auto& c : r) element("td", c);
      raw("</tr>\n");
    }
    return raw("</tbody></table></div>\n");
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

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
th { background: #f2f2f2; position: sticky; top: 0; }
tbody tr:nth-child(even) { background: #fafafa; }
pre { white-space: pre-wrap; margin: 0; font-size: 12px; max-width: 70em; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; }
)css";

// On load the body records how many images there are and how many decoded
// (naturalWidth > 0): a test, or a reader, sees a broken figure at once.
constexpr const char* kScript = R"js(
window.addEventListener('load', function () {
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

// Everything the page shows, gathered from the snapshot.
struct Campaign {
  double taken = 0.0;  // unix seconds of the snapshot
  std::map<std::string, int> counts;
  std::vector<db::Task> running, failed;
  CampaignEta eta;
  std::vector<std::string> excluded;
  std::vector<std::string> calibrated;  // seed_calibration_lines
  std::vector<QuantityFit> fits;
  ResultsTable results;
  std::vector<Figure> figures;
};

std::string page(const ReportOptions& o, const Campaign& c) {
  Html h;
  h.raw("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
  h.element("title", "rodflow report: " + o.db);
  h.raw("\n<style>").raw(kStyle).raw("</style>\n<script>").raw(kScript).raw("</script>\n");
  h.raw("</head>\n<body>\n");
  h.element("h1", "rodflow report");
  h.element("p",
            "database " + o.db + (o.workdir.empty() ? "" : ", workdir " + o.workdir) +
                "; snapshot " + utc_text(c.taken) + " by rodflow " + build::version + " (git " +
                build::git_hash + ")",
            "class=\"meta\"");
  const bool done = !c.results.quantity_rows.empty();
  if (!done)
    h.element("p", "No finished task yet: no results, no curves, no figures.",
              "class=\"empty\" id=\"no-results\"");

  // Tasks: as `rodflow status`.
  h.element("h2", "Tasks");
  {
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
  const std::string eta = eta_text(c.eta);
  h.element("p", eta.empty() ? "No task queued or running." : eta, "id=\"eta\"");
  if (!c.running.empty()) {
    h.element("h3", "Running");
    std::vector<std::vector<std::string>> rows;
    for (const auto& t : c.running)
      rows.push_back({std::to_string(t.id), fmt("%g", t.q), fmt("%.4g", t.inertial),
                      std::to_string(t.seed), t.lease_owner,
                      t.heartbeat > 0 ? fmt("%.0f s ago", c.taken - t.heartbeat) : "never",
                      fmt("%.0f %%", 100.0 * t.progress), t.progress_text});
    h.table("running", {"task", "Q", "I", "seed", "on", "heartbeat", "progress", "status"}, rows);
  }
  if (!c.failed.empty()) {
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

  // Results: as `rodflow results`, one row per done task.
  h.element("h2", "Results");
  if (done) {
    h.element("p",
              "Steady-state averages of each done task with their statistical errors "
              "(block averages), one row per task.",
              "class=\"note\"");
    std::vector<std::string> head = {"task", "Q", "I", "seed"};
    auto qh = head, dh = head;
    qh.insert(qh.end(), c.results.quantities.begin(), c.results.quantities.end());
    dh.insert(dh.end(), c.results.details.begin(), c.results.details.end());
    h.table("results", qh, c.results.quantity_rows);
    h.raw("<details><summary>Run details (strains, steps, CPU, stop reason, build)</summary>\n");
    h.table("run-details", dh, c.results.detail_rows);
    h.raw("</details>\n");
  } else {
    h.element("p", "No finished task yet.", "class=\"empty\"");
  }

  // Curves: as `rodflow aggregate`, over the same window.
  h.element("h2", "Quasi-static curves");
  if (done) {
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
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> notes;
    for (const auto& f : c.fits) {
      if (!f.fixed) {
        notes.push_back("Q = " + fmt("%g", f.q) + ", " + f.quantity + ": no fit: " + f.error);
        continue;
      }
      const auto& x = *f.fixed;
      rows.push_back({fmt("%g", f.q), f.quantity, pm(x.c, x.c_error, "%.5g"), pm(x.a, x.a_error),
                      fmt("%g", f.alpha), std::to_string(x.points), fmt("%.3g", x.reduced_chi2),
                      fmt("%.3g", x.error_scale),
                      f.free ? pm(f.free->alpha, f.free->alpha_error, "%.3g") : "(needs 4 points)",
                      f.free ? pm(f.free->c, f.free->c_error) : ""});
    }
    h.table("curves",
            {"Q", "quantity", "value (I\u21920)", "coefficient", "alpha", "points", "chi2/dof",
             "err x", "free alpha", "free value"},
            rows);
    if (!notes.empty() || !c.excluded.empty() || !c.calibrated.empty()) {
      h.raw("<ul class=\"note\" id=\"curve-notes\">\n");
      for (const auto& n : notes) h.element("li", n);
      for (const auto& n : c.calibrated) h.element("li", n);
      for (const auto& e : c.excluded)
        h.element("li", "left out: " + e +
                            " never found a steady state (stop_reason max_strain_not_steady)");
      h.raw("</ul>\n");
    }
  } else {
    h.element("p", "No finished task yet: no curves.", "class=\"empty\"");
  }

  h.element("h2", "Figures");
  if (c.figures.empty()) h.element("p", "No figures (no finished task).", "class=\"empty\"");
  for (const auto& f : c.figures) {
    std::string caption = f.name;
    std::replace(caption.begin(), caption.end(), '_', ' ');
    h.raw("<figure><img alt=\"").text(f.name).raw("\" src=\"data:image/png;base64,");
    h.raw(base64_encode(f.png)).raw("\">");
    h.element("figcaption", caption).raw("</figure>\n");
  }
  h.raw("</body></html>\n");
  return h.str();
}

// Writes beside the target and renames: readers see the old page or the new
// one, never a part.
void write_atomically(const fs::path& out, const std::string& text) {
  const fs::path tmp =
      out.parent_path() / ("." + out.filename().string() + ".tmp-" + std::to_string(getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    f << text;
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string() + " (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + out.string() + ": " +
                             ec.message());
  }
}

void check_options(const ReportOptions& o) {
  check_fit_window(o.fit);
  if (o.db.empty() || !fs::is_regular_file(o.db))
    throw ParameterError("--db '" + o.db + "': no such file");
  if (o.out.empty()) throw ParameterError("--out: empty; give the HTML file to write");
  const fs::path out(o.out);
  if (fs::is_directory(out))
    throw ParameterError("--out '" + o.out + "' is a folder; give the HTML file to write");
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder))
    throw ParameterError("--out '" + o.out + "': folder '" + folder.string() + "' does not exist");
  if (access(folder.c_str(), W_OK) != 0)
    throw ParameterError("--out '" + o.out + "': folder '" + folder.string() + "' is not writable");
  if (!o.workdir.empty() && !fs::is_directory(o.workdir))
    throw ParameterError("--workdir '" + o.workdir + "': no such folder");
}

}  // namespace

int report(const ReportOptions& o) {
  check_options(o);
  TempDir tmp;
  const std::string copy = (tmp.path() / "campaign.db").string();
  const double taken = db::unix_now();
  snapshot_database(o.db, copy);

  Campaign c;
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
    SeedCalibrations calibrations;
    const ResultGrid grid = result_grid(store, &c.excluded, &calibrations);
    c.calibrated = seed_calibration_lines(grid, calibrations);
    c.fits = fit_curves(grid, o.fit);
    store.replace_curves(curve_rows(c.fits, o.fit));  // the snapshot's: what the figures draw
  }
  {
    Db db = open_db(copy, SQLITE_OPEN_READONLY);
    c.results = results_table(db.get());
  }
  if (!c.results.quantity_rows.empty())
    c.figures = make_figures(copy, tmp.path() / "figures", o.workdir);

  write_atomically(fs::path(o.out), page(o, c));
  std::printf("wrote %s: %zu done task(s), %zu curve fit(s), %zu figure(s)\n", o.out.c_str(),
              c.results.quantity_rows.size(),
              static_cast<std::size_t>(std::count_if(c.fits.begin(), c.fits.end(),
                                                     [](const auto& f) { return f.fixed; })),
              c.figures.size());
  return 0;
}

}  // namespace rodflow::jobrunner
