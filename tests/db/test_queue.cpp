// The queue half of the store (db/store.hpp, db/queue.cpp): the transitions
// of a task between queued, running, done, failed and cancelled under
// submit, claim, lease expiry, heartbeat, complete, fail, release, cancel
// and retry. Real database files in a fresh temporary directory per test.
//
// Besides the cases of test_store.cpp, a reference model: a few lines per
// operation that restate the header's semantics on plain structs. Random
// sequences of operations by several workers (some holding leases that have
// been lost) run on the store and on the model; after every operation the
// store's tasks equal the model's, and the invariants of a queue hold: a
// task is running exactly when it has an open attempt and a lease, no two
// running tasks share a token, a task has one attempt row per claim, and a
// done task has exactly one result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "store.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::db {
namespace {

constexpr double kLease = 60.0;  // s
constexpr double kT0 = 1.7e9;    // s, an arbitrary unix time for the injected clock

int self() { return static_cast<int>(::getpid()); }  // alive: never taken for a dead owner

TaskSpec spec(std::uint64_t seed, const std::string& params = "{}") {
  TaskSpec s;
  s.q = 2.0;
  s.inertial = 1e-2;
  s.seed = seed;
  s.params_json = params;
  s.hash = "hash-" + std::to_string(seed);
  return s;
}

class QueueTest : public ::testing::Test {
 protected:
  Store open() {
    return Store(dir_ / "queue.db", [this] { return now_; });
  }
  support::TempDir dir_{"rodflow_queue_"};
  double now_ = kT0;
};

// --- the reference model -----------------------------------------------------

struct ModelTask {
  TaskState state = TaskState::Queued;
  int attempts = 0;
  int claims = 0;         // attempt rows
  std::string token;      // "" while not held
  double expiry = 0.0;    // of the lease
  std::int64_t step = 0;  // checkpoint step
  std::string error;
};

// What a worker believes it holds: possibly a lease it has lost since.
struct Held {
  std::int64_t id;
  std::string token;
  std::int64_t attempt;
};

class Model {
 public:
  explicit Model(int max_attempts) : max_attempts_(max_attempts) {}

  std::map<std::int64_t, ModelTask> tasks;

  // The lowest runnable id, failing the crash loops met on the way.
  std::optional<std::int64_t> claim(double now, std::vector<std::int64_t>& crash_failed) {
    for (auto& [id, t] : tasks) {
      if (t.state == TaskState::Queued) return id;
      if (t.state != TaskState::Running || !(t.expiry < now)) continue;
      if (t.attempts >= max_attempts_) {
        t.state = TaskState::Failed;
        t.token.clear();
        t.error = "worker died";
        crash_failed.push_back(id);
        continue;
      }
      return id;
    }
    return std::nullopt;
  }
  void claimed(std::int64_t id, const std::string& token, double expiry) {
    ModelTask& t = tasks.at(id);
    t.state = TaskState::Running;
    ++t.attempts;
    ++t.claims;
    t.token = token;
    t.expiry = expiry;
  }
  bool holds(const Held& h) const {
    const ModelTask& t = tasks.at(h.id);
    return t.state == TaskState::Running && t.token == h.token;
  }
  void failed(std::int64_t id, bool deterministic, const std::string& error) {
    ModelTask& t = tasks.at(id);
    t.state = deterministic || t.attempts >= max_attempts_ ? TaskState::Failed : TaskState::Queued;
    t.token.clear();
    t.error = error;
  }
  void released(std::int64_t id) {
    ModelTask& t = tasks.at(id);
    t.state = TaskState::Queued;
    t.attempts = std::max(t.attempts - 1, 0);
    t.token.clear();
  }
  int cancel(std::int64_t id) {
    ModelTask& t = tasks.at(id);
    if (t.state != TaskState::Queued && t.state != TaskState::Running) return 0;
    t.state = TaskState::Cancelled;
    t.token.clear();
    return 1;
  }
  int retry() {
    int n = 0;
    for (auto& [id, t] : tasks) {
      if (t.state != TaskState::Failed && t.state != TaskState::Cancelled) continue;
      t.state = TaskState::Queued;
      t.attempts = 0;
      ++n;
    }
    return n;
  }

 private:
  int max_attempts_;
};

// The store equals the model, and the invariants of a queue hold.
void expect_store_is_model(const Store& s, const Model& m, const std::string& where) {
  SCOPED_TRACE(where);
  const auto tasks = s.tasks({});
  ASSERT_EQ(tasks.size(), m.tasks.size());
  std::set<std::string> tokens;
  std::set<std::int64_t> with_results;
  for (const auto& r : s.results({})) {
    EXPECT_TRUE(with_results.insert(r.task_id).second) << "two results for task " << r.task_id;
  }
  for (const Task& t : tasks) {
    const ModelTask& e = m.tasks.at(t.id);
    EXPECT_EQ(t.state, e.state) << "task " << t.id;
    EXPECT_EQ(t.attempts, e.attempts) << "task " << t.id;
    EXPECT_EQ(t.lease_token, e.token) << "task " << t.id;
    EXPECT_EQ(t.checkpoint_step, e.step) << "task " << t.id;
    EXPECT_EQ(t.last_error.rfind(e.error, 0), 0u) << "task " << t.id << ": " << t.last_error;
    const bool running = t.state == TaskState::Running;
    EXPECT_EQ(s.open_attempt(t.id).has_value(), running) << "task " << t.id;
    EXPECT_EQ(!t.lease_owner.empty(), running) << "task " << t.id;
    if (running) {
      EXPECT_TRUE(tokens.insert(t.lease_token).second) << "task " << t.id << " shares its token";
      EXPECT_DOUBLE_EQ(t.lease_expiry, e.expiry) << "task " << t.id;
    }
    const auto attempts = s.attempts(t.id);
    EXPECT_EQ(static_cast<int>(attempts.size()), e.claims) << "task " << t.id;
    EXPECT_EQ(with_results.count(t.id) == 1, t.state == TaskState::Done) << "task " << t.id;
  }
  int total = 0;
  for (const auto& [name, n] : s.counts()) total += n;
  EXPECT_EQ(total, static_cast<int>(tasks.size()));
}

// Random operations on the store and on the model; seeds fixed, so a
// failure is reproducible.
TEST_F(QueueTest, RandomOperationsFollowTheReferenceModel) {
  constexpr int kMaxAttempts = 3;
  constexpr int kWorkers = 3;
  constexpr int kSteps = 250;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::filesystem::remove_all(dir_.path());
    std::filesystem::create_directories(dir_.path());
    now_ = kT0;
    Store s = open();
    Model m(kMaxAttempts);
    std::vector<std::vector<Held>> held(kWorkers);
    std::mt19937 rng(seed);
    auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    std::uint64_t next_seed = 0;

    for (int step = 0; step < kSteps && !HasFailure(); ++step) {
      const int w = pick(kWorkers);
      auto& mine = held[w];
      const int op = pick(100);
      std::string what;
      if (op < 15 || m.tasks.empty()) {
        // A new task, or the same hash again (nothing added).
        const bool again = next_seed > 0 && pick(3) == 0;
        const std::uint64_t k =
            again ? static_cast<std::uint64_t>(pick(static_cast<int>(next_seed))) : next_seed++;
        const auto [id, inserted] = s.submit(spec(k, again ? "{\"other\": 1}" : "{}"));
        EXPECT_EQ(inserted, !again);
        if (inserted) {
          EXPECT_EQ(m.tasks.count(id), 0u);
          m.tasks[id] = ModelTask{};
        } else {
          EXPECT_EQ(s.task(id)->params_json, "{}") << "a repeated submission changed the task";
        }
        what = "submit " + std::to_string(k);
      } else if (op < 40) {
        std::vector<std::int64_t> crashed, expect_crashed;
        const auto expect = m.claim(now_, expect_crashed);
        const auto c = s.claim("host", self(), kLease, kMaxAttempts, &crashed);
        EXPECT_EQ(crashed, expect_crashed);
        ASSERT_EQ(c.has_value(), expect.has_value()) << "step " << step;
        if (c) {
          EXPECT_EQ(c->task.id, *expect);
          EXPECT_EQ(c->task.lease_token, c->token);
          m.claimed(c->task.id, c->token, now_ + kLease);
          mine.push_back({c->task.id, c->token, c->attempt_id});
          what = "claim " + std::to_string(c->task.id);
        } else {
          what = "claim: none";
        }
      } else if (op < 50) {
        now_ += pick(2) ? 0.25 * kLease : 1.5 * kLease;  // some leases expire
        what = "clock";
      } else if (op < 92 && !mine.empty()) {
        // A fenced write on a lease this worker believes it holds.
        const std::size_t k = static_cast<std::size_t>(pick(static_cast<int>(mine.size())));
        const Held h = mine[k];
        const bool holds = m.holds(h);
        const int kind = pick(5);
        bool ok = false;
        if (kind == 0) {
          ok = s.heartbeat(h.id, h.token, 0.5, "half", kLease);
          if (holds) m.tasks.at(h.id).expiry = now_ + kLease;
          what = "heartbeat";
        } else if (kind == 1) {
          const std::int64_t at = std::int64_t{100} * (step + 1);
          ok = s.record_checkpoint(h.id, h.token, "ck.h5", at);
          if (holds) m.tasks.at(h.id).step = at;
          what = "checkpoint";
        } else if (kind == 2) {
          ResultRow r;
          r.values = {{"mu", 0.1 * static_cast<double>(h.id)}};
          ok = s.complete(h.id, h.token, h.attempt, r);
          if (holds) {
            m.tasks.at(h.id).state = TaskState::Done;
            m.tasks.at(h.id).token.clear();
          }
          what = "complete";
        } else if (kind == 3) {
          const bool deterministic = pick(4) == 0;
          const std::string error = "error at step " + std::to_string(step);
          ok = s.fail(h.id, h.token, h.attempt, error, deterministic, kMaxAttempts);
          if (holds) m.failed(h.id, deterministic, error);
          what = "fail";
        } else {
          ok = s.release(h.id, h.token, h.attempt);
          if (holds) m.released(h.id);
          what = "release";
        }
        EXPECT_EQ(ok, holds) << what << " of task " << h.id << " at step " << step;
        if (kind >= 2 || !holds) mine.erase(mine.begin() + static_cast<std::ptrdiff_t>(k));
        what += " " + std::to_string(h.id);
      } else if (op < 96) {
        const std::int64_t id =
            std::next(m.tasks.begin(), pick(static_cast<int>(m.tasks.size())))->first;
        Filter f;
        f.ids = {id};
        EXPECT_EQ(s.cancel(f), m.cancel(id));
        what = "cancel " + std::to_string(id);
      } else {
        EXPECT_EQ(s.retry({}), m.retry());
        what = "retry";
      }
      expect_store_is_model(s, m, "step " + std::to_string(step) + ": " + what);
    }
  }
}

// --- single transitions that test_store.cpp does not hold --------------------

TEST_F(QueueTest, SubmittingAHashAgainNeverChangesOrRequeuesItsTask) {
  Store s = open();
  const auto done = s.submit(spec(1)).first;
  const auto failed = s.submit(spec(2)).first;
  {
    const auto c = *s.claim("h", self(), kLease);
    ASSERT_TRUE(s.complete(done, c.token, c.attempt_id, {}));
    const auto d = *s.claim("h", self(), kLease);
    ASSERT_TRUE(s.fail(failed, d.token, d.attempt_id, "diverged", true, 3));
  }
  for (const auto& [id, state] :
       {std::pair{done, TaskState::Done}, std::pair{failed, TaskState::Failed}}) {
    TaskSpec again = spec(s.task(id)->seed, "{\"changed\": true}");
    again.q = 9.0;
    EXPECT_EQ(s.submit(again), std::make_pair(id, false));
    const Task t = *s.task(id);
    EXPECT_EQ(t.state, state);
    EXPECT_EQ(t.q, 2.0);
    EXPECT_EQ(t.params_json, "{}");
  }
  EXPECT_EQ(s.tasks({}).size(), 2u);
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
}

TEST_F(QueueTest, AFinishedLeaseFencesEveryLaterWrite) {
  Store s = open();
  const auto id = s.submit(spec(1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ResultRow first;
  first.values = {{"mu", 0.25}};
  ASSERT_TRUE(s.complete(id, c.token, c.attempt_id, first));
  ResultRow second;
  second.values = {{"mu", 0.5}};
  EXPECT_FALSE(s.complete(id, c.token, c.attempt_id, second));
  EXPECT_FALSE(s.fail(id, c.token, c.attempt_id, "late", true, 3));
  EXPECT_FALSE(s.release(id, c.token, c.attempt_id));
  EXPECT_FALSE(s.heartbeat(id, c.token, 1.0, "", kLease));
  now_ += 10 * kLease;  // a done task is never runnable, however late
  EXPECT_FALSE(s.claim("h", self(), kLease).has_value());
  EXPECT_EQ(s.task(id)->state, TaskState::Done);
  EXPECT_EQ(s.results({}).at(0).value("mu"), 0.25);
  EXPECT_EQ(s.attempts(id).size(), 1u);
}

// The fence is the token, not the clock: a holder whose lease expired but
// was not taken yet still writes, and its heartbeat renews the lease.
TEST_F(QueueTest, AnExpiredLeaseNobodyTookIsStillTheHolders) {
  Store s = open();
  const auto id = s.submit(spec(1)).first;
  const auto c = *s.claim("h", self(), kLease);
  now_ = kT0 + 2 * kLease;
  ASSERT_TRUE(s.heartbeat(id, c.token, 0.5, "late", kLease));
  EXPECT_DOUBLE_EQ(s.task(id)->lease_expiry, now_ + kLease);
  EXPECT_FALSE(s.claim("other", self(), kLease).has_value());
  EXPECT_TRUE(s.complete(id, c.token, c.attempt_id, {}));
}

// A lease is lost once the clock is past its expiry: at the expiry itself it
// still holds.
TEST_F(QueueTest, ALeaseExpiresAfterItsLastSecond) {
  Store s = open();
  s.submit(spec(1));
  const auto c = *s.claim("h", self(), kLease);
  now_ = c.task.lease_expiry;
  EXPECT_FALSE(s.claim("other", self(), kLease).has_value());
  now_ = c.task.lease_expiry + 1e-3;
  const auto d = s.claim("other", self(), kLease);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->task.attempts, 2);
}

// With max_attempts, a task whose worker died on every attempt is failed by
// the claim that finds it lost, which goes on to the next runnable task.
TEST_F(QueueTest, AClaimFailsACrashLoopAndTakesTheNextTask) {
  constexpr int kMax = 2;
  Store s = open();
  const auto loop = s.submit(spec(1)).first;
  for (int k = 1; k <= kMax; ++k) {
    const auto c = s.claim("node", self(), kLease, kMax);
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->task.id, loop);
    EXPECT_EQ(c->task.attempts, k);
    now_ += 2 * kLease;  // the worker died: its lease runs out
  }
  const auto next = s.submit(spec(2)).first;
  std::vector<std::int64_t> crashed;
  const auto c = s.claim("node", self(), kLease, kMax, &crashed);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->task.id, next);
  EXPECT_EQ(crashed, std::vector<std::int64_t>{loop});
  const Task t = *s.task(loop);
  EXPECT_EQ(t.state, TaskState::Failed);
  EXPECT_EQ(t.attempts, kMax);
  EXPECT_NE(t.last_error.find("worker died " + std::to_string(kMax) + " time(s)"),
            std::string::npos)
      << t.last_error;
  EXPECT_NE(t.last_error.find("--max-attempts " + std::to_string(kMax)), std::string::npos);
  for (const auto& a : s.attempts(loop)) EXPECT_EQ(a.outcome, "lost");
  // Without max_attempts the same task would have been taken again.
  EXPECT_EQ(s.retry({}), 1);
  EXPECT_EQ(s.task(loop)->attempts, 0);
}

TEST_F(QueueTest, ARequeuedTaskResumesFromItsCheckpoint) {
  Store s = open();
  const auto id = s.submit(spec(1)).first;
  const auto c = *s.claim("h", self(), kLease);
  ASSERT_TRUE(s.record_checkpoint(id, c.token, "ck.h5", 1234));
  ASSERT_TRUE(s.fail(id, c.token, c.attempt_id, "node lost", false, 3));
  ASSERT_EQ(s.task(id)->state, TaskState::Queued);
  const auto again = *s.claim("h", self(), kLease);
  EXPECT_EQ(again.task.id, id);
  EXPECT_EQ(again.task.checkpoint_path, "ck.h5");
  EXPECT_EQ(s.attempts(id).back().resumed_from_step, 1234);
}

TEST_F(QueueTest, BadClaimAndFailArgumentsAreRefused) {
  Store s = open();
  const auto id = s.submit(spec(1)).first;
  EXPECT_THROW(s.claim("", self(), kLease), StoreError);
  EXPECT_THROW(s.claim("h", self(), 0.0), StoreError);
  EXPECT_THROW(s.claim("h", self(), -kLease), StoreError);
  EXPECT_EQ(s.task(id)->state, TaskState::Queued);
  const auto c = *s.claim("h", self(), kLease);
  EXPECT_THROW(s.fail(id, c.token, c.attempt_id, "x", false, 0), StoreError);
  EXPECT_THROW(s.heartbeat(id, c.token, 0.0, "", 0.0), StoreError);
  EXPECT_EQ(s.task(id)->state, TaskState::Running);
  EXPECT_TRUE(s.fail(id, c.token, c.attempt_id, "x", false, 1));
  EXPECT_EQ(s.task(id)->state, TaskState::Failed);  // 1 attempt of 1 spent
}

}  // namespace
}  // namespace rodflow::db
