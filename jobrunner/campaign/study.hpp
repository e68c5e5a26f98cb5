// A study stated in a campaign file (config/campaigns/*.toml, read by
// cli/campaign_file.hpp, schema in docs/reference/campaign-file.md): its
// passes of submissions, run in file order, the fit window and the repair
// rule, as plain data; and what `rodflow campaign plan|submit|status` do with
// it on a campaign's database. Each block of a pass is exactly a `submit`
// (campaign/queue.hpp), so the same parameters give the same task hashes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "campaign/queue.hpp"
#include "campaign/result_grid.hpp"

namespace rodflow::db {
class Store;
}

namespace rodflow::jobrunner {

// A result that stopped for `stop_reason` is run again from a fresh packing
// with strain_max = strain_max (its own task: same Q, I, seed and the
// parameters of its block without the warm start), when its own strain_max
// was lower.
struct RepairRule {
  std::string
      stop_reason;  // a stop reason of the engine (shear_run.hpp), e.g. max_strain_not_steady
  double strain_max = 0.0;
};

// The protocol floors ([floors]) that every task of a study meets: strains
// of the averages, and before a fresh packing's averages begin (a shear
// strain each, rods Q > 1 and spheres apart).
struct StudyFloors {
  double strain_average_rods = 0, strain_average_spheres = 0;
  double steady_min_rods = 0, steady_min_spheres = 0;
  double steady_min_warm = 0;  // a chained task's averages after the step in I
};

// The refinement of a study ([refine]): after its passes, rounds of
// `refine` (campaign/refine.hpp: new seeds where they most reduce the error
// of the quasi-static value per CPU second) until the error of y_c of
// every (Q, mu_p) of the study is at most target_error or the refinement
// has spent cpu_budget_hours (its own tasks' CPU: the passes' and the
// repairs' are not counted). Fits over the study's [fit] window.
struct StudyRefine {
  std::string quantity;                     // mu, n1, n2, phi, z
  double target_error = 0.0;                // on y_c, > 0
  double cpu_budget_hours = 0.0;            // > 0
  int max_seeds = 16;                       // per point
  std::optional<double> strain_steady_min;  // the new seeds' (unset: their chain's first task's)
};

struct StudyPass {
  std::string name;
  std::string description;
  bool optional = false;                 // planned only when asked for by name (--passes)
  std::vector<SubmitRequest> blocks;     // db and dry_run unset; validated
  std::vector<std::string> block_names;  // "pass 'x' block 2 (line 14)", for messages
};

struct Study {
  std::string file;  // the campaign file
  std::string name, description;
  std::string data;  // the results CSV it imports and exports (resolved path; "" for none)
  std::vector<StudyPass> passes;
  std::optional<FitWindow> fit;
  std::optional<RepairRule> repair;
  std::optional<StudyFloors> floors;
  std::optional<StudyRefine> refine;
};

// One task of a study: its parameters, the parameters it would have as a
// fresh packing (what a repair reruns), and its warm-start parent.
struct StudyTask {
  RunParams p, fresh;
  bool has_parent = false;
  int parent = -1;  // index of the parent in the same list (-1: none, or not in it)
  std::string hash;
  std::size_t pass = 0;  // index into the passes; passes.size() for a repair
};

// The passes that a command works on: `names` (empty: every pass that is
// not optional; "all": every pass). ParameterError for an unknown name,
// listing the passes.
std::vector<std::size_t> selected_passes(const Study& s, const std::vector<std::string>& names);

// The selected passes' tasks, in submission order, each once: a task that an
// earlier pass already holds keeps its first place (a chain that a later
// pass extends lists its earlier tasks again, which add nothing).
std::vector<StudyTask> study_tasks(const Study& s, const std::vector<std::size_t>& passes);

// The repair tasks that the store's results call for (none without a rule):
// for each task of `tasks` with a result of the rule's stop reason and a
// strain_max below the rule's.
std::vector<StudyTask> repair_tasks(const Study& s, const std::vector<StudyTask>& tasks,
                                    const db::Store& store);

// Wall time of `cpu_seconds[k]` on `workers` workers that each claim the
// first task in order whose parent (`parent[k]`, an index or -1; a parent
// already done counts as finished at 0) has finished, as the queue does.
double wall_seconds(const std::vector<double>& cpu_seconds, const std::vector<int>& parent,
                    int workers);

struct StudyOptions {
  std::string db;
  std::vector<std::string> passes;  // names (see selected_passes)
  int workers = 1;
  bool list_tasks = true;  // submit: a line per task
  bool summary = true;     // submit: the line of counts (a repair added always says so)
};

// Imports the study's data file into the database when it names one and the
// file exists (creating the database); prints one line. No-op otherwise.
void import_study_data(const Study& s, const std::string& db);
// Exports the database's done tasks to the study's data file (when it names
// one), atomically.
void export_study_data(const Study& s, const std::string& db);

// `campaign plan`: each pass's tasks (done, queued, to run), the repairs the
// results call for, and the expected CPU and wall time for o.workers
// workers. Writes nothing to the database (a missing one is not created).
int plan_study(const Study& s, const StudyOptions& o);
// `campaign submit`: queues the selected passes' tasks and the repairs;
// the number of tasks added.
int submit_study(const Study& s, const StudyOptions& o);
// `campaign status`: the study's progress (done / total, CPU spent against
// planned, ETA), overall and per pass.
int study_status(const Study& s, const StudyOptions& o);

// What a campaign file states, in a few labelled lines of text (the head of
// `campaign report`'s page): the file and its passes; the axes (the values
// of Q, I, seed, N and mu_p over every pass's tasks); the parameters that
// every task shares; and the protocol (stopping, target error, strain caps,
// warm-start chains, floors, repair rule, refinement, fit window). Derived from the
// tasks' canonical parameters, so it states what runs, not what the file
// spells.
std::vector<std::pair<std::string, std::string>> study_summary(const Study& s);

}  // namespace rodflow::jobrunner
