#include "cli/vocabulary_commands.hpp"

#include <cstdio>
#include <memory>
#include <string>

#include "campaign/vocabulary.hpp"
#include "io/json_writer.hpp"
#include "io/text.hpp"
#include "observe/quantities.hpp"
#include "sim/run_parameters.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

namespace {

std::string roles(const db::QuantityColumn& q, bool axis) {
  if (axis) return "the abscissa of the series in output.h5";
  std::string r;
  auto add = [&](const std::string& s) { r += (r.empty() ? "" : "; ") + s; };
  if (!q.column.empty()) add("results column " + q.column + " (+ _err)");
  if (q.applies == "rods") add("Q > 1 only");
  if (q.applies == "friction") add("friction > 0 only");
  if (q.target) add("target quantity");
  if (q.fit == "alpha") add("fitted (alpha)");
  if (q.fit == "alpha_z") add("fitted (alpha_z)");
  if (q.column.empty()) add("output.h5 series and extra_json only");
  return r;
}

// `rodflow quantities`: the vocabulary as a table (format "table"), a
// Markdown table ("markdown", the README's), or JSON ("json"). Exit code.
int print_quantities(const std::string& format) {
  const auto list = quantity_columns();
  auto axis = [](std::size_t k) {
    return observe::kQuantities[k].sampling == observe::Sampling::Axis;
  };
  if (format == "markdown") {
    std::printf("| name | unit | meaning | where |\n|---|---|---|---|\n");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& q = list[k];
      std::printf("| `%s` | %s | %s | %s |\n", q.name.c_str(), q.unit.c_str(), q.meaning.c_str(),
                  roles(q, axis(k)).c_str());
    }
  } else if (format == "json") {
    std::printf("[");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& q = list[k];
      JsonObject j;
      j.string("name", q.name).string("column", q.column).string("unit", q.unit);
      j.string("symbol", q.symbol).string("meaning", q.meaning).string("applies", q.applies);
      j.string("fit", q.fit).integer("target", q.target ? 1 : 0);
      std::printf("%s%s", k ? ",\n" : "\n", j.str().c_str());
    }
    std::printf("\n]\n");
  } else if (format == "table") {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& q = list[k];
      std::printf("%-12s %-26s %s [%s]\n", q.name.c_str(), q.unit.c_str(), q.meaning.c_str(),
                  roles(q, axis(k)).c_str());
    }
  } else {
    throw ParameterError("--format '" + format + "' is not allowed: table, markdown or json");
  }
  return 0;
}

std::string default_text(const ParamInfo& info) {
  const RunParams d;
  switch (info.kind) {
    case ParamKind::Real:
      return shortest_number(get_number(d, info));
    case ParamKind::Integer:
      return std::to_string(get_integer(d, info));
    case ParamKind::Switch:
    case ParamKind::Choice:
      return info.get_text(d);
  }
  return "";
}

std::string allowed_text(const ParamInfo& info) {
  if (info.kind == ParamKind::Choice) return info.choices();  // names, no range
  return range_text(info);
}

const char* hash_text(const ParamInfo& info) {
  switch (info.hash) {
    case InHash::Always:
      return "always";
    case InHash::WithTargetError:
      return "with target_error > 0";
    case InHash::WhenPositive:
      return "when > 0";
    case InHash::WithFriction:
      return "with friction > 0";
    case InHash::UnlessDefault:
      return "when not the default";
  }
  return "";
}

std::string option_text(const ParamInfo& info) {
  return info.flag.empty() ? option_name(info) : std::string(info.flag);
}

// `rodflow parameters`: the run parameters (key, option, unit, default,
// allowed range, hash rule, meaning) as "table", "markdown" or "json".
int print_parameters(const std::string& format) {
  if (format == "markdown") {
    std::printf(
        "| key | option | unit | default | allowed | in the task hash | meaning |\n"
        "|---|---|---|---|---|---|---|\n");
    for (const auto& p : kParameters)
      std::printf("| `%s` | `%s` | %s | %s | %s | %s | %s |\n", std::string(p.key).c_str(),
                  option_text(p).c_str(), std::string(p.unit).c_str(), default_text(p).c_str(),
                  allowed_text(p).c_str(), hash_text(p), std::string(p.meaning).c_str());
  } else if (format == "json") {
    std::printf("[");
    for (std::size_t k = 0; k < kParameters.size(); ++k) {
      const auto& p = kParameters[k];
      JsonObject j;
      j.string("key", std::string(p.key)).string("option", option_text(p));
      j.string("unit", std::string(p.unit)).string("default", default_text(p));
      j.string("allowed", allowed_text(p)).string("hash", hash_text(p));
      j.string("meaning", std::string(p.meaning));
      std::printf("%s%s", k ? ",\n" : "\n", j.str().c_str());
    }
    std::printf("\n]\n");
  } else if (format == "table") {
    for (const auto& p : kParameters)
      std::printf("%-19s %-10s default %-8s allowed %s\n", std::string(p.key).c_str(),
                  std::string(p.unit).c_str(), default_text(p).c_str(), allowed_text(p).c_str());
  } else {
    throw ParameterError("--format '" + format + "' is not allowed: table, markdown or json");
  }
  return 0;
}

}  // namespace

void add_quantities_command(Commands& commands) {
  auto format = std::make_shared<std::string>("table");
  CLI::App* app = commands.app().add_subcommand(
      "quantities", "the output quantities: name, unit, meaning, results column, roles");
  app->add_option("--format", *format, "table, markdown or json")->capture_default_str();
  commands.add({app, [format] { return print_quantities(*format); }, nullptr, {}});
}

void add_parameters_command(Commands& commands) {
  auto format = std::make_shared<std::string>("table");
  CLI::App* app = commands.app().add_subcommand(
      "parameters", "the run parameters: key, option, unit, default, range, hash rule");
  app->add_option("--format", *format, "table, markdown or json")->capture_default_str();
  commands.add({app, [format] { return print_parameters(*format); }, nullptr, {}});
}

}  // namespace rodflow::jobrunner
