// The vocabulary as the job runner declares it to the store
// (jobrunner/campaign/vocabulary.hpp): the quantities' columns follow the
// engine's table (observe/quantities.hpp) entry for entry, the results
// columns are each quantity's mean and error then the run's bookkeeping,
// with no name twice, a database opened by open_store holds exactly that,
// and errors_not_converged lists name whole quantities only.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "campaign/vocabulary.hpp"
#include "observe/quantities.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::jobrunner {
namespace {

using observe::kQuantities;

TEST(Vocabulary, QuantityColumnsAreTheEnginesTableInItsOrder) {
  const auto columns = quantity_columns();
  ASSERT_EQ(columns.size(), kQuantities.size());
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const auto& q = kQuantities[k];
    const auto& c = columns[k];
    EXPECT_EQ(c.name, q.name);
    EXPECT_EQ(c.column, q.column);
    EXPECT_EQ(c.unit, q.unit);
    EXPECT_EQ(c.symbol, q.symbol);
    EXPECT_EQ(c.meaning, q.meaning);
    EXPECT_EQ(c.target, q.target) << q.name;
    EXPECT_EQ(c.fit == "none", q.fit == observe::QuasiStaticFit::None) << q.name;
    EXPECT_EQ(c.applies == "all", q.applies == observe::Applies::All) << q.name;
  }
}

// Each quantity with a column gives <column>, <column>_err, in table order,
// then db::run_value_columns(); no name twice (an SQL column cannot be).
TEST(Vocabulary, ResultColumnsAreEachQuantitysMeanAndErrorThenTheRunColumns) {
  std::vector<std::string> expect;
  for (const auto& q : kQuantities) {
    if (q.column.empty()) continue;
    expect.emplace_back(q.column);
    expect.push_back(std::string(q.column) + "_err");
  }
  for (const auto c : db::run_value_columns()) expect.emplace_back(c);
  const auto got = result_value_columns();
  EXPECT_EQ(got, expect);
  std::set<std::string> unique(got.begin(), got.end());
  EXPECT_EQ(unique.size(), got.size());
  for (const auto t : db::result_text_columns())
    EXPECT_EQ(unique.count(std::string(t)), 0u) << t << " is a text and a number column";
}

TEST(Vocabulary, ADatabaseOpenedByOpenStoreHoldsTheVocabulary) {
  support::TempDir dir("rodflow_vocabulary_");
  const std::string path = dir / "v.db";
  for (int open = 0; open < 2; ++open) {  // created, then opened again
    SCOPED_TRACE(open ? "reopened" : "created");
    db::Store store = open_store(path);
    EXPECT_EQ(store.quantities(), quantity_columns());
    const auto& have = store.result_value_columns();
    const std::set<std::string> columns(have.begin(), have.end());
    EXPECT_EQ(columns.size(), have.size());
    for (const auto& c : result_value_columns()) EXPECT_EQ(columns.count(c), 1u) << c;
  }
}

// A list names a quantity only whole: "mu" is not in "mu_t" nor in "n1,mu_w".
TEST(Vocabulary, ErrorNotConvergedNamesExactlyTheListedQuantities) {
  for (const auto& a : kQuantities)
    for (const auto& b : kQuantities)
      EXPECT_EQ(error_not_converged(std::string(a.name), std::string(b.name)), a.name == b.name)
          << "list " << a.name << ", name " << b.name;
  // Every third quantity, comma separated as exec/result_row.cpp writes it.
  std::string list;
  std::set<std::string_view> listed;
  for (std::size_t k = 0; k < kQuantities.size(); k += 3) {
    list += (list.empty() ? "" : ",") + std::string(kQuantities[k].name);
    listed.insert(kQuantities[k].name);
  }
  for (const auto& q : kQuantities) {
    EXPECT_EQ(error_not_converged(list, std::string(q.name)), listed.count(q.name) == 1) << q.name;
    EXPECT_FALSE(error_not_converged("none", std::string(q.name))) << q.name;
    EXPECT_FALSE(error_not_converged("", std::string(q.name))) << q.name;
  }
}

}  // namespace
}  // namespace rodflow::jobrunner
