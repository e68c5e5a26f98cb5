#include "exec/result_row.hpp"

#include <unistd.h>

#include "io/json_writer.hpp"
#include "observe/quantities.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

std::string hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown-host";
  return buf;
}

db::ResultRow result_row(const TaskRecord& rec, const std::string& host) {
  const RunParams& p = *rec.params;
  const RunResult& r = rec.result;
  const double wall = rec.wall_seconds;
  db::ResultRow row;
  auto put = [&](const std::string& column, const std::string& name) {
    const auto& e = r.get(name);
    row.values.push_back({column, e.mean});
    row.values.push_back({column + "_err", e.error});
  };
  // Every quantity with a results column; one undefined for this run
  // (orientation of spheres, friction of a frictionless run) stays NULL.
  for (const auto& q : observe::kQuantities) {
    if (q.column.empty() || !observe::applies_to(q, p.q, p.friction)) continue;
    put(std::string(q.column), std::string(q.name));
  }
  row.values.push_back({"strain_averaged", r.strain_averaged});
  row.values.push_back({"strain_steady", r.strain_steady});
  row.values.push_back({"strain_total", r.strain_total});
  row.values.push_back({"steps", static_cast<double>(r.steps)});
  row.values.push_back({"samples", static_cast<double>(r.samples)});
  row.values.push_back({"wall_seconds", wall});
  row.values.push_back({"cpu_seconds", rec.cpu_seconds});
  row.values.push_back(
      {"particle_steps_per_second", wall > 0 ? static_cast<double>(rec.steps_this_attempt) *
                                                   static_cast<double>(p.particles) / wall
                                             : 0.0});
  // The quantities whose error had not converged ("none": every one had).
  std::string unconverged;
  for (const auto& e : r.estimates)
    if (!e.value.converged) unconverged += (unconverged.empty() ? "" : ",") + e.name;
  JsonObject extra;
  for (const auto& e : r.estimates) {
    extra.number(e.name, e.value.mean).number(e.name + "_err", e.value.error);
  }
  extra.number("velocity_profile_max_deviation", r.profile_max_deviation);
  extra.array("velocity_profile_vx", r.profile_vx);
  extra.integer("preparation_steps", static_cast<long long>(r.preparation_steps));
  if (rec.cpu_estimated) extra.integer("cpu_seconds_estimated", 1);
  row.text = {{"version", build::version},
              {"git_hash", build::git_hash},
              {"build_type", build::build_type},
              {"compiler", build::compiler},
              {"host", host},
              {"extra_json", extra.str()},
              {"stop_reason", stop_reason_name(r.stop_reason)},
              {"errors_not_converged", unconverged.empty() ? "none" : unconverged}};
  return row;
}

}  // namespace rodflow::jobrunner
