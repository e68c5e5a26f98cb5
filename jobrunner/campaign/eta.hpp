// What is left of a campaign and what it will cost: the store's finished
// tasks as the cost model reads them (campaign/cost_model.hpp, which is pure
// and reads no database), and the ETA of the queued and running tasks, as
// `status` and `report` print it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "campaign/cost_model.hpp"

namespace rodflow::db {
class Store;
}

namespace rodflow::jobrunner {

// The database's finished tasks as the cost model reads them.
std::vector<FinishedTask> finished_tasks(const db::Store& store);

// What is left of a campaign by the cost model (calibrated on its finished
// tasks): the queued and running tasks (a running one counts for 1 -
// progress of its cost), their CPU seconds, and how many run now.
struct CampaignEta {
  int tasks = 0, running = 0;
  double cpu_seconds = 0.0;  // one core
  std::size_t calibration_tasks = 0;
};
CampaignEta campaign_eta(const db::Store& store);
// "remaining: 3 task(s), about 0.2 CPU-hours (cost model, ...); ETA 6m at 2
// running task(s)" (the ETA: remaining CPU / running tasks); "" when no task
// is left. As `status` prints it.
std::string eta_text(const CampaignEta& eta);

}  // namespace rodflow::jobrunner
