// `rodflow slurm submit` (jobrunner/exec/slurm.hpp) without a cluster: a
// stand-in `sbatch` first on PATH records its arguments and answers job ids,
// so that the array scripts, the task lists and the store's hand-over are
// checked on real files in a fresh temporary directory.
//
// The array script is read the way its two readers read it: its #SBATCH
// lines split into arguments by sbatch's rules (sbatch(1): white space
// separates, quotes and backslashes escape, an unescaped '#' starts a
// comment), and its shell part run by bash with `exec` replaced by a
// function that prints its arguments, so the worker's command line is the
// argv rodflow would get on the node.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "campaign/vocabulary.hpp"
#include "exec/process.hpp"
#include "exec/slurm.hpp"
#include "io/campaign_files.hpp"
#include "io/json_writer.hpp"
#include "io/params_codec.hpp"
#include "support/temp_dir.hpp"

namespace rodflow::jobrunner {
namespace {

namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The arguments of one #SBATCH line as sbatch reads them.
std::vector<std::string> sbatch_arguments(const std::string& rest) {
  std::vector<std::string> out;
  std::size_t i = 0;
  for (;;) {
    while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t')) ++i;
    if (i == rest.size() || rest[i] == '#') return out;
    std::string arg;
    char quote = 0;
    for (; i < rest.size(); ++i) {
      const char c = rest[i];
      if (c == '\\' && i + 1 < rest.size()) {
        arg += rest[++i];
      } else if (quote) {
        if (c == quote) {
          quote = 0;
        } else {
          arg += c;
        }
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == ' ' || c == '\t' || c == '#') {
        break;
      } else {
        arg += c;
      }
    }
    out.push_back(arg);
  }
}

// Every #SBATCH line's arguments, in order.
std::vector<std::vector<std::string>> directives(const std::string& script) {
  std::vector<std::vector<std::string>> out;
  for (const auto& line : lines_of(script))
    if (line.rfind("#SBATCH", 0) == 0) out.push_back(sbatch_arguments(line.substr(7)));
  return out;
}

// option -> value of the directives that are one argument each.
std::map<std::string, std::string> options_of(const std::string& script) {
  std::map<std::string, std::string> out;
  for (const auto& args : directives(script)) {
    if (args.size() != 1) continue;
    const auto eq = args[0].find('=');
    out[args[0].substr(0, eq)] = eq == std::string::npos ? "" : args[0].substr(eq + 1);
  }
  return out;
}

// The argv the script's `exec` gets as array element `index`.
std::vector<std::string> worker_argv(const std::string& script, int index) {
  const ProcessResult r = run_process({"env", "SLURM_ARRAY_TASK_ID=" + std::to_string(index),
                                       "SLURM_ARRAY_JOB_ID=7", "SLURM_JOB_ID=8", "bash", "-c",
                                       "exec() { printf '%s\\0' \"$@\"; }; . \"$0\"", script});
  EXPECT_TRUE(r.started && r.status == 0) << r.error << r.err;
  // First the element's line of the log, then the arguments.
  const auto nl = r.out.find('\n');
  EXPECT_NE(nl, std::string::npos) << r.out;
  EXPECT_EQ(r.out.rfind("rodflow element 7_" + std::to_string(index) + " ", 0), 0u) << r.out;
  std::vector<std::string> argv;
  std::string arg;
  for (std::size_t i = nl + 1; i < r.out.size(); ++i) {
    if (r.out[i] == '\0') {
      argv.push_back(arg);
      arg.clear();
    } else {
      arg += r.out[i];
    }
  }
  EXPECT_TRUE(arg.empty()) << "unterminated argument " << arg;
  return argv;
}

class SlurmSubmit : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = dir_ / "bin";
    fs::create_directories(bin_);
    const std::string sbatch = bin_ + "/sbatch";
    std::ofstream(sbatch)
        << "#!/bin/bash\n"
           "# Records its arguments; answers job ids 100, 101, ...\n"
           "d=\"$(dirname \"$0\")\"\n"
           "n=$(cat \"$d/next\" 2>/dev/null || echo 100)\n"
           "echo $((n + 1)) > \"$d/next\"\n"
           "printf '%s\\n' \"$*\" >> \"$d/calls\"\n"
           "if [ -e \"$d/fail\" ]; then echo 'sbatch: error: no' >&2; exit 1; fi\n"
           "echo \"$n\"\n";
    fs::permissions(sbatch, fs::perms::owner_all);
    const char* path = std::getenv("PATH");
    old_path_ = path ? path : "";
    ::setenv("PATH", (bin_ + ":" + old_path_).c_str(), 1);
    db_ = dir_ / (name_ + ".db");
    campaign_ = dir_ / name_;
  }
  void TearDown() override { ::setenv("PATH", old_path_.c_str(), 1); }

  // Queued tasks of distinct seeds, with valid parameters and hashes.
  std::vector<std::int64_t> submit(int n, std::optional<std::int64_t> parent = std::nullopt) {
    db::Store store = open_store(db_);
    std::vector<std::int64_t> ids;
    for (int k = 0; k < n; ++k) {
      RunParams p;
      p.q = 2.0;
      p.seed = next_seed_++;
      db::TaskSpec s;
      s.q = p.q;
      s.inertial = p.inertial;
      s.seed = p.seed;
      s.params_json = to_json(p);
      s.hash = params_hash(p);
      s.parent_id = parent;
      ids.push_back(store.submit(s).first);
    }
    return ids;
  }

  SlurmSubmitOptions options() const {
    SlurmSubmitOptions o;
    o.db = db_;
    o.dir = campaign_;
    o.max_array_size = 1000;  // no scontrol
    return o;
  }

  // slurm_submit, its output kept out of the test log.
  void run(const SlurmSubmitOptions& o) {
    ::testing::internal::CaptureStdout();
    try {
      slurm_submit(o);
    } catch (...) {
      std::fflush(stdout);
      output_ = ::testing::internal::GetCapturedStdout();
      throw;
    }
    std::fflush(stdout);
    output_ = ::testing::internal::GetCapturedStdout();
  }

  std::string script(int array) const {
    return read_file(campaign_ + "/arrays/" + std::to_string(array) + ".sh");
  }

  support::TempDir dir_{"rodflow_slurm_"};
  std::string name_ = "camp";  // of the campaign directory and the database
  std::string bin_, db_, campaign_, old_path_, output_;
  std::uint64_t next_seed_ = 1;
};

// The database, the campaign directory and so every task directory have a
// space and a quote in their names.
class SlurmSubmitOddPaths : public SlurmSubmit {
 protected:
  SlurmSubmitOddPaths() { name_ = "camp dir 'q'"; }
};

std::string self_exe() { return fs::read_symlink("/proc/self/exe").string(); }

TEST_F(SlurmSubmit, DirectivesFollowTheOptions) {
  const auto ids = submit(3);
  SlurmSubmitOptions o = options();
  o.max_parallel = 2;
  o.cpus_per_task = 4;
  o.partition = "short";
  o.time = "01:30:00";
  o.grace_seconds = 120;
  o.sbatch_args = {"--mem=2G"};
  run(o);
  const std::string s = script(0);
  ASSERT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  for (const auto& args : directives(s))
    EXPECT_EQ(args.size(), 1u) << ::testing::PrintToString(args);
  const auto opt = options_of(s);
  EXPECT_EQ(opt.at("--job-name"), "rodflow-0");
  EXPECT_EQ(opt.at("--array"), "0-" + std::to_string(ids.size() - 1) + "%2");
  EXPECT_EQ(opt.at("--cpus-per-task"), "4");
  EXPECT_EQ(opt.at("--partition"), "short");
  EXPECT_EQ(opt.at("--time"), "01:30:00");
  EXPECT_EQ(opt.at("--signal"), "B:USR1@120");
  EXPECT_EQ(opt.at("--mem"), "2G");
  EXPECT_EQ(opt.count("--requeue"), 1u);
  EXPECT_EQ(opt.count("--dependency"), 0u);  // the first array waits for nothing
  EXPECT_EQ(opt.at("--output"), campaign_ + "/logs/0-%a.log");

  // sbatch got the script; its job id is recorded with the array and the tasks.
  EXPECT_EQ(read_file(bin_ + "/calls"), "--parsable " + campaign_ + "/arrays/0.sh\n");
  EXPECT_EQ(read_file(campaign_ + "/arrays/0.job"), "100\n");
  db::Store store = open_store(db_);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const db::Task t = *store.task(ids[k]);
    EXPECT_EQ(t.state, db::TaskState::Running);
    EXPECT_EQ(t.slurm_job, "100");
    EXPECT_EQ(t.slurm_index, static_cast<std::int64_t>(k));
    EXPECT_EQ(t.lease_owner, "slurm:100_" + std::to_string(k));
    EXPECT_EQ(t.task_dir, campaign_task_dir(campaign_, ids[k]));
  }
}

// The worker command line of element i: run-task with the options' numbers
// and the task directories of line i + 1 of the list, each one argument
// however odd its path.
TEST_F(SlurmSubmitOddPaths, EachElementRunsItsTaskDirectoriesWithTheOptionsNumbers) {
  const auto ids = submit(3);
  SlurmSubmitOptions o = options();
  o.cpus_per_task = 3;
  o.checkpoint_minutes = 2.5;
  o.heartbeat_seconds = 0.1;  // not a short decimal in binary: written to round-trip
  run(o);
  const std::string s = script(0);
  const auto list = lines_of(read_file(campaign_ + "/arrays/0.tasks"));
  ASSERT_EQ(list.size(), ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::string dir = campaign_task_dir(campaign_, ids[k]);
    EXPECT_EQ(list[k], dir);
    const std::vector<std::string> expect = {self_exe(),
                                             "run-task",
                                             "--threads",
                                             "3",
                                             "--checkpoint-minutes",
                                             json_number(2.5),
                                             "--heartbeat-seconds",
                                             json_number(0.1),
                                             "--task-dir",
                                             dir};
    EXPECT_EQ(worker_argv(campaign_ + "/arrays/0.sh", static_cast<int>(k)), expect);
    EXPECT_TRUE(fs::exists(dir + "/task.json")) << dir;
  }
  EXPECT_EQ(std::stod(json_number(0.1)), 0.1);
}

// A warm-start child submitted with its parent joins the parent's element
// and runs after it, on the same line of the list.
TEST_F(SlurmSubmitOddPaths, AChainRunsInOneElementInOrder) {
  const auto parent = submit(1);
  const auto child = submit(1, parent[0]);
  const auto other = submit(1);
  run(options());
  const auto opt = options_of(script(0));
  EXPECT_EQ(opt.at("--array"), "0-1");  // two elements: the chain and the other task
  const auto argv = worker_argv(campaign_ + "/arrays/0.sh", 0);
  ASSERT_EQ(argv.size(), 12u);
  EXPECT_EQ(std::vector<std::string>(argv.end() - 4, argv.end()),
            (std::vector<std::string>{"--task-dir", campaign_task_dir(campaign_, parent[0]),
                                      "--task-dir", campaign_task_dir(campaign_, child[0])}));
  const auto second = worker_argv(campaign_ + "/arrays/0.sh", 1);
  EXPECT_EQ(second.back(), campaign_task_dir(campaign_, other[0]));
}

// Every directive is one argument to sbatch, the log's path included, so
// that the element's log lands in logs/ where `slurm status` points.
// (Once written unescaped: with a space in the campaign directory the log
// went to the path's first word.)
TEST_F(SlurmSubmitOddPaths, EveryDirectiveIsOneSbatchArgument) {
  submit(1);
  run(options());
  const std::string s = script(0);
  for (const auto& args : directives(s))
    EXPECT_EQ(args.size(), 1u) << ::testing::PrintToString(args);
  EXPECT_EQ(options_of(s)["--output"], campaign_ + "/logs/0-%a.log");
}

// More elements than the array may hold: ceil(n / max) arrays, each after
// the one before (so that --max-parallel holds for the campaign), the last
// one holding the rest.
TEST_F(SlurmSubmit, ArraysOfAtMostTheMaximumSizeRunOneAfterTheOther) {
  constexpr int kTasks = 5, kMax = 2;
  submit(kTasks);
  SlurmSubmitOptions o = options();
  o.max_array_size = kMax;
  run(o);
  const int arrays = (kTasks + kMax - 1) / kMax;
  for (int a = 0; a < arrays; ++a) {
    SCOPED_TRACE("array " + std::to_string(a));
    const auto opt = options_of(script(a));
    const int elements = std::min(kMax, kTasks - a * kMax);
    EXPECT_EQ(opt.at("--array"), "0-" + std::to_string(elements - 1));
    EXPECT_EQ(opt.at("--job-name"), "rodflow-" + std::to_string(a));
    if (a == 0) {
      EXPECT_EQ(opt.count("--dependency"), 0u);
    } else {
      EXPECT_EQ(opt.at("--dependency"), "afterany:" + std::to_string(100 + a - 1));
    }
    EXPECT_EQ(read_file(campaign_ + "/arrays/" + std::to_string(a) + ".job"),
              std::to_string(100 + a) + "\n");
  }
  EXPECT_FALSE(fs::exists(campaign_ + "/arrays/" + std::to_string(arrays) + ".sh"));
  EXPECT_EQ(lines_of(read_file(bin_ + "/calls")).size(), static_cast<std::size_t>(arrays));
  // Everything is handed over: a second submit finds nothing to do.
  run(o);
  EXPECT_NE(output_.find("no queued task to submit"), std::string::npos) << output_;
  EXPECT_EQ(lines_of(read_file(bin_ + "/calls")).size(), static_cast<std::size_t>(arrays));
}

// sbatch refusing the script gives every task back to the queue, no
// attempt spent.
TEST_F(SlurmSubmit, AFailedSbatchQueuesTheTasksAgain) {
  const auto ids = submit(2);
  std::ofstream(bin_ + "/fail") << "";
  try {
    run(options());
    ADD_FAILURE() << "submitted despite sbatch failing";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("2 task(s) queued again"), std::string::npos) << e.what();
  }
  db::Store store = open_store(db_);
  for (const auto id : ids) {
    const db::Task t = *store.task(id);
    EXPECT_EQ(t.state, db::TaskState::Queued);
    EXPECT_EQ(t.attempts, 0);
    EXPECT_EQ(t.slurm_job, "");
  }
  EXPECT_FALSE(fs::exists(campaign_ + "/arrays/0.tasks"));
}

// A dry run prints the script it would submit and writes or hands over nothing.
TEST_F(SlurmSubmit, ADryRunChangesNothing) {
  const auto ids = submit(2);
  SlurmSubmitOptions o = options();
  o.dry_run = true;
  o.time = "10:00";
  run(o);
  EXPECT_NE(output_.find("#SBATCH --time=10:00\n"), std::string::npos) << output_;
  EXPECT_NE(output_.find("#SBATCH --array=0-1\n"), std::string::npos) << output_;
  EXPECT_FALSE(fs::exists(campaign_ + "/arrays"));
  EXPECT_FALSE(fs::exists(bin_ + "/calls"));
  db::Store store = open_store(db_);
  for (const auto id : ids) EXPECT_EQ(store.task(id)->state, db::TaskState::Queued);
}

void expect_refused(const SlurmSubmitOptions& o, const std::string& words) {
  try {
    slurm_submit(o);
    ADD_FAILURE() << "accepted; expected: " << words;
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

// Each bad option is refused before anything is written, naming the
// option, its value and the allowed range.
TEST_F(SlurmSubmit, BadOptionsAreRefusedNamingValueAndRange) {
  submit(1);
  SlurmSubmitOptions o = options();
  o.cpus_per_task = 0;
  expect_refused(o, "--cpus-per-task = 0: must be 1 to " + std::to_string(1024));
  o = options();
  o.max_parallel = -1;
  expect_refused(o, "--max-parallel = -1: must be >= 0");
  o = options();
  o.grace_seconds = kMaxGraceSeconds + 1;
  expect_refused(o, "--grace-seconds = " + std::to_string(kMaxGraceSeconds + 1) +
                        ": must be 1 to " + std::to_string(kMaxGraceSeconds) + " s");
  o = options();
  o.grace_seconds = 0;
  expect_refused(o, "--grace-seconds = 0: must be 1 to");
  o = options();
  o.heartbeat_seconds = 0;
  expect_refused(o, "--heartbeat-seconds = 0");
  o = options();
  o.sbatch_args = {"--mem=1G\n#SBATCH --evil"};
  expect_refused(o, "no newlines allowed");
  o = options();
  o.dir = "";
  expect_refused(o, "--dir");
  EXPECT_FALSE(fs::exists(campaign_));
  EXPECT_FALSE(fs::exists(bin_ + "/calls"));
}

}  // namespace
}  // namespace rodflow::jobrunner
