#include "campaign/eta.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "io/params_codec.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

// A top-level number of a JSON object (the results' extra_json); 0 if absent
// or not a finite number.
double json_number_or_zero(const std::string& json, const std::string& key) {
  const auto j = nlohmann::json::parse(json, nullptr, false);
  if (!j.is_object()) return 0.0;
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return 0.0;
  const double v = it->get<double>();
  return std::isfinite(v) ? v : 0.0;
}

}  // namespace

std::vector<FinishedTask> finished_tasks(const db::Store& store) {
  db::Filter done;
  done.state = db::TaskState::Done;
  std::map<std::int64_t, RunParams> params;
  for (const auto& t : store.tasks(done)) {
    try {
      params.emplace(t.id, params_from_json(t.params_json));
    } catch (const std::exception&) {
      // parameters this version cannot read: not used for calibration
    }
  }
  std::vector<FinishedTask> out;
  for (const auto& r : store.results({})) {
    const auto it = params.find(r.task_id);
    if (it == params.end()) continue;
    const RunParams& p = it->second;
    FinishedTask f;
    f.q = r.q;
    f.inertial = r.inertial;
    f.particles = static_cast<double>(p.particles);
    f.steps = r.value("steps");
    f.cpu_seconds = r.value("cpu_seconds");
    f.strain_averaged = r.value("strain_averaged");
    f.strain_steady = r.value("strain_steady");
    f.strain_total = r.value("strain_total");
    f.target = p.target_error > 0.0;
    for (const auto& [k, v] : r.text)
      if (k == "extra_json") f.preparation_steps = json_number_or_zero(v, "preparation_steps");
    const double err = r.value(p.target_quantity + "_err");
    if (std::isfinite(err) && err > 0 && f.strain_averaged > 0)
      f.error_density = err * err * f.strain_averaged * f.particles;
    if (!std::isfinite(f.cpu_seconds) || !std::isfinite(f.steps)) continue;
    out.push_back(f);
  }
  return out;
}

CampaignEta campaign_eta(const db::Store& store) {
  const CostModel model(finished_tasks(store));
  CampaignEta eta;
  eta.calibration_tasks = model.calibration_tasks();
  for (const auto& t : store.tasks({})) {
    if (t.state != db::TaskState::Queued && t.state != db::TaskState::Running) continue;
    RunParams p;
    try {
      p = params_from_json(t.params_json);
    } catch (const std::exception&) {
      continue;
    }
    const double left =
        t.state == db::TaskState::Running ? std::clamp(1.0 - t.progress, 0.0, 1.0) : 1.0;
    eta.cpu_seconds += left * model.estimate(p, t.parent_id.has_value()).cpu_seconds;
    ++eta.tasks;
    if (t.state == db::TaskState::Running) ++eta.running;
  }
  return eta;
}

std::string eta_text(const CampaignEta& eta) {
  if (eta.tasks == 0) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "remaining: %d task(s), about %.3g CPU-hours (cost model, %zu finished task(s) "
                "calibrating it)",
                eta.tasks, eta.cpu_seconds / 3600.0, eta.calibration_tasks);
  std::string text = buf;
  if (eta.running > 0) {
    std::snprintf(buf, sizeof buf, "; ETA %s at %d running task(s)",
                  format_duration(eta.cpu_seconds / eta.running).c_str(), eta.running);
    text += buf;
  }
  return text;
}

}  // namespace rodflow::jobrunner
