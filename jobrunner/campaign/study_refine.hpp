// A study's refinement ([refine] of a campaign file, campaign/study.hpp
// StudyRefine): the rounds of `refine` (campaign/refine.hpp, its planner and
// its submission, not a copy of them) over the study's curves (Q, mu_p),
// with a CPU budget of the refinement's own. `campaign plan` prints the
// next round, `campaign run` runs rounds once the passes are done,
// `campaign status` shows where they stand.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "campaign/refine.hpp"
#include "campaign/study.hpp"

namespace rodflow::jobrunner {

// refine's options for the study's [refine] (precondition: s.refine); the
// fit window is the file's [fit], else the database's (store may be null:
// FitWindow{}'s).
RefineOptions study_refine_options(const Study& s, const db::Store* store);

// The study's curves: every (Q, mu_p) of the tasks, by mu_p, then Q.
std::vector<std::pair<double, double>> study_curves(const std::vector<StudyTask>& tasks);

// The refinement's tasks: those of the database that are no task of any
// pass of the study (optional ones included) and no repair, i.e. the seeds
// of refine rounds (and whatever else a study's own database holds), and the
// CPU their results spent, which the budget counts.
struct RefinementTally {
  int tasks = 0, done = 0, queued = 0, running = 0, failed = 0;
  double spent_seconds = 0.0;
};
RefinementTally refinement_tally(const Study& s, const db::Store& store);

// The next round over the curves of `tasks` (study_tasks of the selected
// passes): planned from the done tasks, submitted when `submit`, within the
// budget less what `tally` (refinement_tally of the store) says was spent. A
// null store (no database yet): every curve without points, nothing planned.
// plan false: the curves' errors only (status while a round's tasks run).
RefineRound study_refine_round(const Study& s, db::Store* store,
                               const std::vector<StudyTask>& tasks, const RefinementTally& tally,
                               bool submit, bool plan = true);

// The round as plan, run and status print it: a head line (quantity,
// target, window, budget, spent), a line per curve, a summary ending with
// `next` (what happens to the round's tasks).
void print_refinement(const Study& s, const RefineOptions& o, const RefineRound& r,
                      const RefinementTally& t, const std::string& next);

}  // namespace rodflow::jobrunner
