// The queue's operations on the store (jobrunner/campaign/queue.hpp): a
// submission expands to every (Q, I, seed, mu_p) once, each a valid task
// with its own hash, warm-start chains running down in I; queueing it again
// adds nothing; `results` prints every done task, in a CSV whose rows have
// the header's fields and in JSON, with the stored values. Real databases
// in a fresh temporary directory.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "campaign/queue.hpp"
#include "campaign/vocabulary.hpp"
#include "io/campaign_data.hpp"
#include "io/params_codec.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::jobrunner {
namespace {

SubmitRequest request() {
  SubmitRequest r;
  r.base.particles = 500;
  r.q = {1.0, 2.0};
  r.inertial = {1e-3, 1e-2, 3e-3};  // any order
  r.seeds = {1, 2};
  return r;
}

TEST(QueueSubmission, ExpandsToEveryCombinationOnceEachValid) {
  SubmitRequest r = request();
  r.friction = {0.0, 0.5};
  const auto plan = expand_submission(r);
  ASSERT_EQ(plan.size(), r.q.size() * r.inertial.size() * r.seeds.size() * r.friction.size());
  std::set<std::tuple<double, double, std::uint64_t, double>> points;
  std::set<std::string> hashes;
  for (const auto& t : plan) {
    EXPECT_NO_THROW(validate(t.p));
    EXPECT_TRUE(points.insert({t.p.q, t.p.inertial, t.p.seed, t.p.friction}).second);
    EXPECT_TRUE(hashes.insert(params_hash(t.p)).second);
    EXPECT_FALSE(t.has_parent);  // no --warm-start
    EXPECT_EQ(t.p.particles, r.base.particles);
  }
}

// With --warm-start each (Q, seed) is one chain from the highest I down:
// its first task fresh, every later one after the task before it.
TEST(QueueSubmission, WarmStartChainsRunDownInI) {
  SubmitRequest r = request();
  r.warm_start = true;
  const auto plan = expand_submission(r);
  ASSERT_EQ(plan.size(), r.q.size() * r.inertial.size() * r.seeds.size());
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const auto& t = plan[k];
    const bool first = k == 0 || plan[k - 1].p.q != t.p.q || plan[k - 1].p.seed != t.p.seed;
    EXPECT_EQ(t.has_parent, !first) << k;
    if (first) {
      EXPECT_EQ(t.p.inertial, 1e-2) << k;
    } else {
      EXPECT_LT(t.p.inertial, plan[k - 1].p.inertial) << k;
      EXPECT_EQ(t.p.strain_equilibrate, r.strain_equilibrate_warm) << k;
    }
  }
}

TEST(QueueSubmission, QueueingTheSameSubmissionAgainAddsNothing) {
  support::TempDir dir("rodflow_campaign_queue_");
  db::Store store = open_store(dir / "q.db");
  SubmitRequest r = request();
  r.warm_start = true;
  const auto plan = expand_submission(r);
  const int n = static_cast<int>(plan.size());
  EXPECT_EQ(queue_tasks(store, plan, false), std::make_pair(n, 0));
  EXPECT_EQ(queue_tasks(store, plan, false), std::make_pair(0, n));
  const auto tasks = store.tasks({});
  ASSERT_EQ(tasks.size(), plan.size());
  for (std::size_t k = 0; k < plan.size(); ++k) {
    EXPECT_EQ(tasks[k].hash, params_hash(plan[k].p));
    EXPECT_EQ(tasks[k].params_json, to_json(plan[k].p));
    EXPECT_EQ(tasks[k].parent_id.has_value(), plan[k].has_parent);
    if (plan[k].has_parent) {
      EXPECT_EQ(*tasks[k].parent_id, tasks[k - 1].id);
    }
  }
}

class QueueResults : public ::testing::Test {
 protected:
  void SetUp() override {
    db::Store store = open_store(db_);
    const auto plan = expand_submission(request());
    queue_tasks(store, plan, false);
    for (int k = 0; k < 3; ++k) {
      const auto c = *store.claim("h", 1, 60.0);
      db::ResultRow r;
      r.values = {{"mu", 0.1 + 0.01 * k}, {"mu_err", 1e-3}, {"phi", 0.6 - 0.01 * k}};
      r.text = {{"errors_not_converged", "mu,phi"}};
      ASSERT_TRUE(store.complete(c.task.id, c.token, c.attempt_id, r));
    }
    expect_ = store.results({});
  }
  std::string print(const std::string& format) {
    QueryOptions o;
    o.db = db_;
    o.format = format;
    ::testing::internal::CaptureStdout();
    results(o);
    std::fflush(stdout);
    return ::testing::internal::GetCapturedStdout();
  }
  support::TempDir dir_{"rodflow_campaign_results_"};
  std::string db_ = dir_ / "r.db";
  std::vector<db::Store::ResultRecord> expect_;
};

TEST_F(QueueResults, JsonHoldsEveryDoneTaskWithItsValues) {
  const auto j = nlohmann::json::parse(print("json"));
  ASSERT_EQ(j.size(), expect_.size());
  for (std::size_t k = 0; k < expect_.size(); ++k) {
    EXPECT_EQ(j[k].at("task_id").get<long long>(), expect_[k].task_id);
    EXPECT_EQ(j[k].at("mu").get<double>(), expect_[k].value("mu"));
    EXPECT_EQ(j[k].at("phi").get<double>(), expect_[k].value("phi"));
  }
}

// (Once one field short: the friction column was never written.)
TEST_F(QueueResults, CsvRowsHaveTheHeadersFieldsAndTheStoredValues) {
  const auto rows = parse_csv(print("csv"));
  ASSERT_EQ(rows.size(), expect_.size() + 1);
  const auto& header = rows[0];
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < header.size(); ++k) col[header[k]] = k;
  for (std::size_t k = 0; k < expect_.size(); ++k) {
    const auto& row = rows[k + 1];
    ASSERT_EQ(row.size(), header.size()) << "row " << k + 1;
    EXPECT_EQ(row[col.at("task_id")], std::to_string(expect_[k].task_id));
    EXPECT_EQ(std::stod(row[col.at("mu")]), expect_[k].value("mu"));
    EXPECT_EQ(row[col.at("errors_not_converged")], "mu,phi");
    EXPECT_EQ(std::stod(row[col.at("friction")]), expect_[k].friction);
  }
}

}  // namespace
}  // namespace rodflow::jobrunner
