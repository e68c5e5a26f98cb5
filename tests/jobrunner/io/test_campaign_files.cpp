// The per-task files of the Slurm path (jobrunner/io/campaign_files.hpp), the
// network file system table (jobrunner/io/network_fs.hpp) and the wall-time
// chunk sizing of the runner (jobrunner/exec/task_runner.hpp), on real files in a
// fresh temporary directory.
#include <gtest/gtest.h>
#include <linux/magic.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "exec/task_runner.hpp"
#include "io/campaign_files.hpp"
#include "io/network_fs.hpp"
#include "io/params_codec.hpp"

namespace rodflow::jobrunner {
namespace {

namespace fs = std::filesystem;

class CampaignFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "rodflow_campaign_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  static TaskFile task(std::uint64_t seed) {
    TaskFile t;
    t.task_id = 12;
    t.params.q = 2.0;
    t.params.inertial = 0.05;
    t.params.seed = seed;
    t.params.particles = 200;
    t.hash = params_hash(t.params);
    return t;
  }

  static ResultFile result() {
    ResultFile r;
    r.task_id = 12;
    r.hash = "00112233445566ff";
    r.element = "4711_3";
    r.restarts = 1;
    // Values that need all 17 digits, a NaN (stored as NULL) and text with
    // every character json_escape escapes.
    r.row.values = {{"mu", 0.1 + 0.2}, {"mu_err", 1.0 / 3.0}, {"theta_av", std::nan("")}};
    r.row.text = {{"extra_json", "{\n  \"a\": 1,\t\"b\": \"x\\\\y\"\n}"}, {"host", "node-7"}};
    return r;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(CampaignFilesTest, TaskFilesRoundTripAndCarryTheHash) {
  const TaskFile t = task(5);
  write_task_files(dir_.string(), t);
  const TaskFile back = read_task_files(dir_.string());
  EXPECT_EQ(back.task_id, 12);
  EXPECT_EQ(back.hash, t.hash);
  EXPECT_EQ(to_json(back.params), to_json(t.params));
  EXPECT_FALSE(back.parent_id.has_value());
}

TEST_F(CampaignFilesTest, EditedParametersAreRefused) {
  write_task_files(dir_.string(), task(5));
  // params.json of another seed under the same task.json: the hash disagrees.
  std::ofstream(path("params.json")) << to_json(task(6).params);
  try {
    read_task_files(dir_.string());
    FAIL() << "edited parameters were accepted";
  } catch (const TaskFileError& e) {
    EXPECT_NE(std::string(e.what()).find("the parameters were edited"), std::string::npos)
        << e.what();
  }
}

TEST_F(CampaignFilesTest, ResultFileRoundTripsEveryBit) {
  const ResultFile r = result();
  write_result_file(dir_.string(), r);
  const ResultFile back = read_result_file(dir_.string());
  EXPECT_EQ(back.task_id, r.task_id);
  EXPECT_EQ(back.hash, r.hash);
  EXPECT_EQ(back.element, r.element);
  EXPECT_EQ(back.restarts, 1);
  auto value = [&](const std::string& name) {
    for (const auto& [k, v] : back.row.values)
      if (k == name) return v;
    ADD_FAILURE() << "no value " << name;
    return 0.0;
  };
  EXPECT_EQ(value("mu"), 0.1 + 0.2);  // bit for bit
  EXPECT_EQ(value("mu_err"), 1.0 / 3.0);
  EXPECT_TRUE(std::isnan(value("theta_av")));
  ASSERT_EQ(back.row.text.size(), 2u);
  for (const auto& [k, v] : back.row.text) {
    if (k == "extra_json") {
      EXPECT_EQ(v, r.row.text[0].second);
    } else {
      EXPECT_EQ(v, "node-7");
    }
  }
  EXPECT_FALSE(fs::exists(path("result.json.tmp")));  // renamed into place
}

TEST_F(CampaignFilesTest, TruncatedResultIsRefusedAtEveryLength) {
  write_result_file(dir_.string(), result());
  std::string whole;
  {
    std::ifstream in(path("result.json"));
    whole.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Every cut before the closing brace.
  const std::size_t brace = whole.rfind('}');
  for (std::size_t n = 0; n < brace; n += 7) {
    std::ofstream(path("result.json"), std::ios::trunc) << whole.substr(0, n);
    EXPECT_THROW(read_result_file(dir_.string()), TaskFileError) << "cut at " << n;
  }
}

TEST_F(CampaignFilesTest, AlteredResultFailsItsChecksum) {
  write_result_file(dir_.string(), result());
  std::string text;
  {
    std::ifstream in(path("result.json"));
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = text.find("node-7");
  ASSERT_NE(at, std::string::npos);
  text[at + 5] = '8';
  std::ofstream(path("result.json"), std::ios::trunc) << text;
  try {
    read_result_file(dir_.string());
    FAIL() << "an altered result was accepted";
  } catch (const TaskFileError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST_F(CampaignFilesTest, StateFileRoundTrips) {
  TaskStatus s;
  s.state = "failed";
  s.detail = "numerical blow-up at step 12: \"overlap\"";
  s.deterministic = false;
  s.step = 4200;
  s.element = "9_1";
  s.restarts = 2;
  s.host = "n1";
  s.updated = 1.7e9;
  write_task_state(dir_.string(), s);
  const auto back = read_task_state(dir_.string());
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->state, s.state);
  EXPECT_EQ(back->detail, s.detail);
  EXPECT_FALSE(back->deterministic);
  EXPECT_EQ(back->step, 4200);
  EXPECT_EQ(back->element, "9_1");
  EXPECT_EQ(back->restarts, 2);
  EXPECT_EQ(back->updated, 1.7e9);
  fs::remove(path("state.json"));
  EXPECT_FALSE(read_task_state(dir_.string()).has_value());
}

// The table against the kernel's own constants where the kernel has them.
TEST(NetworkFs, KernelMagicNumbersAreNetworkFileSystems) {
  for (unsigned long m :
       {static_cast<unsigned long>(NFS_SUPER_MAGIC), static_cast<unsigned long>(SMB_SUPER_MAGIC),
        static_cast<unsigned long>(CIFS_SUPER_MAGIC), static_cast<unsigned long>(SMB2_SUPER_MAGIC),
        static_cast<unsigned long>(CEPH_SUPER_MAGIC), static_cast<unsigned long>(AFS_SUPER_MAGIC),
        static_cast<unsigned long>(CODA_SUPER_MAGIC),
        static_cast<unsigned long>(OCFS2_SUPER_MAGIC)}) {
    EXPECT_TRUE(network_fs_name(m).has_value()) << std::hex << m;
  }
  for (unsigned long m :
       {static_cast<unsigned long>(EXT4_SUPER_MAGIC), static_cast<unsigned long>(XFS_SUPER_MAGIC),
        static_cast<unsigned long>(BTRFS_SUPER_MAGIC), static_cast<unsigned long>(TMPFS_MAGIC),
        static_cast<unsigned long>(OVERLAYFS_SUPER_MAGIC)}) {
    EXPECT_FALSE(network_fs_name(m).has_value()) << std::hex << m;
  }
}

TEST(NetworkFs, ALocalDirectoryIsAcceptedAndAMissingFileLooksAtItsParent) {
  const auto tmp = fs::temp_directory_path();
  const auto magic = fs_magic(tmp.string());
  EXPECT_EQ(fs_magic((tmp / "no-such-dir" / "campaign.db").string()), magic);
  if (!network_fs_name(magic)) {
    EXPECT_NO_THROW(check_local_database((tmp / "campaign.db").string(), false));
  } else {
    EXPECT_THROW(check_local_database((tmp / "campaign.db").string(), false), NetworkFsError);
    EXPECT_NO_THROW(check_local_database((tmp / "campaign.db").string(), true));
  }
}

// A chunk aims at the target from the last chunk's rate, grows at most
// twofold, never below one step: the wall time of a chunk stays bounded
// whatever the cost of a step.
TEST(NextChunk, AimsAtTheTargetFromTheMeasuredRate) {
  EXPECT_EQ(next_chunk(1000, 0.5, 0.25), 500u);    // twice too long: halved
  EXPECT_EQ(next_chunk(1000, 0.05, 0.25), 2000u);  // five times too short: doubled only
  EXPECT_EQ(next_chunk(1, 10.0, 0.25), 1u);        // one step longer than the target: still 1
  EXPECT_EQ(next_chunk(64, 0.0, 0.25), 128u);      // no measurable time: doubled
}

}  // namespace
}  // namespace rodflow::jobrunner
