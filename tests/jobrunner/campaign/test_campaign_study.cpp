// Campaign files: the TOML subset reader (jobrunner/io/toml_reader.hpp), the
// campaign file read into a study (jobrunner/cli/campaign_file.hpp: a block
// gives the tasks of the `submit` it spells) and the study's planning
// (jobrunner/campaign/study.hpp: passes, the wall time on N workers), on
// real files in a fresh temporary directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "campaign/study.hpp"
#include "cli/campaign_file.hpp"
#include "io/params_codec.hpp"
#include "io/toml_reader.hpp"

namespace rodflow::jobrunner {
namespace {

namespace fs = std::filesystem;

TEST(TomlReader, ReadsTablesArraysOfTablesAndValues) {
  const std::string text =
      "# a comment\n"
      "name = \"a \\\"b\\\"\"  # after a value\n"
      "path = 'C:\\raw'\n"
      "[defaults]\n"
      "n = 500\n"
      "x = -2.5e-3\n"
      "on = true\n"
      "list = [\n  1, 1.05,  # two\n  2,\n]\n"
      "[[pass]]\n"
      "name = \"one\"\n"
      "[[pass.block]]\n"
      "q = [1]\n"
      "[[pass.block]]\n"
      "q = [2]\n"
      "[[pass]]\n"
      "name = \"two\"\n";
  const TomlValue root = parse_toml(text, "f.toml");
  EXPECT_EQ(root.find("name")->text, "a \"b\"");
  EXPECT_EQ(root.find("path")->text, "C:\\raw");
  const TomlValue& d = *root.find("defaults");
  EXPECT_EQ(d.find("n")->kind, TomlValue::Kind::Integer);
  EXPECT_EQ(d.find("n")->number, 500.0);
  EXPECT_EQ(d.find("x")->kind, TomlValue::Kind::Float);
  EXPECT_EQ(d.find("x")->number, -2.5e-3);
  EXPECT_EQ(d.find("x")->text, "-2.5e-3");
  EXPECT_EQ(d.find("on")->text, "true");
  const TomlValue& list = *d.find("list");
  ASSERT_EQ(list.items.size(), 3u);
  EXPECT_EQ(list.items[1].number, 1.05);
  EXPECT_EQ(list.line, 8);
  const TomlValue& passes = *root.find("pass");
  ASSERT_EQ(passes.kind, TomlValue::Kind::TableArray);
  ASSERT_EQ(passes.items.size(), 2u);
  const TomlValue& blocks = *passes.items[0].find("block");
  ASSERT_EQ(blocks.items.size(), 2u);
  EXPECT_EQ(blocks.items[1].find("q")->items[0].number, 2.0);
  EXPECT_EQ(blocks.items[1].line, 16);
  EXPECT_EQ(passes.items[1].find("block"), nullptr);
  EXPECT_EQ(passes.items[1].find("name")->text, "two");
}

// The message of parse_toml(text), or "" when it parses.
std::string toml_error(const std::string& text) {
  try {
    parse_toml(text, "f.toml");
  } catch (const TomlError& e) {
    return e.what();
  }
  return "";
}

TEST(TomlReader, RefusesWhatItDoesNotReadWithTheLine) {
  EXPECT_EQ(toml_error("a = 1\nb = [1, 2\n"), "f.toml:3: the array is not closed by ]");
  EXPECT_NE(toml_error("a = 1\na = 2\n").find("f.toml:2: key 'a' is given twice (first on line 1)"),
            std::string::npos);
  EXPECT_NE(toml_error("a.b = 1\n").find("f.toml:1: dotted key"), std::string::npos);
  EXPECT_NE(toml_error("a = {b = 1}\n").find("inline tables"), std::string::npos);
  EXPECT_NE(toml_error("a = 1979-05-27\n").find("'1979-05-27' is not a value"), std::string::npos);
  EXPECT_NE(toml_error("a = inf\n").find("'inf' is not a value"), std::string::npos);
  EXPECT_NE(toml_error("a = \"open\n").find("f.toml:1: the string is not closed"),
            std::string::npos);
  EXPECT_NE(toml_error("[t]\nx = 1\n[t]\n").find("f.toml:3: [t] is defined twice"),
            std::string::npos);
  EXPECT_NE(toml_error("a = 1 b = 2\n").find("f.toml:1: unexpected 'b'"), std::string::npos);
  EXPECT_NE(toml_error(std::string("a = 1\0", 6)).find("not a text file"), std::string::npos);
}

TEST(WallSeconds, ListSchedulingOfChains) {
  // Four independent tasks of 1 s on 2 workers: 2 s; on 1 worker: their sum.
  EXPECT_EQ(wall_seconds({1, 1, 1, 1}, {-1, -1, -1, -1}, 2), 2.0);
  EXPECT_EQ(wall_seconds({1, 1, 1, 1}, {-1, -1, -1, -1}, 1), 4.0);
  // A chain runs one task after the other, whatever the workers.
  EXPECT_EQ(wall_seconds({1, 1, 1}, {-1, 0, 1}, 2), 3.0);
  // A chain of 2 + 2 and two tasks of 1: the second worker runs both
  // singles while the chain waits, so the chain's 4 s is the wall time
  // (lower bound max(total / workers, longest chain) = max(3, 4)).
  EXPECT_EQ(wall_seconds({2, 2, 1, 1}, {-1, 0, -1, -1}, 2), 4.0);
  EXPECT_EQ(wall_seconds({}, {}, 3), 0.0);
}

class CampaignFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rodflow_study_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& text) {
    std::string path = (dir_ / "study.toml").string();
    std::ofstream(path) << text;
    return path;
  }
  fs::path dir_;
};

const char* kStudy =
    "name = \"s\"\n"
    "data = \"sub/data.csv\"\n"
    "[defaults]\n"
    "particles = 150\n"
    "strain-average = 2\n"
    "strain-max = 40\n"
    "target-error = 0.003\n"
    "warm-start = true\n"
    "dissipation-map = true\n"
    "[[pass]]\n"
    "name = \"a\"\n"
    "[[pass.block]]\n"
    "q = [1, 2]\n"
    "log10-inertial = [-1, -1.5]\n"
    "dissipation-map = false\n"
    "[[pass]]\n"
    "name = \"b\"\n"
    "optional = true\n"
    "[[pass.block]]\n"
    "q = 2\n"
    "seeds = [2, 3]\n"
    "log10-inertial-range = [-1, -2, 3]\n"
    "strain-max = 120\n"
    "strain-max-warm = 40\n";

TEST_F(CampaignFileTest, ABlockGivesTheTasksOfItsSubmit) {
  const Study s = read_campaign_file(write(kStudy));
  EXPECT_EQ(s.name, "s");
  EXPECT_EQ(s.data, (dir_ / "sub/data.csv").string());  // relative to the campaign file
  ASSERT_EQ(s.passes.size(), 2u);
  EXPECT_TRUE(s.passes[1].optional);

  // Pass a, as `submit --particles 150 --strain-average 2 --strain-max 40
  // --target-error 0.003 --warm-start --q 1,2 --log10-inertial=-1,-1.5`
  // (the block's dissipation-map = false over the defaults' true).
  SubmitRequest a;
  a.base.particles = 150;
  a.base.strain_average = 2;
  a.base.strain_max = 40;
  a.base.target_error = 0.003;
  a.q = {1, 2};
  a.inertial = {std::pow(10.0, -1), std::pow(10.0, -1.5)};
  a.seeds = {1};
  a.warm_start = true;
  // Pass b: seeds 2, 3, I = 10^-1, 10^-1.5, 10^-2, strain-max 120 with 40
  // for the chained tasks, the defaults' dissipation map.
  SubmitRequest b = a;
  b.base.strain_max = 120;
  b.base.dissipation_map = DissipationMapMode::On;
  b.q = {2};
  b.seeds = {2, 3};
  b.inertial = {std::pow(10.0, -1), std::pow(10.0, -1.5), std::pow(10.0, -2)};
  b.strain_max_warm = 40;

  std::vector<std::string> want;
  for (const auto* r : {&a, &b})
    for (const auto& t : expand_submission(*r)) want.push_back(params_hash(t.p));
  std::vector<std::string> got;
  const auto tasks = study_tasks(s, selected_passes(s, {"all"}));
  for (const auto& t : tasks) got.push_back(t.hash);
  EXPECT_EQ(got, want);
  // Chains: the second task of each (Q, seed) starts from the first.
  ASSERT_EQ(tasks.size(), 10u);
  EXPECT_EQ(tasks[0].parent, -1);
  EXPECT_EQ(tasks[1].parent, 0);
  EXPECT_EQ(tasks[5].parent, 4);
  EXPECT_EQ(tasks[6].parent, 5);
  EXPECT_EQ(tasks[6].p.strain_max, 40.0);
  EXPECT_EQ(tasks[4].p.strain_max, 120.0);
  // A repair reruns the fresh form: no warm start, the block's strain_max.
  EXPECT_EQ(tasks[6].fresh.strain_equilibrate, RunParams{}.strain_equilibrate);
}

TEST_F(CampaignFileTest, OptionalPassesOnlyWhenNamed) {
  const Study s = read_campaign_file(write(kStudy));
  EXPECT_EQ(selected_passes(s, {}), (std::vector<std::size_t>{0}));
  EXPECT_EQ(selected_passes(s, {"all"}), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(selected_passes(s, {"b", "a"}), (std::vector<std::size_t>{0, 1}));
  try {
    selected_passes(s, {"c"});
    FAIL() << "an unknown pass was accepted";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("'c' is not a pass"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("its passes: a, b (or all)"), std::string::npos);
  }
}

TEST_F(CampaignFileTest, BadValuesNameTheFileTheKeyTheValueAndWhatIsAllowed) {
  const auto message = [&](const std::string& text) {
    try {
      read_campaign_file(write(text));
    } catch (const ParameterError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = "name = \"s\"\n[[pass]]\nname = \"a\"\n[[pass.block]]\nq = [1]\n";
  std::string m = message(head + "inertial = [0.1]\nparticles = 0\n");
  EXPECT_NE(m.find("study.toml', line 7, pass 'a' block 1: key 'particles' = 0: allowed"),
            std::string::npos)
      << m;
  m = message(head + "inertial = [0.1]\ntarget-quantity = \"nu\"\n");
  EXPECT_NE(m.find("key 'target-quantity' = \"nu\": allowed mu, n1"), std::string::npos) << m;
  m = message(head + "inertial = [0.1, \"x\"]\n");
  EXPECT_NE(m.find("key 'inertial' = [0.1, \"x\"]: allowed a number or a list of numbers"),
            std::string::npos)
      << m;
  m = message(head + "inertial = [0.1]\nlog10-inertial = [-1]\n");
  EXPECT_NE(m.find("one of inertial, log10-inertial, log10-inertial-range"), std::string::npos)
      << m;
  m = message(head + "inertial = [0.1]\nseeds = [-1]\n");
  EXPECT_NE(m.find("key 'seeds' = [-1]: allowed integers >= 0"), std::string::npos) << m;
  m = message(head + "inertial = [0.1]\nstrain-max-warm = 30\n");
  EXPECT_NE(m.find("strain-max-warm"), std::string::npos) << m;
  EXPECT_NE(m.find("needs --warm-start"), std::string::npos) << m;
}

}  // namespace
}  // namespace rodflow::jobrunner
