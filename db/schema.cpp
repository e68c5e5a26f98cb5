// The store's schema: versions 1-9 (frozen texts; a new version is a new
// migration step), the migration of an older database, and the declared
// quantities with the views over the results.
#include <signal.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <variant>

#include "sqlite.hpp"
#include "store.hpp"
#include "store_internal.hpp"

namespace rodflow::db {

namespace {

constexpr int kSchemaVersion = 9;

// Version 1 of the schema. Frozen: a later version adds a migration step in
// Store::migrate instead of editing this text.
constexpr std::string_view kSchemaV1 = R"sql(
CREATE TABLE tasks (
  id INTEGER PRIMARY KEY,
  q REAL NOT NULL,
  inertial_number REAL NOT NULL,
  seed INTEGER NOT NULL,
  params_json TEXT NOT NULL,
  params_hash TEXT NOT NULL UNIQUE,
  state TEXT NOT NULL DEFAULT 'queued'
    CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_owner TEXT,
  lease_token TEXT,
  lease_expiry REAL,
  heartbeat REAL,
  progress REAL NOT NULL DEFAULT 0,
  progress_text TEXT NOT NULL DEFAULT '',
  checkpoint_path TEXT,
  checkpoint_step INTEGER NOT NULL DEFAULT 0,
  last_error TEXT,
  parent_id INTEGER REFERENCES tasks(id),
  submitted_at TEXT NOT NULL,
  updated_at TEXT NOT NULL
);
CREATE INDEX tasks_by_state ON tasks(state, id);
CREATE INDEX tasks_by_parent ON tasks(parent_id);
CREATE TABLE attempts (
  id INTEGER PRIMARY KEY,
  task_id INTEGER NOT NULL REFERENCES tasks(id),
  host TEXT NOT NULL,
  pid INTEGER NOT NULL,
  owner TEXT NOT NULL,
  started_at TEXT NOT NULL,
  ended_at TEXT,
  resumed_from_step INTEGER NOT NULL DEFAULT 0,
  outcome TEXT NOT NULL
    CHECK (outcome IN ('running', 'done', 'failed', 'released', 'lost', 'cancelled'))
);
CREATE INDEX attempts_by_task ON attempts(task_id);
CREATE TABLE results (
  task_id INTEGER PRIMARY KEY REFERENCES tasks(id),
  mu REAL, mu_err REAL,
  n1 REAL, n1_err REAL,
  n2 REAL, n2_err REAL,
  phi REAL, phi_err REAL,
  z REAL, z_err REAL,
  z_nr REAL, z_nr_err REAL,
  theta_av REAL, theta_av_err REAL,
  s REAL, s_err REAL,
  p REAL, p_err REAL,
  inertial_measured REAL, inertial_measured_err REAL,
  strain_averaged REAL,
  steps REAL,
  samples REAL,
  wall_seconds REAL,
  particle_steps_per_second REAL,
  version TEXT,
  git_hash TEXT,
  build_type TEXT,
  compiler TEXT,
  host TEXT,
  extra_json TEXT,
  finished_at TEXT NOT NULL
);
)sql";

// Version 2: the fitted quasi-static curves and views for common questions.
constexpr std::string_view kSchemaV2 = R"sql(
CREATE TABLE curves (
  q REAL NOT NULL,
  quantity TEXT NOT NULL,
  fit TEXT NOT NULL CHECK (fit IN ('fixed', 'free')),
  value REAL, error REAL,
  coefficient REAL, coefficient_error REAL,
  alpha REAL, alpha_error REAL,
  i_min REAL, i_max REAL,
  points INTEGER,
  reduced_chi2 REAL,
  PRIMARY KEY (q, quantity, fit)
);
CREATE VIEW results_full AS
  SELECT t.id AS task_id, t.q AS q, t.inertial_number AS inertial, t.seed AS seed, r.*
  FROM results r JOIN tasks t ON t.id = r.task_id;
CREATE VIEW results_by_point AS
  SELECT t.q AS q, t.inertial_number AS inertial, count(*) AS seeds,
    avg(r.mu) AS mu, sqrt(sum(r.mu_err * r.mu_err)) / count(*) AS mu_err,
    avg(r.n1) AS n1, sqrt(sum(r.n1_err * r.n1_err)) / count(*) AS n1_err,
    avg(r.n2) AS n2, sqrt(sum(r.n2_err * r.n2_err)) / count(*) AS n2_err,
    avg(r.phi) AS phi, sqrt(sum(r.phi_err * r.phi_err)) / count(*) AS phi_err,
    avg(r.z) AS z, sqrt(sum(r.z_err * r.z_err)) / count(*) AS z_err,
    avg(r.z_nr) AS z_nr, sqrt(sum(r.z_nr_err * r.z_nr_err)) / count(*) AS z_nr_err,
    avg(r.theta_av) AS theta_av, sqrt(sum(r.theta_av_err * r.theta_av_err)) / count(*) AS theta_av_err,
    avg(r.s) AS s, sqrt(sum(r.s_err * r.s_err)) / count(*) AS s_err
  FROM results r JOIN tasks t ON t.id = r.task_id
  GROUP BY t.q, t.inertial_number;
CREATE VIEW curves_fixed AS
  SELECT q, quantity, value, error, coefficient, alpha, points, reduced_chi2
  FROM curves WHERE fit = 'fixed';
)sql";

// Version 3: how each run ended (automatic stopping), where its averages
// began, and the CPU time of its last attempt.
constexpr std::string_view kSchemaV3 = R"sql(
ALTER TABLE results ADD COLUMN strain_steady REAL;
ALTER TABLE results ADD COLUMN strain_total REAL;
ALTER TABLE results ADD COLUMN stop_reason TEXT;
ALTER TABLE results ADD COLUMN cpu_seconds REAL;
)sql";

// Version 4: tasks handed to a batch scheduler (Slurm): the array job and
// index of the element that runs the task, and the task's directory there.
// Such a task is 'running' with no lease expiry: workers never reclaim it;
// `ingest` completes or fails it from the element's files.
constexpr std::string_view kSchemaV4 = R"sql(
ALTER TABLE tasks ADD COLUMN slurm_job TEXT;
ALTER TABLE tasks ADD COLUMN slurm_index INTEGER;
ALTER TABLE tasks ADD COLUMN task_dir TEXT;
)sql";

// Version 5: the caller's vocabulary of output quantities
// (declare_quantities fills it, adds their results columns and rebuilds the
// views over them).
constexpr std::string_view kSchemaV5 = R"sql(
CREATE TABLE quantities (
  name TEXT PRIMARY KEY,
  position INTEGER NOT NULL,
  result_column TEXT,
  unit TEXT NOT NULL,
  symbol TEXT NOT NULL,
  meaning TEXT NOT NULL,
  applies TEXT NOT NULL,
  fit TEXT NOT NULL,
  target INTEGER NOT NULL
);
)sql";

// Version 6: which quantities' errors had not converged in a run (comma
// separated; '' none; NULL for results written before), and the campaign's
// settings (its fit window: set once, used by aggregate, report, refine).
constexpr std::string_view kSchemaV6 = R"sql(
ALTER TABLE results ADD COLUMN errors_not_converged TEXT;
CREATE TABLE settings (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
)sql";

// Version 7: the form systematic of each fixed-alpha fit (the largest shift
// of its quasi-static value when the fit's form changes: the free-alpha fit,
// alpha -+ 0.1), beside its statistical error.
constexpr std::string_view kSchemaV7 = R"sql(
ALTER TABLE curves ADD COLUMN form_systematic REAL;
)sql";

// Version 8: friction. The curves are fitted per (Q, friction coefficient
// mu_p): the table gets a friction column in its key (rebuilt, rows kept,
// friction 0); results_full and results_by_point name each task's friction
// (0 where its parameters have none: frictionless).
constexpr std::string_view kSchemaV8 = R"sql(
CREATE TABLE curves_v8 (
  q REAL NOT NULL,
  friction REAL NOT NULL DEFAULT 0,
  quantity TEXT NOT NULL,
  fit TEXT NOT NULL CHECK (fit IN ('fixed', 'free')),
  value REAL, error REAL,
  coefficient REAL, coefficient_error REAL,
  alpha REAL, alpha_error REAL,
  i_min REAL, i_max REAL,
  points INTEGER,
  reduced_chi2 REAL,
  form_systematic REAL,
  PRIMARY KEY (q, friction, quantity, fit)
);
INSERT INTO curves_v8 (q, quantity, fit, value, error, coefficient, coefficient_error, alpha,
  alpha_error, i_min, i_max, points, reduced_chi2, form_systematic)
  SELECT q, quantity, fit, value, error, coefficient, coefficient_error, alpha, alpha_error,
    i_min, i_max, points, reduced_chi2, form_systematic FROM curves;
DROP VIEW curves_fixed;
DROP TABLE curves;
ALTER TABLE curves_v8 RENAME TO curves;
CREATE VIEW curves_fixed AS
  SELECT q, friction, quantity, value, error, coefficient, alpha, points, reduced_chi2,
    form_systematic
  FROM curves WHERE fit = 'fixed';
DROP VIEW results_full;
CREATE VIEW results_full AS
  SELECT t.id AS task_id, t.q AS q, t.inertial_number AS inertial,
    COALESCE(json_extract(t.params_json, '$.friction'), 0) AS friction, t.seed AS seed, r.*
  FROM results r JOIN tasks t ON t.id = r.task_id;
)sql";

// Schema 2's results_by_point with the friction of version 8, for a file
// whose vocabulary (table quantities) is still empty.
constexpr std::string_view kResultsByPointV8 = R"sql(
DROP VIEW IF EXISTS results_by_point;
CREATE VIEW results_by_point AS
  SELECT t.q AS q, t.inertial_number AS inertial,
    COALESCE(json_extract(t.params_json, '$.friction'), 0) AS friction, count(*) AS seeds,
    avg(r.mu) AS mu, sqrt(sum(r.mu_err * r.mu_err)) / count(*) AS mu_err,
    avg(r.n1) AS n1, sqrt(sum(r.n1_err * r.n1_err)) / count(*) AS n1_err,
    avg(r.n2) AS n2, sqrt(sum(r.n2_err * r.n2_err)) / count(*) AS n2_err,
    avg(r.phi) AS phi, sqrt(sum(r.phi_err * r.phi_err)) / count(*) AS phi_err,
    avg(r.z) AS z, sqrt(sum(r.z_err * r.z_err)) / count(*) AS z_err,
    avg(r.z_nr) AS z_nr, sqrt(sum(r.z_nr_err * r.z_nr_err)) / count(*) AS z_nr_err,
    avg(r.theta_av) AS theta_av, sqrt(sum(r.theta_av_err * r.theta_av_err)) / count(*) AS theta_av_err,
    avg(r.s) AS s, sqrt(sum(r.s_err * r.s_err)) / count(*) AS s_err
  FROM results r JOIN tasks t ON t.id = r.task_id
  GROUP BY t.q, friction, t.inertial_number;
)sql";

// Version 9: one name per concept. The tasks column of the inertial number
// is `inertial`, the name of the parameter vocabulary, the params JSON and
// the views (it was inertial_number). results_full is recreated over it; the
// views over the quantities (results_by_point, results_long) are rebuilt in
// Store::migrate. The views keep their columns.
constexpr std::string_view kSchemaV9 = R"sql(
ALTER TABLE tasks RENAME COLUMN inertial_number TO inertial;
DROP VIEW results_full;
CREATE VIEW results_full AS
  SELECT t.id AS task_id, t.q AS q, t.inertial AS inertial,
    COALESCE(json_extract(t.params_json, '$.friction'), 0) AS friction, t.seed AS seed, r.*
  FROM results r JOIN tasks t ON t.id = r.task_id;
)sql";

// kResultsByPointV8 over the column of version 9, for a file whose
// vocabulary (table quantities) is still empty.
constexpr std::string_view kResultsByPointV9 = R"sql(
DROP VIEW IF EXISTS results_by_point;
CREATE VIEW results_by_point AS
  SELECT t.q AS q, t.inertial AS inertial,
    COALESCE(json_extract(t.params_json, '$.friction'), 0) AS friction, count(*) AS seeds,
    avg(r.mu) AS mu, sqrt(sum(r.mu_err * r.mu_err)) / count(*) AS mu_err,
    avg(r.n1) AS n1, sqrt(sum(r.n1_err * r.n1_err)) / count(*) AS n1_err,
    avg(r.n2) AS n2, sqrt(sum(r.n2_err * r.n2_err)) / count(*) AS n2_err,
    avg(r.phi) AS phi, sqrt(sum(r.phi_err * r.phi_err)) / count(*) AS phi_err,
    avg(r.z) AS z, sqrt(sum(r.z_err * r.z_err)) / count(*) AS z_err,
    avg(r.z_nr) AS z_nr, sqrt(sum(r.z_nr_err * r.z_nr_err)) / count(*) AS z_nr_err,
    avg(r.theta_av) AS theta_av, sqrt(sum(r.theta_av_err * r.theta_av_err)) / count(*) AS theta_av_err,
    avg(r.s) AS s, sqrt(sum(r.s_err * r.s_err)) / count(*) AS s_err
  FROM results r JOIN tasks t ON t.id = r.task_id
  GROUP BY t.q, friction, t.inertial;
)sql";

}  // namespace

void Store::read_value_columns() {
  value_columns_.clear();
  Statement s(db_.get(), "PRAGMA table_info(results)", what("read the results columns"));
  while (s.step()) {
    const std::string name = s.column_text(1);
    if (name == "task_id" || name == "finished_at") continue;
    bool text = false;
    for (const auto c : kTextColumns) text = text || c == name;
    if (!text) value_columns_.push_back(name);
  }
}

namespace {

bool sql_identifier(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool ok = (c >= 'a' && c <= 'z') || c == '_' || (i > 0 && c >= '0' && c <= '9');
    if (!ok) return false;
  }
  return true;
}

std::vector<QuantityColumn> read_quantities(sqlite3* db, const std::string& w) {
  Statement s(db,
              "SELECT name, COALESCE(result_column, ''), unit, symbol, meaning, applies, fit, "
              "target FROM quantities ORDER BY position, name",
              w);
  std::vector<QuantityColumn> out;
  while (s.step()) {
    out.push_back({s.column_text(0), s.column_text(1), s.column_text(2), s.column_text(3),
                   s.column_text(4), s.column_text(5), s.column_text(6), s.column_int64(7) != 0});
  }
  return out;
}

// Text as an SQL string literal.
std::string sql_literal(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// The views over every quantity column of the table (declared now or by
// another build before). Names are identifiers (checked); they are quoted
// all the same, so that a keyword is a column too.
void rebuild_views(sqlite3* db, const std::vector<QuantityColumn>& all, const std::string& w) {
  std::string point =
      "CREATE VIEW results_by_point AS\n  SELECT t.q AS q, t.inertial AS inertial, "
      "COALESCE(json_extract(t.params_json, '$.friction'), 0) AS friction, count(*) AS seeds";
  std::string long_view;
  for (const auto& q : all) {
    if (q.column.empty()) continue;
    const std::string c = "\"" + q.column + "\"", e = "\"" + q.column + "_err\"";
    point += ",\n    avg(r." + c + ") AS " + c + ", sqrt(sum(r." + e + " * r." + e +
             ")) / count(r." + c + ") AS " + e;
    long_view += std::string(long_view.empty() ? "" : "\n  UNION ALL") +
                 "\n  SELECT t.id AS task_id, t.q AS q, t.inertial AS inertial, t.seed AS "
                 "seed, " +
                 sql_literal(q.name) + " AS quantity, " + sql_literal(q.unit) + " AS unit, r." + c +
                 " AS mean, r." + e +
                 " AS error FROM results r JOIN tasks t "
                 "ON t.id = r.task_id WHERE r." +
                 c + " IS NOT NULL";
  }
  point +=
      "\n  FROM results r JOIN tasks t ON t.id = r.task_id\n  GROUP BY t.q, friction, "
      "t.inertial;";
  exec(db, "DROP VIEW IF EXISTS results_by_point", w);
  exec(db, "DROP VIEW IF EXISTS results_long", w);
  exec(db, point, w);
  if (!long_view.empty()) exec(db, "CREATE VIEW results_long AS" + long_view + ";", w);
}

}  // namespace

void Store::declare_quantities(const std::vector<QuantityColumn>& declared) {
  const std::string w = what("declare_quantities");
  std::vector<std::string> columns;
  for (const auto& q : declared) {
    if (!sql_identifier(q.name))
      throw StoreError(w + ": quantity name '" + q.name + "' is not allowed: [a-z_][a-z0-9_]*");
    if (q.column.empty()) continue;
    if (!sql_identifier(q.column))
      throw StoreError(w + ": results column '" + q.column + "' of quantity " + q.name +
                       " is not allowed: [a-z_][a-z0-9_]*");
    for (const auto c : kBookkeepingColumns)
      if (q.column == c || q.column + "_err" == c)
        throw StoreError(w + ": results column '" + q.column + "' of quantity " + q.name +
                         " is not allowed: a bookkeeping column of every run");
    for (const auto c : kTextColumns)
      if (q.column == c || q.column + "_err" == c)
        throw StoreError(w + ": results column '" + q.column + "' of quantity " + q.name +
                         " is not allowed: a provenance column");
    columns.push_back(q.column);
  }
  auto has_column = [&](const std::string& c) {
    for (const auto& v : value_columns_)
      if (v == c) return true;
    return false;
  };
  auto up_to_date = [&](const std::vector<QuantityColumn>& stored) {
    for (const auto& c : columns)
      if (!has_column(c) || !has_column(c + "_err")) return false;
    for (std::size_t k = 0; k < declared.size(); ++k) {
      bool same = false;
      for (std::size_t j = 0; j < stored.size() && !same; ++j) same = stored[j] == declared[k];
      if (!same) return false;
    }
    return true;
  };
  // Read first: most opens find the vocabulary there and write nothing.
  if (up_to_date(read_quantities(db_.get(), w))) return;
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  // Another process may have done it meanwhile: check again under the lock.
  read_value_columns();
  if (up_to_date(read_quantities(db, w))) return;
  for (const auto& c : columns) {
    for (const std::string& name : {c, c + "_err"})
      if (!has_column(name)) exec(db, "ALTER TABLE results ADD COLUMN \"" + name + "\" REAL", w);
  }
  {
    for (std::size_t k = 0; k < declared.size(); ++k) {
      Statement ins(db,
                    "INSERT OR REPLACE INTO quantities (name, position, result_column, unit, "
                    "symbol, meaning, applies, fit, target) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    w);
      const auto& q = declared[k];
      if (q.applies != "all" && q.applies != "rods" && q.applies != "friction")
        throw StoreError(w + ": applies = '" + q.applies + "' of quantity " + q.name +
                         " is not allowed: all, rods or friction");
      if (q.fit != "none" && q.fit != "alpha" && q.fit != "alpha_z")
        throw StoreError(w + ": fit = '" + q.fit + "' of quantity " + q.name +
                         " is not allowed: none, alpha or alpha_z");
      ins.bind_text(1, q.name).bind_int64(2, static_cast<std::int64_t>(k));
      if (q.column.empty()) {
        ins.bind_null(3);
      } else {
        ins.bind_text(3, q.column);
      }
      ins.bind_text(4, q.unit)
          .bind_text(5, q.symbol)
          .bind_text(6, q.meaning)
          .bind_text(7, q.applies)
          .bind_text(8, q.fit)
          .bind_int64(9, q.target ? 1 : 0);
      ins.run();
    }
  }
  rebuild_views(db, read_quantities(db, w), w);
  tx.commit();
  read_value_columns();
}

std::vector<QuantityColumn> Store::quantities() const {
  return read_quantities(db_.get(), what("quantities"));
}

void Store::migrate() {
  const std::string w = what("migrate the schema");
  Transaction tx(db_.get(), w);
  // The statement is finished before any migration runs: a pending one
  // would lock the tables that version 8 drops (SQLITE_LOCKED).
  const std::int64_t version = [&] {
    Statement v(db_.get(), "PRAGMA user_version", w);
    return v.step() ? v.column_int64(0) : std::int64_t{0};
  }();
  if (version > kSchemaVersion) {
    throw StoreError(w + ": the database has schema version " + std::to_string(version) +
                     ", newer than the supported version " + std::to_string(kSchemaVersion) +
                     "; use a newer rodflow");
  }
  if (version < 1) exec(db_.get(), kSchemaV1, w + " (create version 1)");
  if (version < 2) exec(db_.get(), kSchemaV2, w + " (migrate to version 2)");
  if (version < 3) exec(db_.get(), kSchemaV3, w + " (migrate to version 3)");
  if (version < 4) exec(db_.get(), kSchemaV4, w + " (migrate to version 4)");
  if (version < 5) exec(db_.get(), kSchemaV5, w + " (migrate to version 5)");
  if (version < 6) exec(db_.get(), kSchemaV6, w + " (migrate to version 6)");
  if (version < 7) exec(db_.get(), kSchemaV7, w + " (migrate to version 7)");
  if (version < 8) {
    exec(db_.get(), kSchemaV8, w + " (migrate to version 8)");
    // results_by_point groups by friction now: in a file without a
    // vocabulary yet, schema 2's view with friction; over the file's
    // quantities, rebuilt by version 9 below (rebuild_views writes the
    // column name of version 9).
    if (read_quantities(db_.get(), w).empty())
      exec(db_.get(), kResultsByPointV8, w + " (migrate to version 8)");
  }
  if (version < 9) {
    // RENAME COLUMN also rewrites the views that name the column; they are
    // recreated all the same, so that their text is the current one.
    exec(db_.get(), kSchemaV9, w + " (migrate to version 9)");
    const auto declared = read_quantities(db_.get(), w);
    if (!declared.empty()) {
      rebuild_views(db_.get(), declared, w);
    } else {
      exec(db_.get(), kResultsByPointV9, w + " (migrate to version 9)");
    }
  }
  if (version != kSchemaVersion) {
    exec(db_.get(), "PRAGMA user_version = " + std::to_string(kSchemaVersion), w);
  }
  tx.commit();
}

}  // namespace rodflow::db
