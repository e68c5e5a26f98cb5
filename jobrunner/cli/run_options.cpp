#include "cli/run_options.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cli/checks.hpp"
#include "cli/spelling.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "sim/run_parameters.hpp"

namespace rodflow::jobrunner {

void add_run_options(CLI::App& app, RunOptions& o, bool task_keys) {
  RunParams& p = o.params;
  // A repeated option takes the last value: command-line options given after
  // --config override the file's keys (see expand_config).
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--config", o.config_file,
                 "TOML file of run parameters, keys spelled as these options without the "
                 "dashes (unknown keys are rejected)");
  // The options a config file may set, listed apart in --help.
  app.option_defaults()->group(kRunGroup);
  // Every number of the parameter vocabulary (run_parameters.hpp), with its
  // meaning, unit and range as help; checked at the boundary (reals finite,
  // integers digits in range: no wrap-around of "-1"), then by validate().
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    const bool task_key =
        info.key == "q" || info.key == "inertial" || info.key == "seed" || info.key == "friction";
    if (task_key && !task_keys) continue;  // submit takes lists of these
    const std::string range = range_text(info);
    const std::string help =
        std::string(info.meaning) + " (" +
        (range.empty() ? "unit " + std::string(info.unit) : "allowed " + range) + ")";
    CLI::Option* opt = std::visit(
        [&](auto m) -> CLI::Option* {
          if constexpr (std::is_same_v<decltype(m), std::monostate>) {
            return nullptr;
          } else {
            return app.add_option(option_name(info), p.*m, help)->capture_default_str();
          }
        },
        info.member);
    if (info.kind == ParamKind::Real) {
      opt->check(finite_real());
    } else {
      const long long hi =
          info.hi.value >= 9.2e18 ? kMaxSeed : static_cast<long long>(info.hi.value);
      opt->check(integer_in(static_cast<long long>(info.lo.value), hi));
    }
    if (info.key == "inertial") {
      auto* log_inertial =
          app.add_option("--log10-inertial", o.log10_inertial, "log10 of the inertial number");
      log_inertial->check(finite_real());
      opt->excludes(log_inertial);
    }
  }
  app.add_option("--target-quantity", p.target_quantity,
                 "quantity of --target-error: " + observe::joined_names(observe::is_target))
      ->capture_default_str();
  // The Choice parameters without an option of their own above (path:
  // --rod-path; target_quantity): --key NAME, a name not allowed refused with
  // the allowed ones.
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Choice || !info.flag.empty() || info.key == "target_quantity")
      continue;
    const ParamInfo* entry = &info;
    app.add_option(option_name(info), o.choices[std::string(info.key)],
                   std::string(info.meaning) + " (allowed " + info.choices() + "; default " +
                       info.get_text(RunParams{}) + ")")
        ->check(CLI::Validator(
            [entry](std::string& v) -> std::string {
              RunParams probe;
              if (entry->set_text(probe, v)) return "";
              return std::string(entry->label) + " = '" + v + "' is not allowed: one of " +
                     entry->choices();
            },
            "NAME"));
  }
  app.add_flag("--dissipation-map", o.dissipation_map,
               "accumulate the dissipation map on the particle surface (Q > 1)");
  app.add_flag("--rod-path", o.force_rod_path,
               "use the general rod path even for Q = 1 (checks the sphere shortcut)");
  app.get_option("--config")->check(non_empty());
  app.option_defaults()->group("Options");
}

namespace {

// Where each option that a config file set came from (the last
// expand_config), for the message of a bad value (config_source).
struct ConfigOrigin {
  std::string option, value, file, key;
};
std::vector<ConfigOrigin>& config_origins() {
  static std::vector<ConfigOrigin> origins;
  return origins;
}

std::string allowed_config_keys(const CLI::App& app) {
  std::string allowed;
  for (const CLI::Option* o : app.get_options()) {
    const auto& names = o->get_lnames();
    if (names.empty() || o->get_group() != kRunGroup) continue;
    allowed += (allowed.empty() ? "" : ", ") + names[0];
  }
  return allowed;
}

}  // namespace

std::vector<std::string> config_files_read() {
  std::vector<std::string> files;
  for (const ConfigOrigin& o : config_origins())
    if (std::find(files.begin(), files.end(), o.file) == files.end()) files.push_back(o.file);
  return files;
}

std::string config_source(const std::string& message) {
  // CLI11 words a bad value as "--option: ..."; the last setting wins.
  const auto& origins = config_origins();
  for (auto o = origins.rbegin(); o != origins.rend(); ++o)
    if (message.find("--" + o->option + ":") != std::string::npos ||
        message.find("--" + o->option + " ") != std::string::npos)
      return "key '" + o->key + "' of config file '" + printable(o->file) + "' (value '" +
             printable(o->value) + "')";
  return "";
}

std::vector<std::string> expand_config(const std::vector<std::string>& args, const CLI::App& app) {
  config_origins().clear();
  std::vector<std::string> out;
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string file;
    if (args[k] == "--config") {
      if (k + 1 >= args.size()) throw ConfigError("--config needs a file name");
      file = args[++k];
    } else if (args[k].rfind("--config=", 0) == 0) {
      file = args[k].substr(9);
    } else {
      out.push_back(args[k]);
      continue;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw ConfigError("cannot read config file '" + printable(file) +
                        "': " + std::strerror(errno));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (const auto nul = text.find('\0'); nul != std::string::npos)
      throw ConfigError("config file '" + printable(file) +
                        "' is not a text file (a NUL byte at offset " + std::to_string(nul) +
                        "); expected TOML keys as in the README");
    std::istringstream text_in(text);
    std::vector<CLI::ConfigItem> items;
    try {
      items = CLI::ConfigTOML().from_config(text_in);
    } catch (const std::exception& e) {
      throw ConfigError("cannot parse config file '" + printable(file) +
                        "': " + printable(e.what()));
    }
    for (const auto& item : items) {
      if (item.name == "++" || item.name == "--") continue;  // section markers
      std::string key = item.fullname();
      // The JSON spelling (strain_equilibrate) is read as the option's
      // (strain-equilibrate), with a note.
      if (const std::string dashed = dashed_spelling(app, key); !dashed.empty()) {
        std::fprintf(stderr,
                     "rodflow: note: key '%s' of config file '%s' read as '%s' (keys are "
                     "spelled as the options, with dashes)\n",
                     printable(key).c_str(), printable(file).c_str(), dashed.c_str());
        key = dashed;
      }
      const CLI::Option* opt = app.get_option_no_throw("--" + key);
      if (opt == nullptr || opt->get_group() != kRunGroup) {
        const auto near = opt == nullptr ? nearest_options(app, key) : std::vector<std::string>{};
        std::string hint;
        for (const std::string& n : near)
          if (app.get_option_no_throw("--" + n)->get_group() == kRunGroup && hint.empty())
            hint = "; did you mean '" + n + "'?";
        throw ConfigError((opt == nullptr ? "unknown key '" : "key '") + printable(key) +
                          "' in config file '" + printable(file) + "'" +
                          (opt == nullptr ? "" : " is not a run parameter") + hint +
                          "; allowed keys: " + allowed_config_keys(app));
      }
      if (opt->get_expected_max() == 0) {  // a flag: true / false
        const std::string v = item.inputs.empty() ? "true" : item.inputs.front();
        if (item.inputs.size() > 1 || (v != "true" && v != "false" && v != "1" && v != "0"))
          throw ConfigError("key '" + key + "' in config file '" + printable(file) +
                            "' is a switch: its value must be true or false, not '" + printable(v) +
                            "'");
        if (v == "true" || v == "1") out.push_back("--" + key);
        continue;
      }
      std::string value;
      if (item.inputs.size() > 1) {
        // A TOML array: a comma list where the option takes one (submit's
        // --q, --seeds, --inertial); refused where it takes one number.
        if (opt->get_type_name() != "TEXT")
          throw ConfigError("key '" + key + "' in config file '" + printable(file) +
                            "' is a list; it takes one value (" + opt->get_type_name() + ")");
        for (const auto& v : item.inputs) value += (value.empty() ? "" : ",") + v;
      } else if (item.inputs.size() == 1) {
        value = item.inputs.front();
      }
      out.push_back("--" + key);
      out.push_back(value);
      config_origins().push_back({key, value, file, item.fullname()});
    }
  }
  return out;
}

RunParams finalize(const RunOptions& o, bool check) {
  RunParams p = o.params;
  if (o.log10_inertial) p.inertial = std::pow(10.0, *o.log10_inertial);
  if (o.force_rod_path) p.path = PathChoice::Rod;
  if (o.dissipation_map) p.dissipation_map = DissipationMapMode::On;
  for (const auto& [key, name] : o.choices) {
    if (name.empty()) continue;
    const ParamInfo* info = find_parameter(key);
    if (info == nullptr || !info->set_text(p, name))
      throw ParameterError(key + " = '" + name + "' is not allowed: one of " +
                           (info != nullptr ? info->choices() : std::string("(unknown key)")));
  }
  if (check) validate(p);
  return p;
}

}  // namespace rodflow::jobrunner
