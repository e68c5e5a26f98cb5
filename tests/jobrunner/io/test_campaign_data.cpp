// The exported-results CSV (jobrunner/io/campaign_data.hpp): RFC 4180
// fields round-trip through csv_field and parse_csv whatever they hold, and
// done tasks written by results_csv read back by read_results_csv as the
// same tasks (parameters, task hash, warm-start parent) and the same
// results, bit for bit; imported into another database and exported again,
// the file is the same. Real databases in a fresh temporary directory.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "campaign/vocabulary.hpp"
#include "io/campaign_data.hpp"
#include "io/params_codec.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::jobrunner {
namespace {

TEST(CampaignCsv, FieldsRoundTripThroughQuoting) {
  const std::vector<std::string> fields = {"plain",      "a,b", "say \"hi\"",
                                           "two\nlines", "",    "{\"q\": 2}"};
  std::string line;
  for (std::size_t k = 0; k < fields.size(); ++k) line += (k ? "," : "") + csv_field(fields[k]);
  const std::string text = "h1,h2,h3,h4,h5,h6\n" + line + "\r\n";
  const auto rows = parse_csv(text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], fields);
}

// A last line without its line end was cut, even where its fields look
// complete (the last field, a time stamp, cut short).
TEST(CampaignCsv, ALastLineWithoutLineEndIsRefused) {
  EXPECT_EQ(parse_csv("a,b\n1,2\n").size(), 2u);
  try {
    parse_csv("a,b\n1,2\n3,2026-12-1");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3 has no end of line"), std::string::npos)
        << e.what();
  }
}

TEST(CampaignCsv, ATruncatedQuotedFieldIsAnErrorNamingItsLine) {
  try {
    parse_csv("a,b\n1,\"{\"\"q\"\": 2\n");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

// Random fields from the characters that need quoting and some that do not,
// rows of two or more fields (a line of one empty field is an empty line).
TEST(CampaignCsv, AnyFieldRoundTrips) {
  const std::string alphabet[] = {"a", "1", " ", ",", "\"", "\n", "\r", "\r\n", "\xc3\xa9", "{"};
  std::mt19937 rng(2024);
  std::vector<std::vector<std::string>> rows;
  std::string text;
  for (int r = 0; r < 200; ++r) {
    std::vector<std::string> row(2 + rng() % 4);
    for (auto& field : row)
      for (unsigned k = rng() % 7; k > 0; --k) field += alphabet[rng() % std::size(alphabet)];
    for (std::size_t k = 0; k < row.size(); ++k) text += (k ? "," : "") + csv_field(row[k]);
    text += r % 2 ? "\n" : "\r\n";
    rows.push_back(row);
  }
  EXPECT_EQ(parse_csv(text), rows);
}

// Quoted exactly when it holds a comma, a quote or a line break; then every
// quote doubled, nothing else changed.
TEST(CampaignCsv, AFieldIsQuotedExactlyWhenItMustBe) {
  for (const std::string s : {"plain", "with space", "", "a,b", "say \"hi\"", "two\nlines", "cr\r",
                              "\"", "{\"q\": 2, \"seed\": 1}"}) {
    const bool must = s.find_first_of(",\"\r\n") != std::string::npos;
    const std::string f = csv_field(s);
    if (!must) {
      EXPECT_EQ(f, s);
      continue;
    }
    std::string doubled;
    for (char c : s) doubled += c == '"' ? std::string("\"\"") : std::string(1, c);
    EXPECT_EQ(f, "\"" + doubled + "\"") << s;
  }
}

class ResultsCsv : public ::testing::Test {
 protected:
  // A task of these parameters, done with `values` and `text`.
  std::int64_t done(db::Store& s, const RunParams& p, const db::ResultRow& r,
                    std::optional<std::int64_t> parent = std::nullopt) {
    const std::int64_t id = s.submit(spec(p, parent)).first;
    const auto c = s.claim("h", 1, 60.0);
    EXPECT_TRUE(c && c->task.id == id);
    EXPECT_TRUE(s.complete(id, c->token, c->attempt_id, r));
    return id;
  }
  static db::TaskSpec spec(const RunParams& p, std::optional<std::int64_t> parent = std::nullopt) {
    db::TaskSpec t;
    t.q = p.q;
    t.inertial = p.inertial;
    t.seed = p.seed;
    t.params_json = to_json(p);
    t.hash = params_hash(p);
    t.parent_id = parent;
    return t;
  }
  static RunParams params(double q, double inertial, std::uint64_t seed) {
    RunParams p;
    p.q = q;
    p.inertial = inertial;
    p.seed = seed;
    return p;
  }

  // Three done tasks (the third warm-starts from the first), one failed, one
  // queued; values that need all 17 digits, NULLs, text that needs quoting.
  void fill(db::Store& s) {
    db::ResultRow a;
    a.values = {{"mu", 0.1},
                {"mu_err", 1.0 / 3.0},
                {"phi", 0.58123456789012345},
                {"steps", 123456789.0},
                {"cpu_seconds", 1e-300}};
    a.text = {{"host", "node 1, rack \"A\"\nsecond line"},
              {"stop_reason", "strain, max"},
              {"git_hash", "abc123"},
              {"extra_json", "{\"note\": \"a, \\\"b\\\"\"}"}};
    db::ResultRow b;
    b.values = {{"mu", -2.5e17}, {"n1", 4.9406564584124654e-324}};  // the smallest subnormal
    const auto first = done(s, params(2.0, 1e-2, 1), a);
    done(s, params(1.0, 3.1622776601683794e-3, 0xfedcba9876543210ULL >> 1), b);
    done(s, params(2.0, 3.1622776601683794e-3, 1), a, first);
    const auto failed = s.submit(spec(params(3.0, 1e-2, 10))).first;  // not exported
    const auto c = *s.claim("h", 1, 60.0);
    EXPECT_EQ(c.task.id, failed);
    EXPECT_TRUE(s.fail(failed, c.token, c.attempt_id, "x", true, 1));
    s.submit(spec(params(3.0, 1e-2, 9)));  // queued: not exported
  }

  std::string write(const std::string& name, const std::string& text) {
    std::string path = dir_ / name;
    write_results_csv(path, text);
    return path;
  }

  support::TempDir dir_{"rodflow_results_csv_"};
};

TEST_F(ResultsCsv, ReadBackGivesEveryDoneTaskAndItsResultExactly) {
  db::Store s = open_store(dir_ / "a.db");
  fill(s);
  int count = 0;
  const std::string text = results_csv(s, &count);
  const auto rows = read_results_csv(write("a.csv", text), result_value_columns());
  const auto results = s.results({});
  ASSERT_EQ(count, 3);
  ASSERT_EQ(rows.size(), results.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    SCOPED_TRACE("row " + std::to_string(k));
    const db::Task t = *s.task(results[k].task_id);
    const ImportRow& r = rows[k];
    EXPECT_EQ(r.spec.q, t.q);
    EXPECT_EQ(r.spec.inertial, t.inertial);
    EXPECT_EQ(r.spec.seed, t.seed);
    EXPECT_EQ(r.spec.params_json, t.params_json);
    EXPECT_EQ(r.spec.hash, t.hash);
    EXPECT_EQ(r.spec.hash, params_hash(params_from_json(r.spec.params_json)));
    EXPECT_EQ(r.parent_hash, t.parent_id ? s.task(*t.parent_id)->hash : "");
    // Every number bit for bit, NULL as NULL.
    std::map<std::string, double> got;
    for (const auto& [name, v] : r.result.values) got[name] = v;
    for (const auto& [name, v] : results[k].values) {
      if (std::isnan(v)) {
        EXPECT_TRUE(!got.count(name) || std::isnan(got[name])) << name;
      } else {
        ASSERT_TRUE(got.count(name)) << name;
        EXPECT_EQ(std::signbit(got[name]), std::signbit(v)) << name;
        EXPECT_EQ(got[name], v) << name;
      }
    }
    std::map<std::string, std::string> text_got;
    for (const auto& [name, v] : r.result.text) text_got[name] = v;
    for (const auto& [name, v] : results[k].text) {
      if (name == "finished_at") {
        EXPECT_EQ(r.finished_at, v);
      } else if (!v.empty()) {
        EXPECT_EQ(text_got[name], v) << name;
      }
    }
  }
}

// Export, import into a fresh database, export again: the same file, so
// the hashes, the parents and every result survive the round trip.
TEST_F(ResultsCsv, ImportedAndExportedAgainTheFileIsTheSame) {
  std::string first;
  {
    db::Store s = open_store(dir_ / "a.db");
    fill(s);
    first = results_csv(s);
  }
  const auto rows = read_results_csv(write("a.csv", first), result_value_columns());
  db::Store t = open_store(dir_ / "b.db");
  for (auto r : rows) {
    if (!r.parent_hash.empty()) r.spec.parent_id = t.task_id_of_hash(r.parent_hash);
    EXPECT_EQ(t.import_done(r.spec, r.result, r.finished_at).second, db::ImportOutcome::Inserted);
  }
  EXPECT_EQ(results_csv(t), first);
  // Twice = once.
  for (const auto& r : rows)
    EXPECT_EQ(t.import_done(r.spec, r.result, r.finished_at).second,
              db::ImportOutcome::AlreadyDone);
  EXPECT_EQ(results_csv(t), first);
}

// A row whose parameters no longer give its hash is refused naming the file
// and the row.
TEST_F(ResultsCsv, AnEditedRowIsRefusedNamingItsRow) {
  db::Store s = open_store(dir_ / "a.db");
  fill(s);
  std::string text = results_csv(s);
  const auto at = text.find("\"\"seed\"\": 1,", text.find('\n'));
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 12, "\"\"seed\"\": 5,");
  const std::string path = write("edited.csv", text);
  try {
    read_results_csv(path, result_value_columns());
    ADD_FAILURE() << "an edited row was accepted";
  } catch (const ParameterError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'" + path + "' row 2"), std::string::npos) << m;
    EXPECT_NE(m.find("does not match its parameters"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace rodflow::jobrunner
