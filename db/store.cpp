#include "store.hpp"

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

namespace rodflow::db {

namespace {

using detail::exec;
using detail::Statement;
using detail::Transaction;

constexpr int kSchemaVersion = 5;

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

// The results columns that are not quantities: the key, the bookkeeping of
// the run and its provenance.
constexpr std::array<std::string_view, 10> kBookkeepingColumns = {
    "task_id", "finished_at", "strain_averaged", "steps", "samples", "wall_seconds",
    "particle_steps_per_second", "strain_steady", "strain_total", "cpu_seconds"};
constexpr std::span<const std::string_view> kRunValueColumns(kBookkeepingColumns.begin() + 2,
                                                             kBookkeepingColumns.end());
constexpr std::array<std::string_view, 7> kTextColumns = {
    "version", "git_hash", "build_type", "compiler", "host", "extra_json", "stop_reason"};

constexpr std::array<std::string_view, 5> kStateNames = {"queued", "running", "done", "failed",
                                                         "cancelled"};

// The columns read into a Task, in the order read_task expects.
constexpr std::string_view kTaskColumns =
    "id, q, inertial_number, seed, params_json, params_hash, state, attempts, lease_owner, "
    "lease_token, lease_expiry, heartbeat, progress, progress_text, checkpoint_path, "
    "checkpoint_step, last_error, parent_id, submitted_at, slurm_job, slurm_index, task_dir";

// The fence every worker write carries: parameters `id` and `token`.
constexpr std::string_view kFence = " WHERE id = ? AND state = 'running' AND lease_token = ?";

std::string iso8601_utc(double unix_seconds) {
  double whole = std::floor(unix_seconds);
  long ms = std::lround((unix_seconds - whole) * 1000.0);
  if (ms >= 1000) {
    whole += 1.0;
    ms -= 1000;
  }
  const auto t = static_cast<std::time_t>(whole);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(buf + n, sizeof buf - n, ".%03ldZ", ms);
  return buf;
}

// 16 random bytes as 32 hex digits.
std::string random_token() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::random_device rd;
  std::string s;
  s.reserve(32);
  for (int word = 0; word < 4; ++word) {
    const std::uint32_t w = rd();
    for (int b = 0; b < 4; ++b) {
      const auto byte = static_cast<unsigned>((w >> (8 * b)) & 0xffu);
      s += kHex[byte >> 4];
      s += kHex[byte & 0xfu];
    }
  }
  return s;
}

// "host:pid" -> (host, pid); pid 0 if it does not parse.
std::pair<std::string_view, int> split_owner(std::string_view owner) {
  const auto colon = owner.rfind(':');
  if (colon == std::string_view::npos) return {owner, 0};
  int pid = 0;
  const auto digits = owner.substr(colon + 1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  if (ec != std::errc{} || end != digits.data() + digits.size()) pid = 0;
  return {owner.substr(0, colon), pid};
}

// ESRCH only: EPERM means the process exists but belongs to someone else.
bool process_gone(int pid) {
  if (pid <= 0) return false;
  return ::kill(pid, 0) == -1 && errno == ESRCH;
}

double real_or_zero(const Statement& s, int col) {
  return s.is_null(col) ? 0.0 : s.column_double(col);
}

TaskState state_of_text(const std::string& text) {
  const auto s = parse_task_state(text);
  if (!s) throw StoreError("rodflow::db: unknown task state '" + text + "' in the database");
  return *s;
}

Task read_task(const Statement& s) {
  Task t;
  t.id = s.column_int64(0);
  t.q = s.column_double(1);
  t.inertial = s.column_double(2);
  t.seed = static_cast<std::uint64_t>(s.column_int64(3));
  t.params_json = s.column_text(4);
  t.hash = s.column_text(5);
  t.state = state_of_text(s.column_text(6));
  t.attempts = static_cast<int>(s.column_int64(7));
  t.lease_owner = s.column_text(8);
  t.lease_token = s.column_text(9);
  t.lease_expiry = real_or_zero(s, 10);
  t.heartbeat = real_or_zero(s, 11);
  t.progress = real_or_zero(s, 12);
  t.progress_text = s.column_text(13);
  t.checkpoint_path = s.column_text(14);
  t.checkpoint_step = s.column_int64(15);
  t.last_error = s.column_text(16);
  if (!s.is_null(17)) t.parent_id = s.column_int64(17);
  t.submitted_at = s.column_text(18);
  t.slurm_job = s.column_text(19);
  t.slurm_index = s.is_null(20) ? -1 : s.column_int64(20);
  t.task_dir = s.column_text(21);
  return t;
}

// A filter as SQL conditions (each " AND ...") and the values they bind, in
// order. `table` prefixes the column names ("t." or "").
using Value = std::variant<std::int64_t, double, std::string>;
struct Where {
  std::string sql;
  std::vector<Value> values;
};

Where where_of(const Filter& f, std::string_view table) {
  Where w;
  const std::string t(table);
  auto near = [&](const std::string& col, double v) {
    // Relative tolerance 1e-9; exact zero matches only zero.
    w.sql += " AND ABS(" + col + " - ?) <= 1e-9 * MAX(ABS(" + col + "), ABS(?))";
    w.values.emplace_back(v);
    w.values.emplace_back(v);
  };
  if (f.q) near(t + "q", *f.q);
  if (f.inertial) near(t + "inertial_number", *f.inertial);
  if (!f.ids.empty()) {
    w.sql += " AND " + t + "id IN (";
    for (std::size_t i = 0; i < f.ids.size(); ++i) {
      w.sql += i == 0 ? "?" : ", ?";
      w.values.emplace_back(f.ids[i]);
    }
    w.sql += ")";
  }
  if (f.state) {
    w.sql += " AND " + t + "state = ?";
    w.values.emplace_back(std::string(state_name(*f.state)));
  }
  return w;
}

// Binds w's values from parameter `first` on; returns the next index.
int bind_where(Statement& s, int first, const Where& w) {
  int i = first;
  for (const auto& v : w.values) {
    if (const auto* n = std::get_if<std::int64_t>(&v)) {
      s.bind_int64(i, *n);
    } else if (const auto* x = std::get_if<double>(&v)) {
      s.bind_double(i, *x);
    } else {
      s.bind_text(i, std::get<std::string>(v));
    }
    ++i;
  }
  return i;
}

// Binds a task's columns to "INSERT INTO tasks (q, inertial_number, seed,
// params_json, params_hash, state, attempts, parent_id, submitted_at,
// updated_at) VALUES (?, ?, ?, ?, ?, <state>, 0, ?, ?, ?)".
void bind_task_insert(Statement& ins, const TaskSpec& spec, const std::string& now) {
  ins.bind_double(1, spec.q)
      .bind_double(2, spec.inertial)
      .bind_int64(3, static_cast<std::int64_t>(spec.seed))
      .bind_text(4, spec.params_json)
      .bind_text(5, spec.hash)
      .bind_text(7, now)
      .bind_text(8, now);
  if (spec.parent_id) {
    ins.bind_int64(6, *spec.parent_id);
  } else {
    ins.bind_null(6);
  }
}

void check_lease_seconds(double lease_seconds, const std::string& what) {
  if (!(lease_seconds > 0.0) || !std::isfinite(lease_seconds)) {
    throw StoreError(what + ": lease_seconds = " + std::to_string(lease_seconds) +
                     " s; it must be finite and > 0 s");
  }
}

}  // namespace

std::chrono::milliseconds detail_busy_timeout() noexcept { return detail::kBusyTimeout; }

std::string_view state_name(TaskState s) noexcept {
  return kStateNames[static_cast<std::size_t>(s)];
}

std::optional<TaskState> parse_task_state(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kStateNames.size(); ++i) {
    if (kStateNames[i] == name) return static_cast<TaskState>(i);
  }
  return std::nullopt;
}

std::span<const std::string_view> result_text_columns() noexcept { return kTextColumns; }
std::span<const std::string_view> run_value_columns() noexcept { return kRunValueColumns; }

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

void Store::CloseConnection::operator()(sqlite3* db) const noexcept { sqlite3_close_v2(db); }

Store::Store(const std::string& path, Clock clock) : path_(path), clock_(std::move(clock)) {
  if (!clock_) clock_ = unix_now;
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  db_.reset(raw);  // a handle is returned (and must be closed) even when opening fails
  if (rc != SQLITE_OK) detail::throw_sqlite(raw, rc, what("open"), "");
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, static_cast<int>(detail::kBusyTimeout.count()));

  exec(raw, "PRAGMA foreign_keys = ON", what("enable foreign keys"));
  exec(raw, "PRAGMA journal_mode = WAL", what("switch to WAL mode"));
  {
    Statement s(raw, "PRAGMA journal_mode", what("read the journal mode"));
    const std::string mode = s.step() ? s.column_text(0) : std::string();
    // An in-memory database (tests) cannot be WAL; a file must be, or
    // concurrent workers would block each other's reads.
    if (mode != "wal" && mode != "memory") {
      throw StoreError(what("open") + ": could not switch to WAL mode (journal_mode is '" + mode +
                       "'); is the file on a file system without shared memory?");
    }
  }
  // NORMAL is durable across process crashes in WAL mode; a power loss may
  // lose the last commits but never corrupts the file.
  exec(raw, "PRAGMA synchronous = NORMAL", what("set synchronous"));
  migrate();
  read_value_columns();
}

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
      "CREATE VIEW results_by_point AS\n  SELECT t.q AS q, t.inertial_number AS inertial, "
      "count(*) AS seeds";
  std::string long_view;
  for (const auto& q : all) {
    if (q.column.empty()) continue;
    const std::string c = "\"" + q.column + "\"", e = "\"" + q.column + "_err\"";
    point += ",\n    avg(r." + c + ") AS " + c + ", sqrt(sum(r." + e + " * r." + e +
             ")) / count(r." + c + ") AS " + e;
    long_view += std::string(long_view.empty() ? "" : "\n  UNION ALL") +
                 "\n  SELECT t.id AS task_id, t.q AS q, t.inertial_number AS inertial, t.seed AS "
                 "seed, " + sql_literal(q.name) + " AS quantity, " + sql_literal(q.unit) +
                 " AS unit, r." + c + " AS mean, r." + e + " AS error FROM results r JOIN tasks t "
                 "ON t.id = r.task_id WHERE r." + c + " IS NOT NULL";
  }
  point += "\n  FROM results r JOIN tasks t ON t.id = r.task_id\n  GROUP BY t.q, t.inertial_number;";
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
      if (!has_column(name))
        exec(db, "ALTER TABLE results ADD COLUMN \"" + name + "\" REAL", w);
  }
  {
    for (std::size_t k = 0; k < declared.size(); ++k) {
      Statement ins(db,
                    "INSERT OR REPLACE INTO quantities (name, position, result_column, unit, "
                    "symbol, meaning, applies, fit, target) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    w);
      const auto& q = declared[k];
      if (q.applies != "all" && q.applies != "rods")
        throw StoreError(w + ": applies = '" + q.applies + "' of quantity " + q.name +
                         " is not allowed: all or rods");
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

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

std::string Store::what(std::string_view op) const {
  return "Store::" + std::string(op) + " on '" + path_ + "'";
}

void Store::migrate() {
  const std::string w = what("migrate the schema");
  Transaction tx(db_.get(), w);
  Statement v(db_.get(), "PRAGMA user_version", w);
  const std::int64_t version = v.step() ? v.column_int64(0) : 0;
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
  if (version != kSchemaVersion) {
    exec(db_.get(), "PRAGMA user_version = " + std::to_string(kSchemaVersion), w);
  }
  tx.commit();
}

std::pair<std::int64_t, bool> Store::submit(const TaskSpec& spec) {
  const std::string w = what("submit");
  if (spec.hash.empty()) throw StoreError(w + ": the parameter hash is empty");
  sqlite3* db = db_.get();
  const std::string now = iso8601_utc(clock_());
  Transaction tx(db, w);
  if (spec.parent_id) {
    Statement p(db, "SELECT 1 FROM tasks WHERE id = ?", w);
    p.bind_int64(1, *spec.parent_id);
    if (!p.step()) {
      throw StoreError(w + ": parent task " + std::to_string(*spec.parent_id) + " does not exist");
    }
  }
  Statement ins(db,
                "INSERT INTO tasks (q, inertial_number, seed, params_json, params_hash, state, "
                "attempts, parent_id, submitted_at, updated_at) "
                "VALUES (?, ?, ?, ?, ?, 'queued', 0, ?, ?, ?) "
                "ON CONFLICT (params_hash) DO NOTHING",
                w);
  bind_task_insert(ins, spec, now);
  ins.run();
  std::pair<std::int64_t, bool> out;
  if (sqlite3_changes(db) == 1) {
    out = {sqlite3_last_insert_rowid(db), true};
  } else {
    Statement s(db, "SELECT id FROM tasks WHERE params_hash = ?", w);
    s.bind_text(1, spec.hash);
    if (!s.step()) throw StoreError(w + ": insert ignored but no task has hash " + spec.hash);
    out = {s.column_int64(0), false};
  }
  tx.commit();
  return out;
}

void Store::fail_orphans(double now) {
  // One generation per pass: a failed child fails its own children next.
  const std::string w = what("fail the children of failed tasks");
  for (;;) {
    Statement s(db_.get(),
                "UPDATE tasks SET state = 'failed', "
                "last_error = 'parent task ' || parent_id || ' failed', updated_at = ? "
                "WHERE state = 'queued' AND parent_id IN "
                "(SELECT id FROM tasks WHERE state IN ('failed', 'cancelled'))",
                w);
    s.bind_text(1, iso8601_utc(now));
    s.run();
    if (sqlite3_changes(db_.get()) == 0) break;
  }
}

void Store::close_attempt(std::int64_t task_id, std::int64_t attempt_id, std::string_view outcome,
                          double now, std::string_view op) {
  Statement s(db_.get(),
              "UPDATE attempts SET outcome = ?, ended_at = ? "
              "WHERE id = ? AND task_id = ? AND outcome = 'running'",
              what(op));
  s.bind_text(1, outcome)
      .bind_text(2, iso8601_utc(now))
      .bind_int64(3, attempt_id)
      .bind_int64(4, task_id);
  s.run();
  if (sqlite3_changes(db_.get()) != 1) {
    throw StoreError(what(op) + ": attempt " + std::to_string(attempt_id) +
                     " is not the open attempt of task " + std::to_string(task_id));
  }
}

std::optional<Claim> Store::claim(const std::string& host, int pid, double lease_seconds,
                                  int max_attempts, std::vector<std::int64_t>* crash_failed) {
  const std::string w = what("claim");
  if (host.empty()) throw StoreError(w + ": the host name is empty");
  check_lease_seconds(lease_seconds, w);
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string now_text = iso8601_utc(now);
  fail_orphans(now);

  struct Candidate {
    std::int64_t id;
    bool queued;
    std::string owner;
    bool lease_null;
    double lease_expiry;
    int attempts;
  };
  std::vector<Candidate> candidates;
  {
    Statement s(db,
                "SELECT t.id, t.state, t.lease_owner, t.lease_expiry, t.attempts FROM tasks t "
                "LEFT JOIN tasks p ON p.id = t.parent_id "
                "WHERE t.state IN ('queued', 'running') "
                "AND NOT (t.state = 'running' AND t.slurm_job IS NOT NULL) "
                "AND (t.parent_id IS NULL OR p.state = 'done') ORDER BY t.id",
                w);
    while (s.step()) {
      candidates.push_back({s.column_int64(0), s.column_text(1) == "queued", s.column_text(2),
                            s.is_null(3), s.is_null(3) ? 0.0 : s.column_double(3),
                            static_cast<int>(s.column_int64(4))});
    }
  }
  std::optional<std::int64_t> chosen;
  for (const auto& c : candidates) {
    if (c.queued) {
      chosen = c.id;
      break;
    }
    // Running: reclaimable if its lease expired, or if its owner is a
    // process of this host that no longer exists.
    const auto [owner_host, owner_pid] = split_owner(c.owner);
    const bool lost = c.lease_null || c.lease_expiry < now ||
                      (owner_host == host && process_gone(owner_pid));
    if (!lost) continue;
    if (max_attempts > 0 && c.attempts >= max_attempts) {
      // Its worker died on every attempt (killed, crashed, out of memory):
      // a crash loop, not a task to try again.
      Statement a(db,
                  "UPDATE attempts SET outcome = 'lost', ended_at = ? "
                  "WHERE task_id = ? AND outcome = 'running'",
                  w);
      a.bind_text(1, now_text).bind_int64(2, c.id);
      a.run();
      Statement f(db,
                  "UPDATE tasks SET state = 'failed', lease_owner = NULL, lease_token = NULL, "
                  "lease_expiry = NULL, last_error = ?, updated_at = ? WHERE id = ?",
                  w);
      f.bind_text(1, "worker died " + std::to_string(c.attempts) + " time(s) running it (killed, "
                         "crashed or out of memory; --max-attempts " +
                         std::to_string(max_attempts) + "); last attempt by " + c.owner)
          .bind_text(2, now_text)
          .bind_int64(3, c.id);
      f.run();
      if (crash_failed != nullptr) crash_failed->push_back(c.id);
      continue;
    }
    chosen = c.id;
    break;
  }
  if (!chosen) {
    tx.commit();  // keeps the orphans and crash loops failed above
    return std::nullopt;
  }

  const std::int64_t id = *chosen;
  const std::string owner = host + ":" + std::to_string(pid);
  const std::string token = random_token();
  const std::string& stamp = now_text;
  {
    // The attempt of a previous holder, if any, ends here.
    Statement s(db,
                "UPDATE attempts SET outcome = 'lost', ended_at = ? "
                "WHERE task_id = ? AND outcome = 'running'",
                w);
    s.bind_text(1, stamp).bind_int64(2, id);
    s.run();
  }
  {
    Statement s(db,
                "UPDATE tasks SET state = 'running', attempts = attempts + 1, lease_owner = ?, "
                "lease_token = ?, lease_expiry = ?, heartbeat = ?, updated_at = ? WHERE id = ?",
                w);
    s.bind_text(1, owner)
        .bind_text(2, token)
        .bind_double(3, now + lease_seconds)
        .bind_double(4, now)
        .bind_text(5, stamp)
        .bind_int64(6, id);
    s.run();
  }
  {
    Statement s(db,
                "INSERT INTO attempts (task_id, host, pid, owner, started_at, resumed_from_step, "
                "outcome) SELECT id, ?, ?, ?, ?, checkpoint_step, 'running' FROM tasks "
                "WHERE id = ?",
                w);
    s.bind_text(1, host).bind_int64(2, pid).bind_text(3, owner);
    s.bind_text(4, stamp).bind_int64(5, id);
    s.run();
  }
  Claim c;
  c.attempt_id = sqlite3_last_insert_rowid(db);
  c.token = token;
  auto t = task(id);
  if (!t) throw StoreError(w + ": task " + std::to_string(id) + " vanished during its claim");
  c.task = std::move(*t);
  tx.commit();
  return c;
}

bool Store::heartbeat(std::int64_t id, const std::string& token, double progress,
                      const std::string& progress_text, double lease_seconds) {
  const std::string w = what("heartbeat");
  check_lease_seconds(lease_seconds, w);
  const double now = clock_();
  Statement s(db_.get(),
              "UPDATE tasks SET progress = ?, progress_text = ?, heartbeat = ?, lease_expiry = ?, "
              "updated_at = ?" +
                  std::string(kFence),
              w);
  s.bind_double(1, progress)
      .bind_text(2, progress_text)
      .bind_double(3, now)
      .bind_double(4, now + lease_seconds)
      .bind_text(5, iso8601_utc(now))
      .bind_int64(6, id)
      .bind_text(7, token);
  s.run();
  return sqlite3_changes(db_.get()) == 1;
}

bool Store::record_checkpoint(std::int64_t id, const std::string& token, const std::string& path,
                              std::int64_t step) {
  const std::string w = what("record_checkpoint");
  Statement s(db_.get(),
              "UPDATE tasks SET checkpoint_path = ?, checkpoint_step = ?, updated_at = ?" +
                  std::string(kFence),
              w);
  s.bind_text(1, path)
      .bind_int64(2, step)
      .bind_text(3, iso8601_utc(clock_()))
      .bind_int64(4, id)
      .bind_text(5, token);
  s.run();
  return sqlite3_changes(db_.get()) == 1;
}

namespace {
// Inserts (or replaces) the results row of task `id`; column names come from
// our own lists, never from the caller's strings.
void insert_result(sqlite3* db, std::int64_t id, const std::string& finished_at,
                   const ResultRow& r, const std::vector<std::string>& value_columns,
                   const std::string& w) {
  std::vector<std::string_view> columns;
  const std::vector<std::string_view> numeric(value_columns.begin(), value_columns.end());
  auto add_column = [&](std::span<const std::string_view> allowed, const std::string& name,
                        std::string_view kind) {
    for (const auto c : allowed) {
      if (c != name) continue;
      for (const auto seen : columns) {
        if (seen == c) throw StoreError(w + ": result column '" + name + "' given twice");
      }
      columns.push_back(c);
      return;
    }
    std::string list;
    for (const auto c : allowed) list += (list.empty() ? "" : ", ") + std::string(c);
    throw StoreError(w + ": unknown " + std::string(kind) + " result column '" + name +
                     "'; allowed: " + list);
  };
  for (const auto& [name, value] : r.values) add_column(numeric, name, "numeric");
  for (const auto& [name, value] : r.text) add_column(kTextColumns, name, "text");

  std::string sql = "INSERT OR REPLACE INTO results (task_id, finished_at";
  for (const auto c : columns) sql += ", " + std::string(c);
  sql += ") VALUES (?, ?";
  for (std::size_t i = 0; i < columns.size(); ++i) sql += ", ?";
  sql += ")";
  Statement ins(db, sql, w);
  ins.bind_int64(1, id).bind_text(2, finished_at);
  int i = 3;
  for (const auto& [name, value] : r.values) ins.bind_double(i++, value);  // NaN is stored as NULL
  for (const auto& [name, value] : r.text) ins.bind_text(i++, value);
  ins.run();
}
}  // namespace

bool Store::complete(std::int64_t id, const std::string& token, std::int64_t attempt_id,
                     const ResultRow& r) {
  const std::string w = what("complete");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(db,
                "UPDATE tasks SET state = 'done', lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, stamp).bind_int64(2, id).bind_text(3, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;  // rolled back by tx
  }
  close_attempt(id, attempt_id, "done", now, "complete");
  insert_result(db, id, stamp, r, value_columns_, w);
  tx.commit();
  return true;
}

std::pair<std::int64_t, ImportOutcome> Store::import_done(const TaskSpec& spec,
                                                          const ResultRow& r,
                                                          const std::string& finished_at) {
  const std::string w = what("import_done");
  if (spec.hash.empty()) throw StoreError(w + ": the parameter hash is empty");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const std::string now = iso8601_utc(clock_());
  std::int64_t id = 0;
  ImportOutcome outcome = ImportOutcome::Inserted;
  {
    Statement s(db, "SELECT id, state FROM tasks WHERE params_hash = ?", w);
    s.bind_text(1, spec.hash);
    if (s.step()) {
      id = s.column_int64(0);
      const std::string state = s.column_text(1);
      if (state == "done") return {id, ImportOutcome::AlreadyDone};
      if (state == "running") return {id, ImportOutcome::Running};
      outcome = ImportOutcome::Completed;
    }
  }
  if (outcome == ImportOutcome::Inserted) {
    Statement ins(db,
                  "INSERT INTO tasks (q, inertial_number, seed, params_json, params_hash, state, "
                  "attempts, parent_id, submitted_at, updated_at) "
                  "VALUES (?, ?, ?, ?, ?, 'done', 0, ?, ?, ?)",
                  w);
    bind_task_insert(ins, spec, now);
    ins.run();
    id = sqlite3_last_insert_rowid(db);
  } else {
    Statement up(db,
                 "UPDATE tasks SET state = 'done', lease_owner = NULL, lease_token = NULL, "
                 "lease_expiry = NULL, last_error = NULL, updated_at = ? WHERE id = ?",
                 w);
    up.bind_text(1, now).bind_int64(2, id);
    up.run();
  }
  insert_result(db, id, finished_at.empty() ? now : finished_at, r, value_columns_, w);
  tx.commit();
  return {id, outcome};
}

void Store::append_error(std::int64_t id, const std::string& text) {
  const std::string w = what("append_error");
  Transaction tx(db_.get(), w);
  Statement s(db_.get(),
              "UPDATE tasks SET last_error = COALESCE(last_error, '') || ? WHERE id = ? AND "
              "state = 'failed'",
              w);
  s.bind_text(1, text).bind_int64(2, id);
  s.run();
  tx.commit();
}

std::optional<std::int64_t> Store::task_id_of_hash(const std::string& hash) const {
  Statement s(db_.get(), "SELECT id FROM tasks WHERE params_hash = ?", what("task_id_of_hash"));
  s.bind_text(1, hash);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

bool Store::fail(std::int64_t id, const std::string& token, std::int64_t attempt_id,
                 const std::string& error, bool deterministic, int max_attempts) {
  const std::string w = what("fail");
  if (max_attempts < 1) {
    throw StoreError(w + ": max_attempts = " + std::to_string(max_attempts) + "; it must be >= 1");
  }
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  {
    Statement s(db,
                "UPDATE tasks SET state = CASE WHEN ? OR attempts >= ? THEN 'failed' "
                "ELSE 'queued' END, last_error = ?, lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, slurm_job = NULL, slurm_index = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_int64(1, deterministic ? 1 : 0)
        .bind_int64(2, max_attempts)
        .bind_text(3, error)
        .bind_text(4, iso8601_utc(now))
        .bind_int64(5, id)
        .bind_text(6, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  close_attempt(id, attempt_id, "failed", now, "fail");
  fail_orphans(now);
  tx.commit();
  return true;
}

bool Store::release(std::int64_t id, const std::string& token, std::int64_t attempt_id) {
  const std::string w = what("release");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  {
    Statement s(db,
                "UPDATE tasks SET state = 'queued', attempts = MAX(attempts - 1, 0), "
                "lease_owner = NULL, lease_token = NULL, lease_expiry = NULL, slurm_job = NULL, "
                "slurm_index = NULL, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, iso8601_utc(now)).bind_int64(2, id).bind_text(3, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  close_attempt(id, attempt_id, "released", now, "release");
  tx.commit();
  return true;
}

int Store::cancel(const Filter& f) {
  const std::string w = what("cancel");
  const Where where = where_of(f, "");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(db,
                "UPDATE attempts SET outcome = 'cancelled', ended_at = ? "
                "WHERE outcome = 'running' AND task_id IN "
                "(SELECT id FROM tasks WHERE state = 'running'" +
                    where.sql + ")",
                w);
    s.bind_text(1, stamp);
    bind_where(s, 2, where);
    s.run();
  }
  int n = 0;
  {
    Statement s(db,
                "UPDATE tasks SET state = 'cancelled', lease_owner = NULL, lease_token = NULL, "
                "lease_expiry = NULL, updated_at = ? WHERE state IN ('queued', 'running')" +
                    where.sql,
                w);
    s.bind_text(1, stamp);
    bind_where(s, 2, where);
    s.run();
    n = sqlite3_changes(db);
  }
  fail_orphans(now);
  tx.commit();
  return n;
}

int Store::retry(const Filter& f) {
  const std::string w = what("retry");
  const Where where = where_of(f, "");
  Statement s(db_.get(),
              "UPDATE tasks SET state = 'queued', attempts = 0, slurm_job = NULL, "
              "slurm_index = NULL, updated_at = ? WHERE state IN ('failed', 'cancelled')" +
                  where.sql,
              w);
  s.bind_text(1, iso8601_utc(clock_()));
  bind_where(s, 2, where);
  s.run();
  return sqlite3_changes(db_.get());
}

std::optional<Claim> Store::hand_over(std::int64_t id, const std::string& owner,
                                      const std::string& task_dir) {
  const std::string w = what("hand_over");
  if (owner.empty()) throw StoreError(w + ": the owner is empty");
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const double now = clock_();
  const std::string token = random_token();
  const std::string stamp = iso8601_utc(now);
  {
    Statement s(db,
                "UPDATE tasks SET state = 'running', attempts = attempts + 1, lease_owner = ?, "
                "lease_token = ?, lease_expiry = NULL, heartbeat = ?, slurm_job = '', "
                "slurm_index = NULL, task_dir = ?, updated_at = ? WHERE id = ? AND state = 'queued'",
                w);
    s.bind_text(1, owner).bind_text(2, token).bind_double(3, now).bind_text(4, task_dir);
    s.bind_text(5, stamp).bind_int64(6, id);
    s.run();
    if (sqlite3_changes(db) != 1) return std::nullopt;
  }
  {
    Statement s(db,
                "INSERT INTO attempts (task_id, host, pid, owner, started_at, resumed_from_step, "
                "outcome) SELECT id, 'slurm', 0, ?, ?, checkpoint_step, 'running' FROM tasks "
                "WHERE id = ?",
                w);
    s.bind_text(1, owner).bind_text(2, stamp).bind_int64(3, id);
    s.run();
  }
  Claim c;
  c.attempt_id = sqlite3_last_insert_rowid(db);
  c.token = token;
  auto t = task(id);
  if (!t) throw StoreError(w + ": task " + std::to_string(id) + " vanished during its hand-over");
  c.task = std::move(*t);
  tx.commit();
  return c;
}

bool Store::record_element(std::int64_t id, const std::string& token, const std::string& job,
                           std::int64_t index) {
  const std::string w = what("record_element");
  if (job.empty()) throw StoreError(w + ": the job id is empty");
  const double now = clock_();
  sqlite3* db = db_.get();
  Transaction tx(db, w);
  const std::string owner = "slurm:" + job + "_" + std::to_string(index);
  {
    Statement s(db,
                "UPDATE tasks SET slurm_job = ?, slurm_index = ?, lease_owner = ?, updated_at = ?" +
                    std::string(kFence),
                w);
    s.bind_text(1, job).bind_int64(2, index).bind_text(3, owner).bind_text(4, iso8601_utc(now));
    s.bind_int64(5, id).bind_text(6, token);
    s.run();
    if (sqlite3_changes(db) != 1) return false;
  }
  Statement a(db, "UPDATE attempts SET owner = ? WHERE task_id = ? AND outcome = 'running'", w);
  a.bind_text(1, owner).bind_int64(2, id);
  a.run();
  tx.commit();
  return true;
}

std::optional<std::int64_t> Store::open_attempt(std::int64_t task_id) const {
  Statement s(db_.get(),
              "SELECT id FROM attempts WHERE task_id = ? AND outcome = 'running' ORDER BY id DESC",
              what("open_attempt"));
  s.bind_int64(1, task_id);
  if (!s.step()) return std::nullopt;
  return s.column_int64(0);
}

std::vector<Task> Store::tasks(const Filter& f) const {
  const Where where = where_of(f, "");
  Statement s(db_.get(),
              "SELECT " + std::string(kTaskColumns) + " FROM tasks WHERE 1 = 1" + where.sql +
                  " ORDER BY id",
              what("tasks"));
  bind_where(s, 1, where);
  std::vector<Task> out;
  while (s.step()) out.push_back(read_task(s));
  return out;
}

std::optional<Task> Store::task(std::int64_t id) const {
  Statement s(db_.get(), "SELECT " + std::string(kTaskColumns) + " FROM tasks WHERE id = ?",
              what("task"));
  s.bind_int64(1, id);
  if (!s.step()) return std::nullopt;
  return read_task(s);
}

std::map<std::string, int> Store::counts() const {
  std::map<std::string, int> out;
  for (const auto name : kStateNames) out[std::string(name)] = 0;
  Statement s(db_.get(), "SELECT state, COUNT(*) FROM tasks GROUP BY state", what("counts"));
  while (s.step()) out[s.column_text(0)] = static_cast<int>(s.column_int64(1));
  return out;
}

std::vector<Store::ResultRecord> Store::results(const Filter& f) const {
  const Where where = where_of(f, "t.");
  std::string sql = "SELECT r.task_id, t.q, t.inertial_number, t.seed";
  for (const auto& c : value_columns_) sql += ", r." + c;
  for (const auto c : kTextColumns) sql += ", r." + std::string(c);
  sql += ", r.finished_at FROM results r JOIN tasks t ON t.id = r.task_id WHERE t.state = 'done'" +
         where.sql + " ORDER BY r.task_id";
  Statement s(db_.get(), sql, what("results"));
  bind_where(s, 1, where);
  std::vector<ResultRecord> out;
  while (s.step()) {
    ResultRecord r;
    r.task_id = s.column_int64(0);
    r.q = s.column_double(1);
    r.inertial = s.column_double(2);
    r.seed = static_cast<std::uint64_t>(s.column_int64(3));
    int col = 4;
    r.values.reserve(value_columns_.size());
    for (const auto& c : value_columns_) r.values.emplace_back(c, s.column_double(col++));
    r.text.reserve(kTextColumns.size() + 1);
    for (const auto c : kTextColumns) r.text.emplace_back(std::string(c), s.column_text(col++));
    r.text.emplace_back("finished_at", s.column_text(col++));
    out.push_back(std::move(r));
  }
  return out;
}

void Store::replace_curves(const std::vector<CurveRow>& rows) {
  const std::string w = what("replace_curves");
  Transaction tx(db_.get(), w);
  exec(db_.get(), "DELETE FROM curves", w);
  for (const auto& r : rows) {
    if (r.fit != "fixed" && r.fit != "free") {
      throw StoreError(w + ": fit '" + r.fit + "' is not allowed: fixed or free");
    }
    Statement s(db_.get(),
                "INSERT INTO curves (q, quantity, fit, value, error, coefficient, "
                "coefficient_error, alpha, alpha_error, i_min, i_max, points, reduced_chi2) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                w);
    s.bind_double(1, r.q).bind_text(2, r.quantity).bind_text(3, r.fit);
    s.bind_double(4, r.value).bind_double(5, r.error).bind_double(6, r.coefficient);
    s.bind_double(7, r.coefficient_error).bind_double(8, r.alpha).bind_double(9, r.alpha_error);
    s.bind_double(10, r.i_min).bind_double(11, r.i_max).bind_int64(12, r.points);
    s.bind_double(13, r.reduced_chi2);
    s.run();
  }
  tx.commit();
}

std::vector<CurveRow> Store::curves() const {
  Statement s(db_.get(),
              "SELECT q, quantity, fit, value, error, coefficient, coefficient_error, alpha, "
              "alpha_error, i_min, i_max, points, reduced_chi2 FROM curves "
              "ORDER BY quantity, fit, q",
              what("curves"));
  std::vector<CurveRow> out;
  while (s.step()) {
    CurveRow r;
    r.q = s.column_double(0);
    r.quantity = s.column_text(1);
    r.fit = s.column_text(2);
    r.value = s.column_double(3);
    r.error = s.column_double(4);
    r.coefficient = s.column_double(5);
    r.coefficient_error = s.column_double(6);
    r.alpha = s.column_double(7);
    r.alpha_error = s.column_double(8);
    r.i_min = s.column_double(9);
    r.i_max = s.column_double(10);
    r.points = static_cast<int>(s.column_int64(11));
    r.reduced_chi2 = s.column_double(12);
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<Store::Attempt> Store::attempts(std::int64_t task_id) const {
  Statement s(db_.get(),
              "SELECT id, task_id, host, pid, owner, started_at, ended_at, resumed_from_step, "
              "outcome FROM attempts WHERE task_id = ? ORDER BY id",
              what("attempts"));
  s.bind_int64(1, task_id);
  std::vector<Attempt> out;
  while (s.step()) {
    Attempt a;
    a.id = s.column_int64(0);
    a.task_id = s.column_int64(1);
    a.host = s.column_text(2);
    a.pid = static_cast<int>(s.column_int64(3));
    a.owner = s.column_text(4);
    a.started_at = s.column_text(5);
    a.ended_at = s.column_text(6);
    a.resumed_from_step = s.column_int64(7);
    a.outcome = s.column_text(8);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace rodflow::db
