// study_summary (campaign/study.hpp): a campaign file's axes and protocol
// in a few lines, from the canonical parameters of its tasks.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>

#include "campaign/study.hpp"
#include "io/params_codec.hpp"
#include "io/text.hpp"
#include "sim/run_parameters.hpp"

namespace rodflow::jobrunner {

namespace {

// The keys that are the study's axes, and those its protocol line states;
// every other key is a fixed parameter (one value) or a per-block one.
const std::set<std::string> kAxisKeys = {"q", "inertial", "seed", "particles", "friction"};
const std::set<std::string> kProtocolKeys = {"strain_equilibrate", "strain_average",
                                             "target_error",       "target_quantity",
                                             "strain_max",         "strain_steady_min"};

// A parameter's name as the campaign file spells it.
std::string file_key(const std::string& key) {
  std::string k = key;
  std::replace(k.begin(), k.end(), '_', '-');
  return k;
}

bool parse_number(const std::string& text, double& x) {
  char* end = nullptr;
  x = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0';
}

// A canonical JSON value as the summary shows it: numbers to 6 digits.
std::string value_text(const std::string& v) {
  double x = 0;
  return parse_number(v, x) ? number_text(x) : v;
}

std::string inertial_text(double i) {
  const double twice = 2.0 * std::log10(i);
  if (std::abs(twice - std::round(twice)) < 1e-9)
    return "10^" + number_text(std::round(twice) / 2.0);
  return number_text(i, "%.3g");
}

// Each value of one key over a set of tasks, with its number of tasks;
// numbers in increasing order.
using Census = std::vector<std::pair<std::string, int>>;

void count_value(Census& c, const std::string& v) {
  for (auto& [value, n] : c)
    if (value == v) {
      ++n;
      return;
    }
  c.emplace_back(v, 1);
}

void sort_census(Census& c) {
  std::sort(c.begin(), c.end(), [](const auto& a, const auto& b) {
    double x = 0, y = 0;
    if (parse_number(a.first, x) && parse_number(b.first, y)) return x < y;
    return a.first < b.first;
  });
}

// "40 (76 tasks), 120 (45 tasks)", or "40" for one value; a task without
// the key (it does not enter its hash) counts as "not used".
std::string census_text(const Census& c, const std::string& unit = "") {
  std::string out;
  for (const auto& [value, n] : c) {
    if (!out.empty()) out += ", ";
    out += value.empty() ? "not used" : value_text(value) + unit;
    if (c.size() > 1) out += " (" + std::to_string(n) + " task" + (n > 1 ? "s" : "") + ")";
  }
  return out;
}

// The distinct values of an axis, in increasing order (I: decreasing, as
// the chains run).
template <typename T, typename F, typename Compare = std::less<T>>
std::string axis_text(const std::vector<StudyTask>& tasks, F value, std::string (*text)(T)) {
  std::set<T, Compare> values;
  for (const auto& t : tasks) values.insert(value(t.p));
  std::string out;
  for (const T& v : values) out += (out.empty() ? "" : ", ") + text(v);
  return out + (values.size() > 3 ? " (" + std::to_string(values.size()) + ")" : "");
}

std::string number_of(double x) { return number_text(x); }
std::string integer_of(std::uint64_t x) { return std::to_string(x); }

std::string passes_text(const Study& s, const std::vector<StudyTask>& tasks) {
  std::vector<int> per_pass(s.passes.size(), 0);
  for (const auto& t : tasks) ++per_pass[t.pass];
  std::string out;
  for (std::size_t k = 0; k < s.passes.size(); ++k)
    out += (k ? ", " : "") + s.passes[k].name + " (" + (s.passes[k].optional ? "optional, " : "") +
           std::to_string(per_pass[k]) + ")";
  return std::to_string(s.passes.size()) + " in file order, tasks first queued by each: " + out +
         "; " + std::to_string(tasks.size()) + " tasks in all" +
         (s.data.empty() ? std::string() : "; data " + s.data);
}

std::string stopping_text(const std::vector<StudyTask>& tasks,
                          const std::map<std::string, Census>& census) {
  int automatic = 0;
  for (const auto& t : tasks) automatic += t.p.target_error > 0 ? 1 : 0;
  const auto values = [&](const char* key) {
    const auto it = census.find(key);
    return it == census.end() ? std::string("not used") : census_text(it->second);
  };
  std::string out;
  if (automatic > 0)
    out +=
        "automatic stopping" +
        (automatic < static_cast<int>(tasks.size()) ? " (" + std::to_string(automatic) + " tasks)"
                                                    : std::string()) +
        ": averages from the steady state found in the time series until the error of " +
        values("target_quantity") + " is at most target-error " + values("target_error") +
        ", over at least strain-average " + values("strain_average") + ", stopping at strain-max " +
        values("strain_max") + " in any case; strain-steady-min " + values("strain_steady_min");
  if (automatic < static_cast<int>(tasks.size()))
    out += std::string(out.empty() ? "" : "; ") + "fixed strains" +
           (automatic > 0 ? " (" + std::to_string(tasks.size() - automatic) + " tasks)"
                          : std::string()) +
           ": strain-equilibrate " + values("strain_equilibrate") + ", strain-average " +
           values("strain_average");
  return out;
}

std::string chains_text(const std::vector<StudyTask>& tasks) {
  std::size_t warm = 0;
  Census cap_fresh, cap_warm, equilibrate_warm;
  for (const auto& t : tasks) {
    warm += t.has_parent ? 1 : 0;
    if (t.p.target_error > 0)
      count_value(t.has_parent ? cap_warm : cap_fresh, number_text(t.p.strain_max));
    if (t.has_parent && t.p.target_error <= 0)
      count_value(equilibrate_warm, number_text(t.p.strain_equilibrate));
  }
  for (Census* c : {&cap_fresh, &cap_warm, &equilibrate_warm}) sort_census(*c);
  if (warm == 0) return "none: every task starts from a fresh packing";
  std::string out = std::to_string(tasks.size() - warm) + " fresh packings, " +
                    std::to_string(warm) +
                    " warm starts (I from the highest down, each from its parent's final state)";
  if (!cap_fresh.empty() || !cap_warm.empty())
    out += "; strain-max of the fresh packings " +
           (cap_fresh.empty() ? std::string("not used") : census_text(cap_fresh)) +
           ", of the warm starts " +
           (cap_warm.empty() ? std::string("not used") : census_text(cap_warm));
  if (!equilibrate_warm.empty())
    out += "; strain-equilibrate of the warm starts " + census_text(equilibrate_warm);
  return out;
}

std::string floors_text(const Study& s) {
  if (!s.floors) return "none";
  const StudyFloors& f = *s.floors;
  return "strain-average at least " + number_text(f.strain_average_rods) + " (rods), " +
         number_text(f.strain_average_spheres) +
         " (spheres); a fresh packing's averages begin at strain " +
         number_text(f.steady_min_rods) + " at the earliest (rods), " +
         number_text(f.steady_min_spheres) + " (spheres)" +
         (f.steady_min_warm > 0
              ? "; a warm start's at strain " + number_text(f.steady_min_warm) + " after the step"
              : std::string());
}

std::string repair_text(const Study& s) {
  if (!s.repair) return "none";
  return "a result that stopped with " + s.repair->stop_reason +
         " runs again from a fresh packing with strain-max " + number_text(s.repair->strain_max);
}

std::string refine_text(const Study& s) {
  if (!s.refine) return "none";
  const StudyRefine& r = *s.refine;
  return "seeds added after the passes until the error of " + r.quantity + "_c is at most " +
         number_text(r.target_error) + " for every (Q, mu_p), within " +
         number_text(r.cpu_budget_hours) + " CPU-hours of refinement (at most " +
         std::to_string(r.max_seeds) + " seeds per point)";
}

std::string fit_text(const Study& s) {
  if (!s.fit) return "none in the file (the campaign's stored window)";
  return "y(I) = y_c + y_1 I^alpha over " + number_text(s.fit->i_min) +
         " <= I <= " + number_text(s.fit->i_max) + ", alpha = " + number_text(s.fit->alpha) + " (" +
         number_text(s.fit->alpha_z) + " for z)";
}

}  // namespace

std::vector<std::pair<std::string, std::string>> study_summary(const Study& s) {
  std::vector<std::size_t> all(s.passes.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  const std::vector<StudyTask> tasks = study_tasks(s, all);
  // Each key's values over the tasks, from their canonical JSON.
  std::map<std::string, Census> census;
  for (const auto& t : tasks) {
    const auto json = parse_flat_json(to_json(t.p));
    for (const ParamInfo& info : kParameters) {
      const auto it = json.find(std::string(info.key));
      // A key written only when positive is 0 where absent, one written only
      // when not the default is the default; others are not used.
      static const RunParams defaults{};
      const std::string absent = info.hash == InHash::WhenPositive ? "0"
                                 : info.hash == InHash::UnlessDefault && info.get_text != nullptr
                                     ? info.get_text(defaults)
                                     : "";
      count_value(census[std::string(info.key)], it == json.end() ? absent : it->second);
    }
  }
  for (auto& [key, c] : census) {
    sort_census(c);
    if (c.size() == 1 && c.front().first.empty()) c.clear();
  }
  std::erase_if(census, [](const auto& kv) { return kv.second.empty(); });

  const double mu_p_max =
      tasks.empty()
          ? 0.0
          : std::max_element(tasks.begin(), tasks.end(), [](const auto& a, const auto& b) {
              return a.p.friction < b.p.friction;
            })->p.friction;
  std::string axes =
      "Q = " +
      axis_text<double>(
          tasks, [](const RunParams& p) { return p.q; }, number_of) +
      "; I = " +
      axis_text<double, double (*)(const RunParams&), std::greater<double>>(
          tasks, [](const RunParams& p) { return p.inertial; }, inertial_text) +
      "; seeds " +
      axis_text<std::uint64_t>(
          tasks, [](const RunParams& p) { return p.seed; }, integer_of) +
      "; N = " +
      axis_text<std::uint64_t>(
          tasks, [](const RunParams& p) { return std::uint64_t{p.particles}; }, integer_of) +
      "; mu_p = " +
      axis_text<double>(
          tasks, [](const RunParams& p) { return p.friction; }, number_of) +
      (mu_p_max > 0 ? "" : " (frictionless)");

  std::string fixed, per_block;
  for (const ParamInfo& info : kParameters) {
    const std::string key(info.key);
    const auto it = census.find(key);
    if (it == census.end() || kAxisKeys.count(key) || kProtocolKeys.count(key)) continue;
    const std::string unit = info.unit == "1" ? "" : " " + std::string(info.unit);
    std::string& line = it->second.size() == 1 ? fixed : per_block;
    line += (line.empty() ? "" : ", ") + file_key(key) + " " + census_text(it->second, unit);
  }
  return {
      {"campaign", s.name + " (" + s.file + ")" +
                       (s.description.empty() ? std::string() : ": " + s.description)},
      {"passes", passes_text(s, tasks)},
      {"axes", axes},
      {"fixed", fixed.empty() ? "none" : fixed},
      {"stopping", stopping_text(tasks, census)},
      {"chains", chains_text(tasks)},
      {"by block", per_block.empty() ? "none" : per_block},
      {"floors", floors_text(s)},
      {"repair", repair_text(s)},
      {"refine", refine_text(s)},
      {"fit window", fit_text(s)},
  };
}

}  // namespace rodflow::jobrunner
