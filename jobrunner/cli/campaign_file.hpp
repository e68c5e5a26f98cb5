// The campaign file (TOML): a study in one file, read once at the boundary
// into a campaign/study.hpp Study. Its keys are declared once, in
// campaign_file_keys(); the reader checks against them, and `rodflow
// campaign schema` prints them (docs/reference/campaign-file.md). The run
// parameters of [defaults] and of each [[pass.block]] are the options of
// `submit`, read by the same code (cli/run_options.hpp), so a block gives
// the tasks, and the task hashes, of the `submit` it spells.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "campaign/study.hpp"

namespace rodflow::jobrunner {

struct CampaignFileKey {
  std::string_view section;  // "" (top level), "defaults", "pass", "pass.block", "fit", "repair"
  std::string_view key;
  std::string_view value;  // what it takes
  std::string_view meaning;
  bool required = false;
};

// Every key of a campaign file except the run parameters (which
// campaign_run_keys() lists); [defaults] and [[pass.block]] share the keys
// of section "block".
const std::vector<CampaignFileKey>& campaign_file_keys();
// The run-parameter keys of [defaults] and [[pass.block]]: the options of
// `submit` in its "Run parameters" group, without the dashes.
std::vector<std::string> campaign_run_keys();

// Reads and checks a campaign file. Throws ParameterError naming the file,
// the key (with its table and line), the value and what is allowed, for an
// unknown key, a value of the wrong kind, a bad value or a task that
// validate() refuses; nothing is written by reading.
Study read_campaign_file(const std::string& file);

// The schema as Markdown (docs/reference/campaign-file.md's body).
std::string campaign_schema_markdown();

}  // namespace rodflow::jobrunner
