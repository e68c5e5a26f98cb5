#include "cli/campaign_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "campaign/refine.hpp"
#include "cli/run_options.hpp"
#include "cli/spelling.hpp"
#include "io/text.hpp"
#include "io/toml_reader.hpp"
#include "observe/quantities.hpp"
#include "sim/run_parameters.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

const std::vector<CampaignFileKey>& campaign_file_keys() {
  static const std::vector<CampaignFileKey> keys = {
      {"", "name", "a string", "the study's name (the report's title)", true},
      {"", "description", "a string", "what the study asks, in a sentence or two"},
      {"", "data", "a string",
       "the results CSV of the study (export-results' format), relative to the campaign file: "
       "imported before plan, submit, run, status and report, and written by run after each "
       "task and by export"},
      {"", "defaults", "a table", "run parameters and axes that every block starts from"},
      {"", "pass", "an array of tables ([[pass]])",
       "the order of work: passes run in file order (coarse to fine), each pass's tasks queued "
       "after the last pass's",
       true},
      {"", "fit", "a table", "the fit window (stored as the campaign's fit-window)"},
      {"", "repair", "a table", "a rule that runs a result again (optional)"},
      {"", "floors", "a table",
       "protocol floors every task must meet (optional): a block that breaks one is refused, "
       "naming the task and the floor"},
      {"", "refine", "a table",
       "a target error on a quasi-static value with a CPU budget (optional): after the "
       "passes, `campaign run` runs rounds of `rodflow refine` until every (Q, mu_p) is at "
       "the target or the budget is spent"},
      {"pass", "name", "a string (letters, digits, - and _)",
       "the pass's name (campaign plan --passes NAME,...)", true},
      {"pass", "description", "a string", "what the pass is for"},
      {"pass", "optional", "true or false (false)",
       "an optional pass is planned and run only when named (--passes NAME or --passes all)"},
      {"pass", "block", "an array of tables ([[pass.block]])",
       "the pass's submissions, in order; each is one `rodflow submit`", true},
      {"block", "q", "a number or a list of numbers",
       "aspect ratios (required in the block or "
       "in [defaults])"},
      {"block", "inertial", "a number or a list of numbers > 0", "inertial numbers"},
      {"block", "log10-inertial", "a number or a list of numbers", "log10 of the inertial numbers"},
      {"block", "log10-inertial-range", "[from, to, points]",
       "points values of log10 I evenly spaced from `from` to `to` (both included; points >= 2)"},
      {"block", "seeds", "an integer >= 0 or a list of them (default [1])", "random seeds"},
      {"block", "friction", "a number >= 0 or a list of them (default 0: frictionless)",
       "interparticle friction coefficients mu_p, swept like q"},
      {"block", "warm-start", "true or false (false)",
       "chain each (Q, seed)'s I from the highest down (submit --warm-start)"},
      {"block", "strain-equilibrate-warm", "a number >= 0 (10)",
       "with warm-start: the chained tasks' strain-equilibrate"},
      {"block", "strain-max-warm", "a number in [0, 1e6] (default: strain-max)",
       "with warm-start and target-error: the chained tasks' strain-max"},
      {"block", "strain-steady-min-warm", "a number >= 0 (0)",
       "with warm-start and target-error: the chained tasks' averages never begin before "
       "this strain after the step in I"},
      {"fit", "i-min", "a number in (0, 10] (0.000316)", "smallest I of the fits"},
      {"fit", "i-max", "a number in (0, 10] (0.01)", "largest I of the fits"},
      {"fit", "alpha", "a number in (0, 5] (0.4)",
       "fixed exponent for mu, N1, N2, phi (and, for mu_p > 0, the sliding fraction and "
       "mobilisation)"},
      {"fit", "alpha-z", "a number in (0, 5] (0.5)", "fixed exponent for Z"},
      {"repair", "stop-reason", "max_strain_not_steady or max_strain",
       "the stop reason of the results to run again", true},
      {"repair", "strain-max", "a number in [0, 1e6]",
       "the rerun's strain-max (a fresh packing, the block's parameters otherwise); a result "
       "whose strain-max was already this or more is left as it is",
       true},
      {"floors", "strain-average-rods", "a number >= 0",
       "every task of Q > 1 averages over at least this shear strain"},
      {"floors", "strain-average-spheres", "a number >= 0",
       "every task of Q = 1 averages over at least this shear strain"},
      {"floors", "strain-steady-min-rods", "a number >= 0",
       "a chain's first task of Q > 1 (a fresh packing) never averages before this strain of "
       "its run: its strain-steady-min (automatic stopping) or strain-equilibrate (fixed "
       "protocol) is at least this"},
      {"floors", "strain-steady-min-spheres", "a number >= 0", "the same for Q = 1"},
      {"floors", "strain-steady-min-warm", "a number >= 0",
       "a chained task (a warm start) never averages before this strain after the step in I: "
       "its strain-steady-min (automatic stopping) or strain-equilibrate (fixed protocol) is "
       "at least this"},
      {"refine", "quantity", "one of mu, n1, n2, phi, z",
       "the quantity whose quasi-static value y_c (the I -> 0 fit y = y_c + a I^alpha over "
       "[fit]'s window and exponents) has the target error",
       true},
      {"refine", "target-error-quasistatic", "a number in (0, 1e6]",
       "the error wanted on y_c of every curve (Q, mu_p) of the study (refine "
       "--target-error-quasistatic)",
       true},
      {"refine", "cpu-budget-hours", "a number in (0, 1e9]",
       "CPU-hours the refinement may spend: the CPU of its new seeds (the tasks of the database "
       "outside the passes and the repairs), done and planned; the passes' own CPU is not "
       "counted",
       true},
      {"refine", "max-seeds", "an integer in [1, 1000] (16)",
       "seeds per (Q, I, mu_p) point at most (refine --max-seeds)"},
      {"refine", "strain-steady-min",
       "a number >= 0 (default: that of the point's chain's first task)",
       "with automatic stopping: the new seeds' averages never begin before this strain (refine "
       "--strain-steady-min; held to [floors] strain-steady-min-rods and -spheres)"},
  };
  return keys;
}

namespace {

// The run options of `submit`, as a probe for the keys and their parsing.
struct RunProbe {
  CLI::App app{"campaign file"};
  RunOptions o;
  RunProbe() { add_run_options(app, o, false); }
};

std::vector<std::string> run_keys_of(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::Option* opt : app.get_options()) {
    const auto& names = opt->get_lnames();
    if (!names.empty() && opt->get_group() == kRunGroup) out.push_back(names[0]);
  }
  return out;
}

std::vector<std::string> keys_of(std::string_view section) {
  std::vector<std::string> out;
  for (const auto& k : campaign_file_keys())
    if (k.section == section) out.emplace_back(k.key);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  Study read() {
    TomlValue root;
    try {
      root = read_toml_file(file_);
    } catch (const TomlError& e) {
      throw ParameterError("campaign file " + std::string(e.what()));
    }
    Study s;
    s.file = file_;
    check_keys(root, "", "the top level", keys_of(""));
    s.name = string_of(root, "name", "the top level", true);
    s.description = string_of(root, "description", "the top level", false);
    const std::string data = string_of(root, "data", "the top level", false);
    if (!data.empty()) {
      const fs::path base = fs::path(file_).parent_path();
      s.data = fs::path(data).is_absolute() ? data : (base / data).lexically_normal().string();
    }
    const TomlValue empty;
    const TomlValue* defaults = root.find("defaults");
    if (defaults != nullptr) require_kind(*defaults, TomlValue::Kind::Table, "defaults", "");
    check_block_keys(defaults ? *defaults : empty, "[defaults]");
    if (const TomlValue* floors = root.find("floors")) s.floors = floors_ = read_floors(*floors);
    const TomlValue* passes = root.find("pass");
    if (passes == nullptr || passes->kind != TomlValue::Kind::TableArray || passes->items.empty())
      fail("the top level", "pass", passes ? passes->source_text() : "(none)",
           passes ? passes->line : 0,
           "at least one [[pass]] table, each with a name and [[pass.block]] tables");
    for (std::size_t k = 0; k < passes->items.size(); ++k)
      s.passes.push_back(pass(passes->items[k], k, defaults ? *defaults : empty, s.passes));
    if (const TomlValue* fit = root.find("fit")) s.fit = fit_window(*fit);
    if (const TomlValue* repair = root.find("repair")) s.repair = repair_rule(*repair);
    if (const TomlValue* refine = root.find("refine")) s.refine = refine_rule(*refine, s);
    return s;
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& value,
                         int line, const std::string& allowed) const {
    throw ParameterError("campaign file '" + printable(file_) + "'" +
                         (line > 0 ? ", line " + std::to_string(line) : "") + ", " + where +
                         ": key '" + printable(key) + "' = " + value + ": allowed " + allowed);
  }

  void require_kind(const TomlValue& v, TomlValue::Kind kind, const std::string& key,
                    const std::string& where) const {
    if (v.kind == kind) return;
    TomlValue probe;
    probe.kind = kind;
    fail(where.empty() ? "the top level" : where, key, v.source_text(), v.line, probe.kind_name());
  }

  void check_keys(const TomlValue& table, std::string_view section, const std::string& where,
                  const std::vector<std::string>& allowed) const {
    for (const auto& [k, v] : table.entries) {
      if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
      std::string hint;
      std::size_t best = 3;
      for (const auto& a : allowed)
        if (const std::size_t d = edit_distance(k, a); d < best) {
          best = d;
          hint = "; did you mean '" + a + "'?";
        }
      throw ParameterError(
          "campaign file '" + printable(file_) + "', line " + std::to_string(v.line) + ", " +
          where + ": unknown key '" + printable(k) + "'" + hint + "; allowed keys" +
          (section.empty() ? "" : " of [" + std::string(section) + "]") + ": " + joined(allowed));
    }
  }

  std::vector<std::string> block_keys() const {
    std::vector<std::string> keys = keys_of("block");
    for (const auto& k : run_keys_of(RunProbe().app)) keys.push_back(k);
    return keys;
  }

  void check_block_keys(const TomlValue& t, const std::string& where) const {
    check_keys(t, "", where, block_keys());
  }

  std::string string_of(const TomlValue& t, const std::string& key, const std::string& where,
                        bool required) const {
    const TomlValue* v = t.find(key);
    if (v == nullptr) {
      if (required) fail(where, key, "(none)", t.line, "a string: it is required");
      return "";
    }
    require_kind(*v, TomlValue::Kind::String, key, where);
    return v->text;
  }

  double number_of(const TomlValue& v, const std::string& key, const std::string& where) const {
    if (v.kind != TomlValue::Kind::Integer && v.kind != TomlValue::Kind::Float)
      fail(where, key, v.source_text(), v.line, "a number");
    return v.number;
  }

  bool bool_of(const TomlValue& v, const std::string& key, const std::string& where) const {
    require_kind(v, TomlValue::Kind::Boolean, key, where);
    return v.text == "true";
  }

  // A number or an array of numbers.
  std::vector<double> numbers_of(const TomlValue& v, const std::string& key,
                                 const std::string& where) const {
    if (v.kind != TomlValue::Kind::Array) return {number_of(v, key, where)};
    if (v.items.empty()) fail(where, key, "[]", v.line, "a number or a non-empty list of numbers");
    std::vector<double> out;
    for (const auto& x : v.items) {
      if (x.kind != TomlValue::Kind::Integer && x.kind != TomlValue::Kind::Float)
        fail(where, key, v.source_text(), v.line,
             "a number or a list of numbers ('" + x.source_text() + "' is " + x.kind_name() + ")");
      out.push_back(x.number);
    }
    return out;
  }

  // The block's value of a key, else the defaults'.
  static const TomlValue* lookup(const TomlValue& block, const TomlValue& defaults,
                                 const std::string& key) {
    const TomlValue* v = block.find(key);
    return v ? v : defaults.find(key);
  }

  // Where a key's value comes from: the block, or [defaults].
  static std::string origin(const TomlValue& b, const std::string& key, const std::string& where) {
    return b.find(key) ? where : std::string("[defaults]");
  }

  // One run parameter `k` (value v, given at `at`) as the arguments of the
  // option of `submit`, parsed and range-checked by a probe of its options.
  std::vector<std::string> run_argument(const std::string& k, const TomlValue* v,
                                        const std::string& at) const {
    RunProbe probe;
    const CLI::Option* opt = probe.app.get_option("--" + k);
    std::vector<std::string> one;
    if (opt->get_expected_max() == 0) {
      if (bool_of(*v, k, at)) one.push_back("--" + k);
    } else {
      if (v->kind == TomlValue::Kind::Array || v->kind == TomlValue::Kind::Table ||
          v->kind == TomlValue::Kind::TableArray || v->kind == TomlValue::Kind::Boolean)
        fail(at, k, v->source_text(), v->line,
             "one value (" + opt->get_type_name() + "): " + opt->get_description());
      one = {"--" + k, v->text};
    }
    try {
      std::vector<std::string> rev(one.rbegin(), one.rend());
      probe.app.parse(rev);
    } catch (const CLI::ParseError& e) {
      fail(at, k, v->source_text(), v->line, "by the option --" + k + " (" + e.what() + ")");
    }
    // The parameter's own range or names, here, where the key and its line
    // are known.
    std::string json_key = k;
    std::replace(json_key.begin(), json_key.end(), '-', '_');
    const ParamInfo* info = find_parameter(json_key);
    if (info != nullptr && info->kind == ParamKind::Choice) {
      RunParams probe_params;
      if (!info->set_text(probe_params, v->text))
        fail(at, k, v->source_text(), v->line, info->choices());
    }
    if (info != nullptr && (info->kind == ParamKind::Real || info->kind == ParamKind::Integer)) {
      try {
        check_range(*info, get_number(probe.o.params, *info));
      } catch (const ParameterError&) {
        fail(at, k, v->source_text(), v->line, range_text(*info));
      }
    }
    return one;
  }

  // The run parameters: the block's keys over the defaults', as the
  // options of `submit`, parsed and checked by its own code.
  RunParams block_parameters(const TomlValue& b, const TomlValue& d,
                             const std::string& where) const {
    const auto run_keys = run_keys_of(RunProbe().app);
    std::vector<std::pair<std::string, const TomlValue*>> given;
    for (const auto& k : run_keys)
      if (const TomlValue* v = lookup(b, d, k)) given.emplace_back(k, v);
    std::vector<std::string> args;
    for (const auto& [k, v] : given) {
      const std::vector<std::string> one = run_argument(k, v, origin(b, k, where));
      args.insert(args.end(), one.begin(), one.end());
    }
    RunProbe probe;
    std::vector<std::string> rev(args.rbegin(), args.rend());
    probe.app.parse(rev);  // each one parsed above
    return finalize(probe.o, false);
  }

  // I: the block's own keys replace the defaults' (whichever of the three).
  std::vector<double> inertial_axis(const TomlValue& b, const TomlValue& d,
                                    const std::string& where) const {
    const char* i_keys[] = {"inertial", "log10-inertial", "log10-inertial-range"};
    const TomlValue* from = &b;
    std::string from_where = where;
    if (!b.find(i_keys[0]) && !b.find(i_keys[1]) && !b.find(i_keys[2])) {
      from = &d;
      from_where = "[defaults]";
    }
    int given_i = 0;
    for (const char* k : i_keys) given_i += from->find(k) ? 1 : 0;
    if (given_i > 1)
      fail(from_where, "inertial", "(several)", from->line,
           "one of inertial, log10-inertial, log10-inertial-range");
    std::vector<double> inertial;
    if (const TomlValue* v = from->find("inertial")) {
      inertial = numbers_of(*v, "inertial", from_where);
    } else if (const TomlValue* v = from->find("log10-inertial")) {
      for (double l : numbers_of(*v, "log10-inertial", from_where))
        inertial.push_back(std::pow(10.0, l));
    } else if (const TomlValue* v = from->find("log10-inertial-range")) {
      const auto x = numbers_of(*v, "log10-inertial-range", from_where);
      if (x.size() != 3 || x[2] < 2 || x[2] != std::floor(x[2]) || x[2] > 1000)
        fail(from_where, "log10-inertial-range", v->source_text(), v->line,
             "[from, to, points] with an integer number of points in [2, 1000]");
      const int n = static_cast<int>(x[2]);
      for (int k = 0; k < n; ++k) {
        // The ends exactly as written; the points between evenly spaced.
        const double l = k == n - 1 ? x[1] : x[0] + (x[1] - x[0]) * k / (n - 1);
        inertial.push_back(std::pow(10.0, l));
      }
    } else {
      fail(where, "inertial", "(none)", b.line,
           "inertial, log10-inertial or log10-inertial-range, in the block or [defaults]");
    }
    return inertial;
  }

  // The seeds key, else the run parameters' seed.
  std::vector<std::uint64_t> seeds_axis(const TomlValue& b, const TomlValue& d,
                                        const std::string& where, std::uint64_t base_seed) const {
    std::vector<std::uint64_t> seeds;
    if (const TomlValue* v = lookup(b, d, "seeds")) {
      const std::string at = origin(b, "seeds", where);
      for (double s : numbers_of(*v, "seeds", at)) {
        if (s < 0 || s != std::floor(s) || s > 9e15)
          fail(at, "seeds", v->source_text(), v->line, "integers >= 0");
        seeds.push_back(static_cast<std::uint64_t>(s));
      }
    } else {
      seeds.push_back(base_seed);
    }
    return seeds;
  }

  // A warm-start strain (key) in the range of run parameter `param`; out
  // left as it is when the key is not given.
  void warm_strain(const TomlValue& b, const TomlValue& d, const std::string& where,
                   const char* key, const char* param, double& out) const {
    const TomlValue* v = lookup(b, d, key);
    if (v == nullptr) return;
    const std::string at = origin(b, key, where);
    out = number_of(*v, key, at);
    try {
      check_range(*find_parameter(param), out);
    } catch (const ParameterError&) {
      fail(at, key, v->source_text(), v->line, range_text(*find_parameter(param)));
    }
  }

  // Every task, validated now: a bad one is refused with the block named.
  void check_block_tasks(const SubmitRequest& r, const TomlValue& b,
                         const std::string& where) const {
    std::vector<PlannedTask> tasks;
    try {
      tasks = expand_submission(r);
    } catch (const ParameterError& e) {
      throw ParameterError("campaign file '" + printable(file_) + "', line " +
                           std::to_string(b.line) + ", " + where + ": " + e.what());
    }
    for (const PlannedTask& t : tasks) check_floors(t, b, where);
  }

  SubmitRequest block(const TomlValue& b, const TomlValue& d, const std::string& where) const {
    check_block_keys(b, where);
    SubmitRequest r;
    r.base = block_parameters(b, d, where);

    // The axes.
    const TomlValue* q = lookup(b, d, "q");
    if (q == nullptr)
      fail(where, "q", "(none)", b.line, "aspect ratios, in the block or [defaults]");
    r.q = numbers_of(*q, "q", origin(b, "q", where));
    r.inertial = inertial_axis(b, d, where);
    r.seeds = seeds_axis(b, d, where, r.base.seed);
    if (const TomlValue* v = lookup(b, d, "friction"))
      r.friction = numbers_of(*v, "friction", origin(b, "friction", where));
    if (const TomlValue* v = lookup(b, d, "warm-start"))
      r.warm_start = bool_of(*v, "warm-start", origin(b, "warm-start", where));
    warm_strain(b, d, where, "strain-equilibrate-warm", "strain_equilibrate",
                r.strain_equilibrate_warm);
    warm_strain(b, d, where, "strain-max-warm", "strain_max", r.strain_max_warm);
    warm_strain(b, d, where, "strain-steady-min-warm", "strain_steady_min",
                r.strain_steady_min_warm);
    check_block_tasks(r, b, where);
    return r;
  }

  // The protocol floors ([floors]) a block's tasks must meet.
  StudyFloors read_floors(const TomlValue& t) const {
    require_kind(t, TomlValue::Kind::Table, "floors", "");
    check_keys(t, "floors", "[floors]", keys_of("floors"));
    StudyFloors f;
    const auto field = [&](const char* key, double& out) {
      const TomlValue* v = t.find(key);
      if (v == nullptr) return;
      out = number_of(*v, key, "[floors]");
      if (!(out >= 0.0 && std::isfinite(out)))
        fail("[floors]", key, v->source_text(), v->line, "a shear strain >= 0");
    };
    field("strain-average-rods", f.strain_average_rods);
    field("strain-average-spheres", f.strain_average_spheres);
    field("strain-steady-min-rods", f.steady_min_rods);
    field("strain-steady-min-spheres", f.steady_min_spheres);
    field("strain-steady-min-warm", f.steady_min_warm);
    return f;
  }

  void check_floors(const PlannedTask& t, const TomlValue& b, const std::string& where) const {
    const RunParams& p = t.p;
    const bool rod = p.q > 1.0;
    const std::string task = "the task Q = " + number_text(p.q) +
                             ", I = " + number_text(p.inertial, "%.4g") + ", seed " +
                             std::to_string(p.seed);
    const double average = rod ? floors_.strain_average_rods : floors_.strain_average_spheres;
    if (p.strain_average < average)
      fail(where, "strain-average", number_text(p.strain_average), b.line,
           "at least " + number_text(average) + " for " + task + " ([floors] strain-average-" +
               (rod ? "rods" : "spheres") + ")");
    // Where the task's averages may begin: its strain-steady-min (automatic
    // stopping) or strain-equilibrate (fixed protocol).
    const bool automatic = p.target_error > 0;
    const double begins = automatic ? p.strain_steady_min : p.strain_equilibrate;
    if (t.has_parent) {  // a chained task starts from its parent's steady state
      if (begins < floors_.steady_min_warm)
        fail(where, automatic ? "strain-steady-min-warm" : "strain-equilibrate-warm",
             number_text(begins), b.line,
             "at least " + number_text(floors_.steady_min_warm) + " for " + task +
                 ", a chained task (the response to the step in I; [floors] "
                 "strain-steady-min-warm)");
      return;
    }
    const double wait = rod ? floors_.steady_min_rods : floors_.steady_min_spheres;
    if (begins < wait)
      fail(where, automatic ? "strain-steady-min" : "strain-equilibrate", number_text(begins),
           b.line,
           "at least " + number_text(wait) + " for " + task +
               ", a chain's first task (a fresh packing; [floors] strain-steady-min-" +
               (rod ? "rods" : "spheres") + ")");
  }

  StudyFloors floors_;

  StudyPass pass(const TomlValue& p, std::size_t index, const TomlValue& defaults,
                 const std::vector<StudyPass>& before) const {
    const std::string where0 = "[[pass]] " + std::to_string(index + 1);
    check_keys(p, "pass", where0, keys_of("pass"));
    StudyPass out;
    out.name = string_of(p, "name", where0, true);
    const bool name_ok =
        !out.name.empty() && out.name != "all" &&
        std::all_of(out.name.begin(), out.name.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
        });
    if (!name_ok)
      fail(where0, "name", "\"" + printable(out.name) + "\"", p.find("name")->line,
           "a name of letters, digits, - and _ (not 'all')");
    for (const auto& b : before)
      if (b.name == out.name)
        fail(where0, "name", "\"" + printable(out.name) + "\"", p.find("name")->line,
             "a name no other pass has");
    const std::string where = "pass '" + out.name + "'";
    out.description = string_of(p, "description", where, false);
    if (const TomlValue* v = p.find("optional")) out.optional = bool_of(*v, "optional", where);
    const TomlValue* blocks = p.find("block");
    if (blocks == nullptr || blocks->kind != TomlValue::Kind::TableArray || blocks->items.empty())
      fail(where, "block", blocks ? blocks->source_text() : "(none)",
           blocks ? blocks->line : p.line, "at least one [[pass.block]] table after the [[pass]]");
    for (std::size_t k = 0; k < blocks->items.size(); ++k) {
      const std::string bw = where + " block " + std::to_string(k + 1);
      out.blocks.push_back(block(blocks->items[k], defaults, bw));
      out.block_names.push_back(bw + " (line " + std::to_string(blocks->items[k].line) + ")");
    }
    return out;
  }

  FitWindow fit_window(const TomlValue& t) const {
    require_kind(t, TomlValue::Kind::Table, "fit", "");
    check_keys(t, "fit", "[fit]", keys_of("fit"));
    FitWindow w;
    const auto field = [&](const char* key, double& out, double lo, double hi) {
      const TomlValue* v = t.find(key);
      if (v == nullptr) return;
      out = number_of(*v, key, "[fit]");
      if (!(out > lo && out <= hi))
        fail("[fit]", key, v->source_text(), v->line,
             "a number in (" + number_text(lo) + ", " + number_text(hi) + "]");
    };
    field("i-min", w.i_min, 0.0, 10.0);
    field("i-max", w.i_max, 0.0, 10.0);
    field("alpha", w.alpha, 0.0, 5.0);
    field("alpha-z", w.alpha_z, 0.0, 5.0);
    if (!(w.i_min < w.i_max))
      fail("[fit]", "i-min", number_text(w.i_min), t.line,
           "i-min < i-max (i-max is " + number_text(w.i_max) + ")");
    return w;
  }

  RepairRule repair_rule(const TomlValue& t) const {
    require_kind(t, TomlValue::Kind::Table, "repair", "");
    check_keys(t, "repair", "[repair]", keys_of("repair"));
    RepairRule r;
    r.stop_reason = string_of(t, "stop-reason", "[repair]", true);
    if (r.stop_reason != "max_strain_not_steady" && r.stop_reason != "max_strain")
      fail("[repair]", "stop-reason", "\"" + printable(r.stop_reason) + "\"",
           t.find("stop-reason")->line, "max_strain_not_steady or max_strain");
    const TomlValue* v = t.find("strain-max");
    if (v == nullptr) fail("[repair]", "strain-max", "(none)", t.line, "a number: it is required");
    r.strain_max = number_of(*v, "strain-max", "[repair]");
    const ParamInfo& info = *find_parameter("strain_max");
    try {
      check_range(info, r.strain_max);
    } catch (const ParameterError&) {
      fail("[repair]", "strain-max", v->source_text(), v->line, range_text(info));
    }
    return r;
  }

  // [refine]: refine's target, budget and options (the fit: [fit]).
  StudyRefine refine_rule(const TomlValue& t, const Study& s) const {
    require_kind(t, TomlValue::Kind::Table, "refine", "");
    check_keys(t, "refine", "[refine]", keys_of("refine"));
    StudyRefine r;
    r.quantity = string_of(t, "quantity", "[refine]", true);
    if (!refine_quantity_allowed(r.quantity))
      fail("[refine]", "quantity", "\"" + printable(r.quantity) + "\"", t.find("quantity")->line,
           "one of " + refine_quantities() + " (a quantity with a quasi-static fit)");
    const auto required_number = [&](const char* key, double hi, const char* hi_text) {
      const TomlValue* v = t.find(key);
      if (v == nullptr) fail("[refine]", key, "(none)", t.line, "a number: it is required");
      const double x = number_of(*v, key, "[refine]");
      if (!(x > 0 && x <= hi))
        fail("[refine]", key, v->source_text(), v->line,
             "a number in (0, " + std::string(hi_text) + "]");
      return x;
    };
    r.target_error = required_number("target-error-quasistatic", 1e6, "1e6");
    r.cpu_budget_hours = required_number("cpu-budget-hours", 1e9, "1e9");
    if (const TomlValue* v = t.find("max-seeds")) {
      const double n = number_of(*v, "max-seeds", "[refine]");
      if (v->kind != TomlValue::Kind::Integer || n < 1 || n > 1000)
        fail("[refine]", "max-seeds", v->source_text(), v->line, "an integer in [1, 1000]");
      r.max_seeds = static_cast<int>(n);
    }
    if (const TomlValue* v = t.find("strain-steady-min")) {
      const double x = number_of(*v, "strain-steady-min", "[refine]");
      if (!(x >= 0 && std::isfinite(x)))
        fail("[refine]", "strain-steady-min", v->source_text(), v->line, "a shear strain >= 0");
      // A wait of automatic stopping: the fixed protocol has none.
      for (std::size_t k = 0; k < s.passes.size(); ++k)
        for (std::size_t j = 0; j < s.passes[k].blocks.size(); ++j)
          if (!(s.passes[k].blocks[j].base.target_error > 0))
            fail("[refine]", "strain-steady-min", v->source_text(), v->line,
                 "only where every task stops automatically (target-error > 0); " +
                     s.passes[k].block_names[j] + " has the fixed protocol");
      // The new seeds are fresh packings: the floors of a chain's first task.
      bool rods = false, spheres = false;
      for (const auto& p : s.passes)
        for (const auto& b : p.blocks)
          for (double q : b.q) (q > 1.0 ? rods : spheres) = true;
      double floor = 0.0;
      std::string which;
      if (rods && floors_.steady_min_rods > floor) {
        floor = floors_.steady_min_rods;
        which = "rods";
      }
      if (spheres && floors_.steady_min_spheres > floor) {
        floor = floors_.steady_min_spheres;
        which = "spheres";
      }
      if (x < floor)
        fail("[refine]", "strain-steady-min", v->source_text(), v->line,
             "at least " + number_text(floor) +
                 ": the new seeds are fresh packings ([floors] strain-steady-min-" + which + ")");
      r.strain_steady_min = x;
    }
    return r;
  }

  std::string file_;
};

}  // namespace

std::vector<std::string> campaign_run_keys() { return run_keys_of(RunProbe().app); }

Study read_campaign_file(const std::string& file) { return Reader(file).read(); }

std::string campaign_schema_markdown() {
  const auto section = [](std::string_view name) {
    std::string s = "| key | value | meaning |\n|---|---|---|\n";
    for (const auto& k : campaign_file_keys())
      if (k.section == name)
        s += "| `" + std::string(k.key) + "`" + (k.required ? " (required)" : "") + " | " +
             std::string(k.value) + " | " + std::string(k.meaning) + " |\n";
    return s;
  };
  std::string out =
      "A campaign file states a study in TOML: its name, the run parameters every task starts "
      "from (`[defaults]`), the order of work as passes of blocks (`[[pass]]`, "
      "`[[pass.block]]`: each block is one `rodflow submit`, so the same parameters give the "
      "same task hashes), the fit window (`[fit]`), a repair rule (`[repair]`), protocol floors "
      "(`[floors]`) and a target error on a quasi-static value (`[refine]`). `rodflow "
      "campaign plan|submit|run|status|report|export|import FILE --db DB` work on it "
      "([the guide](../guide/campaign-files.md)). Every key is checked: an unknown key, a value "
      "of the wrong kind or out of range is refused (exit 2) with the file, the line, the key, "
      "the value and what is allowed, before anything is written.\n\n"
      "The TOML read: comments, `key = value`, strings, integers, floats, true and false, "
      "arrays (over several lines too), `[table]` and `[[array of tables]]`. Dotted keys, "
      "inline tables and dates are refused with their line.\n\n"
      "```toml\n"
      "name = \"two-points\"\n"
      "[defaults]\n"
      "particles = 150\n"
      "[[pass]]\n"
      "name = \"first\"\n"
      "[[pass.block]]\n"
      "q = [1, 2]\n"
      "log10-inertial = [-1]\n"
      "```\n\n";
  out += "## The top level\n\n" + section("");
  out += "\n## `[defaults]` and `[[pass.block]]`\n\n";
  out +=
      "A block is one `rodflow submit`: its keys over those of `[defaults]` (a block's own "
      "`inertial`, `log10-inertial` or `log10-inertial-range` replaces any of the three in "
      "`[defaults]`). The axes and the chain:\n\n" +
      section("block");
  out +=
      "\nand every run parameter, spelled as the option of `submit` without the dashes "
      "(meaning, unit and range in [parameters.md](parameters.md); a switch takes true or "
      "false):\n\n";
  std::string keys;
  for (const auto& k : campaign_run_keys()) keys += (keys.empty() ? "" : ", ") + ("`" + k + "`");
  out += keys + ".\n";
  out += "\n## `[[pass]]`\n\n" + section("pass");
  out += "\n## `[fit]`\n\n" + section("fit");
  out += "\n## `[repair]`\n\n" + section("repair");
  out += "\n## `[floors]`\n\n" + section("floors");
  out +=
      "\n## `[refine]`\n\n"
      "What `rodflow refine` does, as part of the plan: once every task of the passes (and "
      "the repairs) is done, `campaign run` fits each curve (Q, mu_p) of the study over "
      "[fit]'s window, and where the error of y_c is above the target adds seeds (fresh "
      "packings with a task's parameters at its point) where they reduce it most per CPU "
      "second, runs them, fits again, until every curve is at the target, the budget is spent "
      "or no seed fits it. `campaign plan` and `campaign status` show each curve's error and "
      "the next round.\n\n" +
      section("refine");
  return out;
}

}  // namespace rodflow::jobrunner
