#include "cli/run_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "cli/checks.hpp"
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
                 "TOML file with the same keys as these options (unknown keys are rejected)");
  // Every number of the parameter vocabulary (run_parameters.hpp), with its
  // meaning, unit and range as help; checked at the boundary (reals finite,
  // integers digits in range: no wrap-around of "-1"), then by validate().
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    const bool task_key = info.key == "q" || info.key == "inertial" || info.key == "seed";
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
  app.add_flag("--dissipation-map", o.dissipation_map,
               "accumulate the dissipation map on the particle surface (Q > 1)");
  app.add_flag("--rod-path", o.force_rod_path,
               "use the general rod path even for Q = 1 (checks the sphere shortcut)");
  app.get_option("--config")->check(non_empty());
}

std::vector<std::string> expand_config(const std::vector<std::string>& args, const CLI::App& app) {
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
      const std::string key = item.fullname();
      const CLI::Option* opt = app.get_option_no_throw("--" + key);
      if (opt == nullptr || key == "config") {
        std::string allowed;
        for (const CLI::Option* o : app.get_options()) {
          const auto& names = o->get_lnames();
          if (names.empty() || names[0] == "help" || names[0] == "config") continue;
          allowed += (allowed.empty() ? "" : ", ") + names[0];
        }
        throw ConfigError("unknown key '" + printable(key) + "' in config file '" +
                          printable(file) + "'; allowed keys: " + allowed);
      }
      if (opt->get_type_size() == 0) {  // a flag
        const std::string v = item.inputs.empty() ? "true" : item.inputs.front();
        if (v == "true" || v == "1") out.push_back("--" + key);
        continue;
      }
      out.push_back("--" + key);
      for (const auto& v : item.inputs) out.push_back(v);
    }
  }
  return out;
}

RunParams finalize(const RunOptions& o, bool check) {
  RunParams p = o.params;
  if (o.log10_inertial) p.inertial_number = std::pow(10.0, *o.log10_inertial);
  if (o.force_rod_path) p.path = PathChoice::Rod;
  if (o.dissipation_map) p.dissipation_map = DissipationMapMode::On;
  if (check) validate(p);
  return p;
}

}  // namespace rodflow::jobrunner
