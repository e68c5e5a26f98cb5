// The SQLite task store and queue: real database files in a fresh temporary
// directory per test. Expectations follow from the queue semantics (db/store.hpp).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "snapshot.hpp"
#include "store.hpp"

namespace rodflow::db {
namespace {

namespace fs = std::filesystem;

constexpr double kLease = 60.0;  // s
constexpr double kT0 = 1.7e9;    // s, an arbitrary unix time for the injected clock

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rodflow_store_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    path_ = (dir_ / "queue.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A store whose clock reads now_ (seconds), settable by the test.
  Store open() {
    return Store(path_, [this] { return now_; });
  }

  static TaskSpec spec(double q, double inertial, std::uint64_t seed,
                       std::optional<std::int64_t> parent = std::nullopt) {
    TaskSpec s;
    s.q = q;
    s.inertial = inertial;
    s.seed = seed;
    s.params_json = "{\"q\":" + std::to_string(q) + "}";
    s.hash = "h-" + std::to_string(q) + "-" + std::to_string(inertial) + "-" + std::to_string(seed);
    s.parent_id = parent;
    return s;
  }

  static Filter by_id(std::int64_t id) {
    Filter f;
    f.ids = {id};
    return f;
  }

  fs::path dir_;
  std::string path_;
  double now_ = kT0;
};

// The pid of this test process: a lease owner on the same host that is alive
// (a made-up pid would be taken for a dead worker and reclaimed).
int self() { return static_cast<int>(::getpid()); }

// A pid that certainly belonged to a process of this host and is gone now:
// a child that exited and was reaped.
int dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return static_cast<int>(child);
}

double value_of(const Store::ResultRecord& r, std::string_view name) {
  for (const auto& [n, v] : r.values) {
    if (n == name) return v;
  }
  ADD_FAILURE() << "no result column " << name;
  return std::nan("");
}

// The rows of `sql` on the file at `path`, columns joined by '|' (NULL as
// "NULL"); a statement that does not prepare fails the test.
std::vector<std::string> rows_of(const std::string& path, const std::string& sql) {
  sqlite3* raw = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(raw, sql.c_str(), -1, &st, nullptr), SQLITE_OK)
      << sqlite3_errmsg(raw) << " in " << sql;
  std::vector<std::string> out;
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
    std::string line;
    for (int k = 0; k < sqlite3_column_count(st); ++k) {
      const auto* t = sqlite3_column_text(st, k);
      if (k) line += '|';
      line += t ? reinterpret_cast<const char*>(t) : "NULL";
    }
    out.push_back(line);
  }
  sqlite3_finalize(st);
  sqlite3_close(raw);
  return out;
}

TEST(TaskStateNames, RoundTrip) {
  for (auto s : {TaskState::Queued, TaskState::Running, TaskState::Done, TaskState::Failed,
                 TaskState::Cancelled}) {
    EXPECT_EQ(parse_task_state(state_name(s)), s);
  }
  EXPECT_EQ(state_name(TaskState::Cancelled), "cancelled");
  EXPECT_FALSE(parse_task_state("paused").has_value());
}

TEST_F(StoreTest, OpensInWalModeAndRecordsTheSchemaVersion) {
  { Store s = open(); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  auto scalar = [&](const char* sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(raw, sql, -1, &st, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_step(st), SQLITE_ROW);
    std::string v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(scalar("PRAGMA journal_mode"), "wal");  // persistent in the file
  EXPECT_EQ(scalar("PRAGMA user_version"), "9");
  // A schema newer than the code is refused rather than misread.
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  EXPECT_THROW(open(), StoreError);
}

// A version-2 database (before the stop-reason columns) is migrated on
// open, keeping its results.
// The tables and views of schema 2 that schema 8 rebuilt (curves with
// friction in its key), to make an older file of a current one.
constexpr const char* kCurvesV2 =
    "CREATE TABLE curves (q REAL NOT NULL, quantity TEXT NOT NULL, fit TEXT NOT NULL CHECK (fit "
    "IN ('fixed', 'free')), value REAL, error REAL, coefficient REAL, coefficient_error REAL, "
    "alpha REAL, alpha_error REAL, i_min REAL, i_max REAL, points INTEGER, reduced_chi2 REAL, "
    "PRIMARY KEY (q, quantity, fit))";
constexpr const char* kCurvesFixedV2 =
    "CREATE VIEW curves_fixed AS SELECT q, quantity, value, error, coefficient, alpha, points, "
    "reduced_chi2 FROM curves WHERE fit = 'fixed'";
// The tasks column of the inertial number in schemas 1-8 (RENAME COLUMN
// rewrites the views that name it).
constexpr const char* kInertialBeforeV9 =
    "ALTER TABLE tasks RENAME COLUMN inertial TO inertial_number";
constexpr const char* kResultsFullV2 =
    "CREATE VIEW results_full AS SELECT t.id AS task_id, t.q AS q, t.inertial_number AS "
    "inertial, t.seed AS seed, r.* FROM results r JOIN tasks t ON t.id = r.task_id";

TEST_F(StoreTest, MigratesAVersion2DatabaseKeepingItsResults) {
  {
    Store s = open();
    const auto id = s.submit(spec(2.0, 1e-2, 7)).first;
    const auto c = *s.claim("h", self(), kLease);
    ResultRow r;
    r.values = {{"mu", 0.25}};
    ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, r));
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  for (const char* sql :
       {kInertialBeforeV9, "ALTER TABLE results DROP COLUMN strain_steady",
        "ALTER TABLE results DROP COLUMN strain_total",
        "ALTER TABLE results DROP COLUMN stop_reason",
        "ALTER TABLE results DROP COLUMN cpu_seconds", "ALTER TABLE tasks DROP COLUMN slurm_job",
        "ALTER TABLE tasks DROP COLUMN slurm_index", "ALTER TABLE tasks DROP COLUMN task_dir",
        "DROP TABLE quantities", "ALTER TABLE results DROP COLUMN errors_not_converged",
        "DROP TABLE settings", "DROP VIEW curves_fixed", "DROP TABLE curves", kCurvesV2,
        kCurvesFixedV2, "DROP VIEW results_full", kResultsFullV2, "PRAGMA user_version = 2"})
    ASSERT_EQ(sqlite3_exec(raw, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(raw);
  ASSERT_EQ(rows_of(path_, "SELECT inertial_number FROM tasks"), std::vector<std::string>{"0.01"});
  Store s = open();
  const auto res = s.results({});
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].value("mu"), 0.25);
  EXPECT_EQ(res[0].inertial, 1e-2);
  EXPECT_TRUE(std::isnan(res[0].value("strain_steady")));
  // Schema 9's column name; the views (schema 2's results_by_point, as the
  // file has no vocabulary) give the same columns as before.
  EXPECT_EQ(rows_of(path_, "SELECT inertial FROM tasks"), std::vector<std::string>{"0.01"});
  EXPECT_EQ(rows_of(path_, "SELECT q, inertial, friction, seed, mu FROM results_full"),
            std::vector<std::string>{"2.0|0.01|0|7|0.25"});
  EXPECT_EQ(rows_of(path_, "SELECT q, inertial, friction, seeds, mu, s_err FROM results_by_point"),
            std::vector<std::string>{"2.0|0.01|0|1|0.25|NULL"});
}

// A version-8 database (the inertial number in tasks.inertial_number, a
// declared vocabulary) is migrated on open: the column is `inertial`, every
// row reads back by it, and the views give the columns they gave before.
TEST_F(StoreTest, MigratesAVersion8DatabaseRenamingTheInertialColumn) {
  const std::vector<QuantityColumn> vocabulary = {
      {"mu", "mu", "1", "\\mu", "friction", "all", "alpha", true}};
  {
    Store s = open();
    s.declare_quantities(vocabulary);
    const auto id = s.submit(spec(2.0, 1e-2, 7)).first;
    s.submit(spec(2.0, 3e-2, 7));
    const auto c = *s.claim("h", self(), kLease);
    ASSERT_EQ(c.task.id, id);
    ResultRow r;
    r.values = {{"mu", 0.25}, {"mu_err", 0.5}};
    ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, r));
  }
  const std::string views = "SELECT name, sql FROM sqlite_master WHERE type = 'view' ORDER BY name";
  const auto views_v9 = rows_of(path_, views);
  const std::vector<std::string> full = {"1|2.0|0.01|0|7|0.25|0.5"};
  const std::vector<std::string> point = {"2.0|0.01|0|1|0.25|0.5"};
  const std::vector<std::string> long_rows = {"1|2.0|0.01|7|mu|1|0.25|0.5"};
  const std::string full_sql =
      "SELECT task_id, q, inertial, friction, seed, mu, mu_err FROM results_full";
  const std::string point_sql =
      "SELECT q, inertial, friction, seeds, mu, mu_err FROM results_by_point";
  const std::string long_sql =
      "SELECT task_id, q, inertial, seed, quantity, unit, mean, error FROM results_long";
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  for (const char* sql : {kInertialBeforeV9, "PRAGMA user_version = 8"})
    ASSERT_EQ(sqlite3_exec(raw, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(raw);
  // The file is one of schema 8: the old column, views over it.
  ASSERT_EQ(rows_of(path_, "SELECT id, inertial_number FROM tasks ORDER BY id"),
            (std::vector<std::string>{"1|0.01", "2|0.03"}));
  ASSERT_EQ(rows_of(path_, full_sql), full);
  // A read-only open (no migration) reads the old column by the new name.
  {
    const Rows old = ReadOnly(path_).done_results();
    ASSERT_GE(old.names.size(), 4u);
    EXPECT_EQ(old.names[2], "inertial");
    ASSERT_EQ(old.rows.size(), 1u);
    EXPECT_EQ(old.rows[0][2].real, 1e-2);
  }
  Store s = open();
  EXPECT_EQ(rows_of(path_, "PRAGMA user_version"), std::vector<std::string>{"9"});
  EXPECT_EQ(rows_of(path_,
                    "SELECT count(*) FROM pragma_table_info('tasks') WHERE name = "
                    "'inertial_number'"),
            std::vector<std::string>{"0"});
  EXPECT_EQ(rows_of(path_, "SELECT id, inertial FROM tasks ORDER BY id"),
            (std::vector<std::string>{"1|0.01", "2|0.03"}));
  EXPECT_EQ(s.task(1)->inertial, 1e-2);
  EXPECT_EQ(s.task(2)->inertial, 3e-2);
  const auto res = s.results({});
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].inertial, 1e-2);
  Filter fi;
  fi.inertial = 3e-2;
  ASSERT_EQ(s.tasks(fi).size(), 1u);
  EXPECT_EQ(s.tasks(fi)[0].id, 2);
  // The views: the same columns and rows as before, and the same text as a
  // file created at schema 9.
  EXPECT_EQ(rows_of(path_, full_sql), full);
  EXPECT_EQ(rows_of(path_, point_sql), point);
  EXPECT_EQ(rows_of(path_, long_sql), long_rows);
  EXPECT_EQ(rows_of(path_, views), views_v9);
  {
    const Rows now = ReadOnly(path_).done_results();
    ASSERT_GE(now.names.size(), 4u);
    EXPECT_EQ(now.names[2], "inertial");
    ASSERT_EQ(now.rows.size(), 1u);
    EXPECT_EQ(now.rows[0][2].real, 1e-2);
  }
  // New tasks go into the renamed column.
  s.submit(spec(1.0, 5e-2, 1));
  EXPECT_EQ(rows_of(path_, "SELECT inertial FROM tasks WHERE id = 3"),
            std::vector<std::string>{"0.05"});
}

TEST_F(StoreTest, ReopeningKeepsTheTasks) {
  std::int64_t id = 0;
  {
    Store s = open();
    id = s.submit(spec(2.0, 1e-2, 7)).first;
  }
  Store s = open();
  const auto t = s.task(id);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->q, 2.0);
  EXPECT_EQ(t->inertial, 1e-2);
  EXPECT_EQ(t->seed, 7u);
  EXPECT_EQ(t->state, TaskState::Queued);
}

TEST_F(StoreTest, SubmitTwiceWithTheSameHashAddsOneTask) {
  Store s = open();
  const auto [id1, inserted1] = s.submit(spec(1.5, 1e-3, 1));
  const auto [id2, inserted2] = s.submit(spec(1.5, 1e-3, 1));
  EXPECT_TRUE(inserted1);
  EXPECT_FALSE(inserted2);
  EXPECT_EQ(id1, id2);
  EXPECT_EQ(s.tasks({}).size(), 1u);
  EXPECT_EQ(s.counts().at("queued"), 1);
}

TEST_F(StoreTest, SubmitStoresTheSpecExactly) {
  Store s = open();
  TaskSpec sp = spec(1.05, 3.16e-3, 0xfedcba9876543210ULL);  // seed above 2^63
  sp.params_json = R"({"a": [1, 2], "b": "x'y"})";
  const auto id = s.submit(sp).first;
  const Task t = *s.task(id);
  EXPECT_EQ(t.q, 1.05);
  EXPECT_EQ(t.inertial, 3.16e-3);
  EXPECT_EQ(t.seed, 0xfedcba9876543210ULL);
  EXPECT_EQ(t.params_json, sp.params_json);
  EXPECT_EQ(t.hash, sp.hash);
  EXPECT_EQ(t.attempts, 0);
  EXPECT_FALSE(t.parent_id.has_value());
  EXPECT_EQ(t.submitted_at, "2023-11-14T22:13:20.000Z");  // 1.7e9 s after the epoch
}

TEST_F(StoreTest, BadSubmissionsAreRejected) {
  Store s = open();
  TaskSpec no_hash = spec(1.0, 1e-2, 1);
  no_hash.hash.clear();
  EXPECT_THROW(s.submit(no_hash), StoreError);
  EXPECT_THROW(s.submit(spec(1.0, 1e-2, 2, 12345)), StoreError);  // no such parent
  EXPECT_TRUE(s.tasks({}).empty());
}

TEST_F(StoreTest, ClaimTakesTheLowestIdAndSetsTheLease) {
  Store s = open();
  const auto a = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto b = s.submit(spec(1.0, 1e-2, 2)).first;
  ASSERT_LT(a, b);

  const auto c = s.claim("hostA", self(), kLease);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->task.id, a);
  EXPECT_EQ(c->task.state, TaskState::Running);
  EXPECT_EQ(c->task.attempts, 1);
  EXPECT_EQ(c->task.lease_owner, "hostA:" + std::to_string(self()));
  EXPECT_EQ(c->task.lease_token, c->token);
  EXPECT_EQ(c->token.size(), 32u);  // 16 bytes as hex
  EXPECT_EQ(c->token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_DOUBLE_EQ(c->task.lease_expiry, kT0 + kLease);
  EXPECT_DOUBLE_EQ(c->task.heartbeat, kT0);

  const auto att = s.attempts(a);
  ASSERT_EQ(att.size(), 1u);
  EXPECT_EQ(att[0].id, c->attempt_id);
  EXPECT_EQ(att[0].host, "hostA");
  EXPECT_EQ(att[0].pid, self());
  EXPECT_EQ(att[0].owner, "hostA:" + std::to_string(self()));
  EXPECT_EQ(att[0].outcome, "running");
  EXPECT_EQ(att[0].resumed_from_step, 0);
  EXPECT_TRUE(att[0].ended_at.empty());

  const auto d = s.claim("hostA", self(), kLease);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->task.id, b);
  EXPECT_NE(d->token, c->token);
  EXPECT_FALSE(s.claim("hostA", self(), kLease).has_value());  // both leased, none expired

  EXPECT_EQ(s.counts().at("running"), 2);
  EXPECT_EQ(s.counts().at("queued"), 0);
}

TEST_F(StoreTest, HeartbeatAndCheckpointUpdateTheTask) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  now_ = kT0 + 30.0;
  EXPECT_TRUE(s.heartbeat(id, c.token, 0.25, "strain 2.5 of 10", 100.0));
  EXPECT_TRUE(s.record_checkpoint(id, c.token, "/work/task1/ck.h5", 5000));
  const Task t = *s.task(id);
  EXPECT_DOUBLE_EQ(t.progress, 0.25);
  EXPECT_EQ(t.progress_text, "strain 2.5 of 10");
  EXPECT_DOUBLE_EQ(t.heartbeat, kT0 + 30.0);
  EXPECT_DOUBLE_EQ(t.lease_expiry, kT0 + 30.0 + 100.0);
  EXPECT_EQ(t.checkpoint_path, "/work/task1/ck.h5");
  EXPECT_EQ(t.checkpoint_step, 5000);
}

TEST_F(StoreTest, FencedWritesWithAWrongTokenChangeNothing) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  const Task before = *s.task(id);
  const std::string wrong = "00000000000000000000000000000000";
  ResultRow r;
  r.values = {{"mu", 0.4}};

  EXPECT_FALSE(s.heartbeat(id, wrong, 0.9, "x", kLease));
  EXPECT_FALSE(s.record_checkpoint(id, wrong, "/bad", 99));
  EXPECT_FALSE(s.complete(id, wrong, c.attempt_id, r));
  EXPECT_FALSE(s.fail(id, wrong, c.attempt_id, "boom", true, 3));
  EXPECT_FALSE(s.release(id, wrong, c.attempt_id));
  // The right token on another task is no fence either.
  const auto other = s.submit(spec(1.0, 1e-2, 2)).first;
  EXPECT_FALSE(s.heartbeat(other, c.token, 0.9, "x", kLease));

  const Task after = *s.task(id);
  EXPECT_EQ(after.state, TaskState::Running);
  EXPECT_EQ(after.lease_token, before.lease_token);
  EXPECT_EQ(after.progress, before.progress);
  EXPECT_EQ(after.checkpoint_step, before.checkpoint_step);
  EXPECT_EQ(after.attempts, 1);
  EXPECT_TRUE(after.last_error.empty());
  EXPECT_TRUE(s.results({}).empty());
  EXPECT_EQ(s.attempts(id).at(0).outcome, "running");
  EXPECT_EQ(s.task(other)->state, TaskState::Queued);
}

TEST_F(StoreTest, ExpiredLeaseIsReclaimedAndTheOldHolderIsFencedOut) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto old = *s.claim("hostA", 10, kLease);

  now_ = kT0 + kLease - 1.0;  // still leased
  EXPECT_FALSE(s.claim("hostB", 20, kLease).has_value());

  now_ = kT0 + kLease + 1.0;  // expired
  const auto fresh = s.claim("hostB", 20, kLease);
  ASSERT_TRUE(fresh.has_value());
  EXPECT_EQ(fresh->task.id, id);
  EXPECT_NE(fresh->token, old.token);
  EXPECT_EQ(fresh->task.attempts, 2);
  EXPECT_EQ(fresh->task.lease_owner, "hostB:20");
  EXPECT_DOUBLE_EQ(fresh->task.lease_expiry, now_ + kLease);

  EXPECT_FALSE(s.heartbeat(id, old.token, 0.5, "late", kLease));
  EXPECT_FALSE(s.complete(id, old.token, old.attempt_id, {}));
  EXPECT_TRUE(s.heartbeat(id, fresh->token, 0.5, "ok", kLease));

  const auto att = s.attempts(id);
  ASSERT_EQ(att.size(), 2u);
  EXPECT_EQ(att[0].outcome, "lost");
  EXPECT_FALSE(att[0].ended_at.empty());
  EXPECT_EQ(att[1].outcome, "running");
  EXPECT_EQ(att[1].id, fresh->attempt_id);
}

TEST_F(StoreTest, HeartbeatKeepsTheLeaseAlive) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("hostA", 10, kLease);
  now_ = kT0 + 0.9 * kLease;
  ASSERT_TRUE(s.heartbeat(id, c.token, 0.1, "", kLease));
  now_ = kT0 + 1.5 * kLease;  // past the first expiry, within the extended one
  EXPECT_FALSE(s.claim("hostB", 20, kLease).has_value());
}

TEST_F(StoreTest, DeadPidOnTheSameHostIsReclaimedAtOnce) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const int gone = dead_pid();
  const auto old = *s.claim("node1", gone, kLease);

  // Another host cannot judge node1's pids: it waits for the lease.
  EXPECT_FALSE(s.claim("node2", self(), kLease).has_value());

  const auto fresh = s.claim("node1", self(), kLease);
  ASSERT_TRUE(fresh.has_value());  // long before the lease expiry
  EXPECT_EQ(fresh->task.id, id);
  EXPECT_EQ(fresh->task.attempts, 2);
  EXPECT_FALSE(s.heartbeat(id, old.token, 0.5, "", kLease));
  EXPECT_EQ(s.attempts(id).at(0).outcome, "lost");
}

TEST_F(StoreTest, LivePidOnTheSameHostIsNotReclaimed) {
  Store s = open();
  s.submit(spec(1.0, 1e-2, 1));
  s.claim("node1", self(), kLease);  // this test process: alive
  EXPECT_FALSE(s.claim("node1", self(), kLease).has_value());
  EXPECT_FALSE(s.claim("node1", 1, kLease).has_value());
}

// A version-3 database (before the Slurm columns) opens, keeps its tasks and
// gets the columns, empty.
TEST_F(StoreTest, SettingsRoundTripAndReplace) {
  Store s = open();
  EXPECT_FALSE(s.setting("fit.i_min").has_value());
  s.set_setting("fit.i_min", "0.02");
  s.set_setting("fit.i_min", "0.03");
  EXPECT_EQ(s.setting("fit.i_min").value_or(""), "0.03");
  Store again = open();  // kept in the file
  EXPECT_EQ(again.setting("fit.i_min").value_or(""), "0.03");
}

TEST_F(StoreTest, MigratesAVersion3DatabaseKeepingItsTasks) {
  {
    Store s = open();
    s.submit(spec(2.0, 1e-2, 7));
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  for (const char* sql :
       {kInertialBeforeV9, "ALTER TABLE tasks DROP COLUMN slurm_job",
        "ALTER TABLE tasks DROP COLUMN slurm_index", "ALTER TABLE tasks DROP COLUMN task_dir",
        "DROP TABLE quantities", "ALTER TABLE results DROP COLUMN errors_not_converged",
        "DROP TABLE settings", "DROP VIEW curves_fixed", "DROP TABLE curves", kCurvesV2,
        kCurvesFixedV2, "DROP VIEW results_full", kResultsFullV2, "PRAGMA user_version = 3"})
    ASSERT_EQ(sqlite3_exec(raw, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(raw);
  Store s = open();
  const auto t = s.task(1);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->seed, 7u);
  EXPECT_EQ(t->slurm_job, "");
  EXPECT_EQ(t->slurm_index, -1);
  EXPECT_TRUE(s.claim("h", self(), kLease).has_value());
}

// A task handed to Slurm is running with no lease expiry: no worker takes it,
// however late; the hand-over's token completes it (ingest).
TEST_F(StoreTest, HandedOverTaskIsNeverClaimedAndCompletesByItsToken) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto h = s.hand_over(id, "slurm:submitting", "/c/tasks/task-1");
  ASSERT_TRUE(h.has_value());
  EXPECT_FALSE(s.hand_over(id, "slurm:again", "/c").has_value());  // not queued any more
  ASSERT_TRUE(s.record_element(id, h->token, "4711", 3));
  EXPECT_FALSE(s.record_element(id, "wrong-token", "4711", 4));
  now_ += 1e9;  // far beyond any lease
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  const Task t = *s.task(id);
  EXPECT_EQ(t.state, TaskState::Running);
  EXPECT_EQ(t.attempts, 1);
  EXPECT_EQ(t.slurm_job, "4711");
  EXPECT_EQ(t.slurm_index, 3);
  EXPECT_EQ(t.task_dir, "/c/tasks/task-1");
  EXPECT_EQ(t.lease_owner, "slurm:4711_3");
  ASSERT_EQ(s.open_attempt(id), h->attempt_id);
  EXPECT_EQ(s.attempts(id).at(0).owner, "slurm:4711_3");
  ResultRow r;
  r.values = {{"mu", 0.5}};
  ASSERT_TRUE(s.complete(id, t.lease_token, h->attempt_id, r));
  EXPECT_EQ(s.task(id)->state, TaskState::Done);
  EXPECT_FALSE(s.open_attempt(id).has_value());
  EXPECT_EQ(s.results({}).at(0).value("mu"), 0.5);
}

// A failed submission gives the tasks back; a retryable element failure
// queues the task again, no longer held by Slurm, for a worker or a new
// submission.
TEST_F(StoreTest, ReleasedOrRequeuedHandOverIsClaimableAgain) {
  Store s = open();
  const auto a = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto b = s.submit(spec(1.0, 1e-2, 2)).first;
  const auto ha = *s.hand_over(a, "slurm:submitting", "/c/a");
  const auto hb = *s.hand_over(b, "slurm:submitting", "/c/b");
  ASSERT_TRUE(s.release(a, ha.token, ha.attempt_id));
  EXPECT_EQ(s.task(a)->attempts, 0);
  ASSERT_TRUE(s.record_element(b, hb.token, "9", 0));
  ASSERT_TRUE(s.fail(b, hb.token, hb.attempt_id, "slurm element 9_0: node failure", false, 3));
  const Task tb = *s.task(b);
  EXPECT_EQ(tb.state, TaskState::Queued);
  EXPECT_EQ(tb.slurm_job, "");
  const auto c1 = s.claim("h", self(), kLease);
  const auto c2 = s.claim("h", self(), kLease);
  ASSERT_TRUE(c1 && c2);
  EXPECT_EQ(c1->task.id, a);
  EXPECT_EQ(c2->task.id, b);
}

TEST_F(StoreTest, DeterministicFailureFailsAtOnce) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  EXPECT_TRUE(s.fail(id, c.token, c.attempt_id, "numerical blow-up at step 12", true, 5));
  const Task t = *s.task(id);
  EXPECT_EQ(t.state, TaskState::Failed);
  EXPECT_EQ(t.attempts, 1);
  EXPECT_EQ(t.last_error, "numerical blow-up at step 12");
  EXPECT_TRUE(t.lease_token.empty());
  EXPECT_EQ(s.attempts(id).at(0).outcome, "failed");
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
}

TEST_F(StoreTest, RetryableFailureRequeuesUntilMaxAttempts) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  constexpr int kMax = 3;
  for (int k = 1; k <= kMax; ++k) {
    const auto c = s.claim("h", self(), kLease);
    ASSERT_TRUE(c.has_value()) << "attempt " << k;
    EXPECT_EQ(c->task.attempts, k);
    ASSERT_TRUE(s.fail(id, c->token, c->attempt_id, "io error " + std::to_string(k), false, kMax));
    const Task t = *s.task(id);
    EXPECT_EQ(t.state, k < kMax ? TaskState::Queued : TaskState::Failed) << "attempt " << k;
    EXPECT_EQ(t.last_error, "io error " + std::to_string(k));
  }
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  const auto att = s.attempts(id);
  ASSERT_EQ(att.size(), static_cast<std::size_t>(kMax));
  for (const auto& a : att) EXPECT_EQ(a.outcome, "failed");
}

TEST_F(StoreTest, ReleaseDoesNotSpendAnAttemptAndResumesFromTheCheckpoint) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ASSERT_TRUE(s.record_checkpoint(id, c.token, "/w/ck.h5", 4200));
  ASSERT_TRUE(s.release(id, c.token, c.attempt_id));
  const Task t = *s.task(id);
  EXPECT_EQ(t.state, TaskState::Queued);
  EXPECT_EQ(t.attempts, 0);
  EXPECT_TRUE(t.lease_token.empty());
  EXPECT_FALSE(s.heartbeat(id, c.token, 0.5, "", kLease));  // the lease is gone

  const auto again = *s.claim("h", self(), kLease);
  EXPECT_EQ(again.task.attempts, 1);
  const auto att = s.attempts(id);
  ASSERT_EQ(att.size(), 2u);
  EXPECT_EQ(att[0].outcome, "released");
  EXPECT_EQ(att[1].resumed_from_step, 4200);
}

TEST_F(StoreTest, WrongAttemptIdIsAnErrorAndChangesNothing) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  EXPECT_THROW(s.release(id, c.token, c.attempt_id + 1000), StoreError);
  EXPECT_EQ(s.task(id)->state, TaskState::Running);
  EXPECT_TRUE(s.release(id, c.token, c.attempt_id));
}

TEST_F(StoreTest, ChildWaitsForItsParent) {
  Store s = open();
  const auto parent = s.submit(spec(2.0, 1e-2, 1)).first;
  const auto child = s.submit(spec(2.0, 3e-3, 1, parent)).first;
  const auto other = s.submit(spec(3.0, 1e-2, 1)).first;
  EXPECT_EQ(s.task(child)->parent_id, parent);

  const auto p = *s.claim("h", self(), kLease);
  EXPECT_EQ(p.task.id, parent);
  const auto o = *s.claim("h", self(), kLease);
  EXPECT_EQ(o.task.id, other);  // the child, though of lower id, is not runnable
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());

  ASSERT_TRUE(s.complete(parent, p.token, p.attempt_id, {}));
  const auto c = s.claim("h", self(), kLease);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->task.id, child);
}

TEST_F(StoreTest, FailedParentFailsItsDescendants) {
  Store s = open();
  const auto parent = s.submit(spec(2.0, 1e-2, 1)).first;
  const auto child = s.submit(spec(2.0, 3e-3, 1, parent)).first;
  const auto grandchild = s.submit(spec(2.0, 1e-3, 1, child)).first;
  const auto p = *s.claim("h", self(), kLease);
  ASSERT_TRUE(s.fail(parent, p.token, p.attempt_id, "bad parameters", true, 3));

  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  EXPECT_EQ(s.task(child)->state, TaskState::Failed);
  EXPECT_EQ(s.task(child)->last_error, "parent task " + std::to_string(parent) + " failed");
  EXPECT_EQ(s.task(grandchild)->state, TaskState::Failed);
  EXPECT_EQ(s.task(grandchild)->last_error, "parent task " + std::to_string(child) + " failed");
  EXPECT_EQ(s.task(child)->attempts, 0);  // never ran
}

TEST_F(StoreTest, CancelledParentFailsItsChild) {
  Store s = open();
  const auto parent = s.submit(spec(2.0, 1e-2, 1)).first;
  const auto child = s.submit(spec(2.0, 3e-3, 1, parent)).first;
  EXPECT_EQ(s.cancel(by_id(parent)), 1);
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  EXPECT_EQ(s.task(child)->state, TaskState::Failed);
  EXPECT_EQ(s.task(child)->last_error, "parent task " + std::to_string(parent) + " failed");
}

TEST_F(StoreTest, CancelFencesOutTheRunningWorker) {
  Store s = open();
  const auto running = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto queued = s.submit(spec(1.0, 1e-2, 2)).first;
  const auto c = *s.claim("h", self(), kLease);
  ASSERT_EQ(c.task.id, running);

  Filter all;
  EXPECT_EQ(s.cancel(all), 2);
  EXPECT_EQ(s.task(running)->state, TaskState::Cancelled);
  EXPECT_EQ(s.task(queued)->state, TaskState::Cancelled);
  EXPECT_FALSE(s.heartbeat(running, c.token, 0.5, "", kLease));
  EXPECT_FALSE(s.complete(running, c.token, c.attempt_id, {}));
  EXPECT_EQ(s.task(running)->state, TaskState::Cancelled);
  EXPECT_EQ(s.attempts(running).at(0).outcome, "cancelled");
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  EXPECT_EQ(s.cancel(all), 0);  // nothing left to cancel
}

TEST_F(StoreTest, CancelLeavesFinishedTasksAlone) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, {}));
  EXPECT_EQ(s.cancel({}), 0);
  EXPECT_EQ(s.task(id)->state, TaskState::Done);
}

TEST_F(StoreTest, RetryRequeuesFailedAndCancelledOnly) {
  Store s = open();
  const auto failed = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto cancelled = s.submit(spec(1.0, 1e-2, 2)).first;
  const auto done = s.submit(spec(1.0, 1e-2, 3)).first;
  const auto queued = s.submit(spec(1.0, 1e-2, 4)).first;
  {
    const auto c = *s.claim("h", self(), kLease);
    ASSERT_EQ(c.task.id, failed);
    ASSERT_TRUE(s.fail(failed, c.token, c.attempt_id, "diverged", true, 3));
  }
  ASSERT_EQ(s.cancel(by_id(cancelled)), 1);
  {
    const auto c = *s.claim("h", self(), kLease);
    ASSERT_EQ(c.task.id, done);
    ASSERT_TRUE(s.complete(done, c.token, c.attempt_id, {}));
  }

  EXPECT_EQ(s.retry({}), 2);
  const Task f = *s.task(failed);
  EXPECT_EQ(f.state, TaskState::Queued);
  EXPECT_EQ(f.attempts, 0);
  EXPECT_EQ(f.last_error, "diverged");  // kept for the record
  EXPECT_EQ(s.task(cancelled)->state, TaskState::Queued);
  EXPECT_EQ(s.task(done)->state, TaskState::Done);
  EXPECT_EQ(s.task(queued)->state, TaskState::Queued);
  EXPECT_EQ(s.retry({}), 0);
}

TEST_F(StoreTest, FiltersSelectByQInertialIdsAndState) {
  Store s = open();
  const auto a = s.submit(spec(1.05, 1e-2, 1)).first;
  const auto b = s.submit(spec(1.05, 1e-3, 1)).first;
  const auto c = s.submit(spec(2.0, 1e-2, 1)).first;
  auto ids = [&](const Filter& f) {
    std::vector<std::int64_t> out;
    for (const auto& t : s.tasks(f)) out.push_back(t.id);
    return out;
  };
  Filter fq;
  fq.q = 1.05 * (1.0 + 1e-12);  // within the relative tolerance 1e-9
  EXPECT_EQ(ids(fq), (std::vector<std::int64_t>{a, b}));
  fq.q = 1.05 * (1.0 + 1e-7);  // outside
  EXPECT_TRUE(ids(fq).empty());

  Filter fi;
  fi.inertial = 1e-2;
  EXPECT_EQ(ids(fi), (std::vector<std::int64_t>{a, c}));
  fi.q = 2.0;
  EXPECT_EQ(ids(fi), (std::vector<std::int64_t>{c}));

  Filter fid;
  fid.ids = {c, a};
  EXPECT_EQ(ids(fid), (std::vector<std::int64_t>{a, c}));

  s.claim("h", self(), kLease);  // a
  Filter fs;
  fs.state = TaskState::Running;
  EXPECT_EQ(ids(fs), (std::vector<std::int64_t>{a}));
  fs.state = TaskState::Queued;
  EXPECT_EQ(ids(fs), (std::vector<std::int64_t>{b, c}));

  // Cancel by filter: only q = 1.05 tasks still queued or running.
  Filter fc;
  fc.q = 1.05;
  EXPECT_EQ(s.cancel(fc), 2);
  EXPECT_EQ(s.task(c)->state, TaskState::Queued);

  const auto n = s.counts();
  EXPECT_EQ(n.at("cancelled"), 2);
  EXPECT_EQ(n.at("queued"), 1);
  EXPECT_EQ(n.at("running"), 0);
  EXPECT_EQ(n.at("done"), 0);
  EXPECT_EQ(n.at("failed"), 0);
}

TEST_F(StoreTest, ResultsRoundTripEveryColumn) {
  Store s = open();
  const auto id = s.submit(spec(2.5, 1e-3, 42)).first;
  const auto c = *s.claim("h", self(), kLease);

  ResultRow r;
  const auto names = s.result_value_columns();
  ASSERT_EQ(names.size(), 28u);
  // Given in reverse order: the store returns them in its fixed order.
  for (std::size_t i = names.size(); i-- > 0;) {
    r.values.emplace_back(std::string(names[i]), 0.125 * static_cast<double>(i) - 1.0);
  }
  for (const auto name : result_text_columns()) {
    r.text.emplace_back(std::string(name), "v-" + std::string(name));
  }
  now_ = kT0 + 3600.0;
  ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, r));

  const Task t = *s.task(id);
  EXPECT_EQ(t.state, TaskState::Done);
  EXPECT_TRUE(t.lease_token.empty());
  EXPECT_TRUE(t.lease_owner.empty());
  const auto att = s.attempts(id);
  ASSERT_EQ(att.size(), 1u);
  EXPECT_EQ(att[0].outcome, "done");
  EXPECT_EQ(att[0].ended_at, "2023-11-14T23:13:20.000Z");  // kT0 + 1 h

  const auto res = s.results({});
  ASSERT_EQ(res.size(), 1u);
  const auto& rec = res[0];
  EXPECT_EQ(rec.task_id, id);
  EXPECT_EQ(rec.q, 2.5);
  EXPECT_EQ(rec.inertial, 1e-3);
  EXPECT_EQ(rec.seed, 42u);
  ASSERT_EQ(rec.values.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(rec.values[i].first, names[i]);
    EXPECT_EQ(rec.values[i].second, 0.125 * static_cast<double>(i) - 1.0) << names[i];
  }
  const auto text_names = result_text_columns();
  ASSERT_EQ(rec.text.size(), text_names.size() + 1);
  for (std::size_t i = 0; i < text_names.size(); ++i) {
    EXPECT_EQ(rec.text[i].first, text_names[i]);
    EXPECT_EQ(rec.text[i].second, "v-" + std::string(text_names[i]));
  }
  EXPECT_EQ(rec.text.back().first, "finished_at");
  EXPECT_EQ(rec.text.back().second, "2023-11-14T23:13:20.000Z");

  Filter other_q;
  other_q.q = 1.0;
  EXPECT_TRUE(s.results(other_q).empty());
  Filter this_q;
  this_q.q = 2.5;
  EXPECT_EQ(s.results(this_q).size(), 1u);
}

TEST_F(StoreTest, MissingResultColumnsAreNull) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ResultRow r;
  r.values = {{"mu", 0.38}, {"mu_err", 0.01}};
  ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, r));
  const auto rec = s.results({}).at(0);
  for (const auto& [name, value] : rec.values) {
    if (name == "mu") {
      EXPECT_EQ(value, 0.38);
    } else if (name == "mu_err") {
      EXPECT_EQ(value, 0.01);
    } else {
      EXPECT_TRUE(std::isnan(value)) << name;
    }
  }
  for (std::size_t i = 0; i + 1 < rec.text.size(); ++i) EXPECT_EQ(rec.text[i].second, "");
}

TEST_F(StoreTest, UnknownResultColumnIsRejectedAndChangesNothing) {
  Store s = open();
  const auto id = s.submit(spec(1.0, 1e-2, 1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ResultRow bad;
  bad.values = {{"mu", 0.4}, {"mu; DROP TABLE tasks", 1.0}};
  EXPECT_THROW(s.complete(id, c.token, c.attempt_id, bad), StoreError);
  ResultRow twice;
  twice.values = {{"mu", 0.4}, {"mu", 0.5}};
  EXPECT_THROW(s.complete(id, c.token, c.attempt_id, twice), StoreError);
  ResultRow bad_text;
  bad_text.text = {{"finished_at", "yesterday"}};  // set by the store only
  EXPECT_THROW(s.complete(id, c.token, c.attempt_id, bad_text), StoreError);

  EXPECT_EQ(s.task(id)->state, TaskState::Running);
  EXPECT_TRUE(s.results({}).empty());
  ResultRow good;
  good.values = {{"mu", 0.4}};
  EXPECT_TRUE(s.complete(id, c.token, c.attempt_id, good));  // the lease survived
}

TEST_F(StoreTest, TwoStoresNeverClaimTheSameTask) {
  Store s1 = open();
  Store s2 = open();
  for (int k = 0; k < 6; ++k) s1.submit(spec(1.0, 1e-2, static_cast<std::uint64_t>(k)));
  std::set<std::int64_t> seen;
  for (;;) {
    const auto a = s1.claim("h", self(), kLease);
    const auto b = s2.claim("h", self(), kLease);
    if (a) {
      EXPECT_TRUE(seen.insert(a->task.id).second);
    }
    if (b) {
      EXPECT_TRUE(seen.insert(b->task.id).second);
    }
    if (!a && !b) break;
  }
  EXPECT_EQ(seen.size(), 6u);
}

TEST_F(StoreTest, ConcurrentWorkersDoEveryTaskExactlyOnce) {
  constexpr int kTasks = 40;
  constexpr int kWorkers = 4;
  {
    Store s(path_);  // created before the fork; children open their own
    for (int k = 0; k < kTasks; ++k) s.submit(spec(1.0 + 0.01 * k, 1e-2, 1));
  }
  std::vector<pid_t> children;
  for (int w = 0; w < kWorkers; ++w) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      int done = 0;
      try {
        Store s(path_);
        const int pid = self();
        while (auto c = s.claim("host", pid, kLease)) {
          if (!s.heartbeat(c->task.id, c->token, 0.5, "half", kLease)) ::_exit(101);
          ResultRow r;
          r.values = {{"mu", c->task.q}, {"steps", static_cast<double>(pid)}};
          if (!s.complete(c->task.id, c->token, c->attempt_id, r)) ::_exit(102);
          ++done;
        }
      } catch (...) {
        ::_exit(103);
      }
      ::_exit(done);
    }
    children.push_back(child);
  }
  int total = 0;
  std::map<int, int> done_by;
  for (const pid_t child : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    const int code = WEXITSTATUS(status);
    ASSERT_LE(code, kTasks) << "worker failed with code " << code;
    total += code;
    done_by[static_cast<int>(child)] = code;
  }
  EXPECT_EQ(total, kTasks);

  Store s(path_);
  EXPECT_EQ(s.counts().at("done"), kTasks);
  const auto tasks = s.tasks({});
  ASSERT_EQ(tasks.size(), static_cast<std::size_t>(kTasks));
  std::map<int, int> attempts_by;
  for (const auto& t : tasks) {
    EXPECT_EQ(t.state, TaskState::Done);
    EXPECT_EQ(t.attempts, 1);
    const auto att = s.attempts(t.id);
    ASSERT_EQ(att.size(), 1u) << "task " << t.id;
    EXPECT_EQ(att[0].outcome, "done");
    EXPECT_EQ(att[0].owner, "host:" + std::to_string(att[0].pid));
    EXPECT_TRUE(done_by.count(att[0].pid)) << "owner is one of the workers";
    ++attempts_by[att[0].pid];
  }
  // Each worker's count of finished tasks matches its attempts rows.
  for (const auto& [pid, n] : done_by) EXPECT_EQ(attempts_by[pid], n) << "pid " << pid;

  const auto res = s.results({});
  ASSERT_EQ(res.size(), static_cast<std::size_t>(kTasks));
  for (const auto& r : res) {
    EXPECT_EQ(value_of(r, "mu"), r.q);
    // Written by the worker that claimed the task.
    EXPECT_EQ(static_cast<int>(value_of(r, "steps")), s.attempts(r.task_id).at(0).pid);
  }
}

TEST_F(StoreTest, CurvesRoundTripAndReplace) {
  Store s = open();
  std::vector<CurveRow> rows = {
      {1.0, "mu", "fixed", 0.1, 0.002, 0.5, 0.05, 0.4, 0.0, 3e-4, 1e-2, 5, 1.1, 0.004},
      {1.0, "mu", "free", 0.098, 0.004, 0.45, 0.1, 0.37, 0.05, 3e-4, 1e-2, 5, 1.3},
      {2.0, "phi", "fixed", 0.7, 0.001, -0.3, 0.02, 0.4, 0.0, 3e-4, 1e-2, 4, 0.8}};
  s.replace_curves(rows);
  auto got = s.curves();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].quantity, "mu");
  EXPECT_EQ(got[0].fit, "fixed");
  EXPECT_DOUBLE_EQ(got[0].value, 0.1);
  EXPECT_DOUBLE_EQ(got[1].alpha_error, 0.05);
  EXPECT_EQ(got[2].points, 4);
  EXPECT_DOUBLE_EQ(got[0].form_systematic, 0.004);
  EXPECT_TRUE(std::isnan(got[1].form_systematic));  // none given: NULL, read as NaN
  // Replacing drops the old rows.
  s.replace_curves({rows[2]});
  EXPECT_EQ(s.curves().size(), 1u);
  CurveRow bad = rows[0];
  bad.fit = "other";
  EXPECT_THROW(s.replace_curves({bad}), StoreError);
  EXPECT_EQ(s.curves().size(), 1u);  // the failed replace changed nothing
}

TEST_F(StoreTest, ResultsByPointViewAveragesSeeds) {
  Store s = open();
  // Two seeds at the same (Q, I): the view averages them and combines the
  // errors as sqrt(sum err^2) / n.
  for (std::uint64_t seed : {1u, 2u}) {
    const auto id = s.submit(spec(2.0, 1e-2, seed)).first;
    const auto c = s.claim("host", static_cast<int>(::getpid()), 60.0);
    ASSERT_TRUE(c);
    ASSERT_EQ(c->task.id, id);
    ResultRow r;
    r.values = {{"mu", seed == 1 ? 0.3 : 0.5}, {"mu_err", seed == 1 ? 0.03 : 0.04}};
    ASSERT_TRUE(s.complete(id, c->token, c->attempt_id, r));
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(
      sqlite3_prepare_v2(raw, "SELECT seeds, mu, mu_err FROM results_by_point", -1, &st, nullptr),
      SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 2);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(st, 1), 0.4);
  EXPECT_NEAR(sqlite3_column_double(st, 2), std::sqrt(0.03 * 0.03 + 0.04 * 0.04) / 2, 1e-15);
  sqlite3_finalize(st);
  sqlite3_close(raw);
}

// The vocabulary a caller declares: columns added to an existing file (old
// rows keep their values), the quantities table, and both views over every
// declared quantity; declaring again writes nothing; bad names refused.
TEST_F(StoreTest, DeclaredQuantitiesGetColumnsAndViews) {
  const auto id = [&] {
    Store s = open();
    const auto id = s.submit(spec(1.5, 1e-2, 1)).first;
    const auto c = s.claim("host", self(), kLease);
    ResultRow r;
    r.values = {{"mu", 0.3}, {"mu_err", 0.01}};
    EXPECT_TRUE(s.complete(id, c->token, c->attempt_id, r));
    return id;
  }();
  const std::vector<QuantityColumn> vocabulary = {
      {"mu", "mu", "1", "\\mu", "friction", "all", "alpha", true},
      {"gloss", "gloss", "lm", "G", "a new quantity", "rods", "none", false},
      {"ke", "", "k d^2", "E", "only in output.h5", "all", "none", false}};
  Store s = open();
  s.declare_quantities(vocabulary);
  EXPECT_EQ(s.quantities(), vocabulary);
  const auto& cols = s.result_value_columns();
  EXPECT_EQ(cols.back(), "gloss_err");
  EXPECT_EQ(cols[cols.size() - 2], "gloss");
  EXPECT_EQ(cols.front(), "mu");
  // The old row: gloss NULL; a new row stores it.
  EXPECT_TRUE(std::isnan(s.results({})[0].value("gloss")));
  EXPECT_DOUBLE_EQ(s.results({})[0].value("mu"), 0.3);
  const auto id2 = s.submit(spec(2.0, 1e-2, 1)).first;
  const auto c = s.claim("host", self(), kLease);
  ResultRow r;
  r.values = {{"mu", 0.5}, {"mu_err", 0.02}, {"gloss", 7.0}, {"gloss_err", 0.5}};
  ASSERT_TRUE(s.complete(id2, c->token, c->attempt_id, r));
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  auto rows = [&](const char* sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(raw, sql, -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
    std::vector<std::string> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::string line;
      for (int k = 0; k < sqlite3_column_count(st); ++k) {
        const auto* t = sqlite3_column_text(st, k);
        if (k) line += '|';
        line += t ? reinterpret_cast<const char*>(t) : "NULL";
      }
      out.push_back(line);
    }
    sqlite3_finalize(st);
    return out;
  };
  EXPECT_EQ(rows("SELECT task_id, quantity, unit, mean, error FROM results_long ORDER BY task_id, "
                 "quantity"),
            (std::vector<std::string>{std::to_string(id) + "|mu|1|0.3|0.01",
                                      std::to_string(id2) + "|gloss|lm|7.0|0.5",
                                      std::to_string(id2) + "|mu|1|0.5|0.02"}));
  EXPECT_EQ(rows("SELECT q, seeds, gloss FROM results_by_point ORDER BY q"),
            (std::vector<std::string>{"1.5|1|NULL", "2.0|1|7.0"}));
  // Declaring the same again writes nothing (the file's change counter stays).
  const auto before = rows("PRAGMA data_version");
  const int changes = sqlite3_total_changes(raw);
  {
    Store again = open();
    again.declare_quantities(vocabulary);
  }
  EXPECT_EQ(sqlite3_total_changes(raw), changes);
  EXPECT_EQ(rows("SELECT count(*) FROM quantities"), std::vector<std::string>{"3"});
  (void)before;
  // A build that declares fewer keeps the others' rows.
  s.declare_quantities({vocabulary[0]});
  EXPECT_EQ(s.quantities().size(), 3u);
  sqlite3_close(raw);
  // Names that are not identifiers, or that take a bookkeeping column.
  for (const QuantityColumn& bad :
       {QuantityColumn{"x; DROP TABLE tasks", "x", "1", "", "", "all", "none", false},
        QuantityColumn{"x", "Bad-Column", "1", "", "", "all", "none", false},
        QuantityColumn{"steps", "steps", "1", "", "", "all", "none", false},
        QuantityColumn{"x", "x", "1", "", "", "spheres", "none", false}}) {
    try {
      s.declare_quantities({bad});
      ADD_FAILURE() << "accepted " << bad.name << " / " << bad.column;
    } catch (const StoreError& e) {
      EXPECT_NE(std::string(e.what()).find("not allowed"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(s.quantities().size(), 3u);
}

TEST_F(StoreTest, ImportStoresADoneTaskOnceAndCompletesAWaitingOne) {
  Store s = open();
  ResultRow r;
  r.values = {{"mu", 0.125}, {"mu_err", 0.002}, {"cpu_seconds", 42.0}};
  r.text = {{"git_hash", "abc"}};
  // A new hash: a done task with its result, no attempt.
  const auto [id, what] = s.import_done(spec(2.0, 1e-2, 1), r, "2026-01-02T03:04:05.000Z");
  EXPECT_EQ(what, ImportOutcome::Inserted);
  EXPECT_EQ(s.task(id)->state, TaskState::Done);
  EXPECT_TRUE(s.attempts(id).empty());
  auto rows = s.results(by_id(id));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(value_of(rows[0], "mu"), 0.125);
  EXPECT_EQ(value_of(rows[0], "cpu_seconds"), 42.0);
  // Twice = once: the done task and its result are left as they are.
  ResultRow other = r;
  other.values[0].second = 0.5;
  EXPECT_EQ(s.import_done(spec(2.0, 1e-2, 1), other, "").second, ImportOutcome::AlreadyDone);
  EXPECT_EQ(value_of(s.results(by_id(id))[0], "mu"), 0.125);
  // A submitted, waiting task of the same hash is completed; submit after
  // an import adds nothing.
  const auto queued = s.submit(spec(3.0, 1e-3, 1)).first;
  const auto [same, done] = s.import_done(spec(3.0, 1e-3, 1), r, "");
  EXPECT_EQ(same, queued);
  EXPECT_EQ(done, ImportOutcome::Completed);
  EXPECT_EQ(s.task(queued)->state, TaskState::Done);
  EXPECT_FALSE(s.submit(spec(3.0, 1e-3, 1)).second);
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());  // nothing left to run
  // A running task is not touched.
  const auto live = s.submit(spec(4.0, 1e-3, 1)).first;
  ASSERT_TRUE(s.claim("h", self(), kLease).has_value());
  EXPECT_EQ(s.import_done(spec(4.0, 1e-3, 1), r, "").second, ImportOutcome::Running);
  EXPECT_EQ(s.task(live)->state, TaskState::Running);
  EXPECT_EQ(s.task_id_of_hash(spec(4.0, 1e-3, 1).hash), live);
  EXPECT_FALSE(s.task_id_of_hash("no-such-hash").has_value());
}

}  // namespace
}  // namespace rodflow::db
