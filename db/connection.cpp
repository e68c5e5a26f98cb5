// The store's connection: opening (WAL, foreign keys, busy timeout), the
// task states' names, and the rows shared by its files (store_internal.hpp).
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

namespace detail {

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

std::pair<std::string_view, int> split_owner(std::string_view owner) {
  const auto colon = owner.rfind(':');
  if (colon == std::string_view::npos) return {owner, 0};
  int pid = 0;
  const auto digits = owner.substr(colon + 1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), pid);
  if (ec != std::errc{} || end != digits.data() + digits.size()) pid = 0;
  return {owner.substr(0, colon), pid};
}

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
  if (f.inertial) near(t + "inertial", *f.inertial);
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

}  // namespace detail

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

Store::~Store() = default;
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;

std::string Store::what(std::string_view op) const {
  return "Store::" + std::string(op) + " on '" + path_ + "'";
}

}  // namespace rodflow::db
