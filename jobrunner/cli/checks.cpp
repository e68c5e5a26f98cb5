#include "cli/checks.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "exec/task_runner.hpp"
#include "io/text.hpp"
#include "sim/run_parameters.hpp"

namespace rodflow::jobrunner {

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range =
      "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::string bad = "'" + printable(text) + "' is not allowed: " + range;
        if (text.empty()) return bad;
        std::size_t k = 0;
        if (text[0] == '-' || text[0] == '+') k = 1;
        if (k == text.size()) return bad;
        for (std::size_t i = k; i < text.size(); ++i)
          if (text[i] < '0' || text[i] > '9') return bad;
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (errno == ERANGE || *end != '\0' || v < lo || v > hi) return bad;
        return {};
      },
      range);
}

CLI::Validator real_in(double lo, double hi, bool lo_open, bool hi_open) {
  const std::string range =
      std::isinf(hi)
          ? std::string("a finite number ") + (lo_open ? "> " : ">= ") + number_text(lo, "%.10g")
          : std::string("a finite number in ") + (lo_open ? "(" : "[") + number_text(lo, "%.10g") +
                ", " + number_text(hi, "%.10g") + (hi_open ? ")" : "]");
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && *end == '\0' && std::isfinite(v) &&
                        (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
        return ok ? std::string() : "'" + printable(text) + "' is not allowed: " + range;
      },
      range);
}

CLI::Validator finite_real() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (!text.empty() && *end == '\0' && std::isfinite(v)) return {};
        return "'" + printable(text) + "' is not allowed: a finite number";
      },
      "a finite number");
}

CLI::Validator range_of(std::string_view key) {
  const ParamInfo* info = find_parameter(key);
  if (info == nullptr || info->kind != ParamKind::Real)
    throw std::logic_error("range_of: " + std::string(key) + " is not a real parameter");
  return real_in(info->lo.value, info->hi.value, info->lo.open, info->hi.open);
}

void check_output(const std::string& option, const std::string& out,
                  const std::vector<std::string>& inputs, bool force, bool folder,
                  const std::vector<std::string>& existing) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string& in : inputs) {
    if (fs::exists(out, ec) && fs::equivalent(out, in, ec))
      throw ParameterError(option + " '" + printable(out) + "' is the command's input ('" +
                           printable(in) +
                           "'): refused, it would be overwritten; name another "
                           "file to write");
  }
  if (folder) {
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
      throw ParameterError(option + " '" + printable(out) +
                           "' is a file: name a folder (it is created if missing)");
  } else if (fs::is_directory(out, ec)) {
    throw ParameterError(option + " '" + printable(out) + "' is a folder: name a file to write");
  }
  if (force) return;
  if (folder && !existing.empty()) {
    std::string list;
    for (std::size_t k = 0; k < existing.size() && k < 3; ++k)
      list += (k ? ", " : "") + printable(existing[k]);
    if (existing.size() > 3) list += ", ...";
    throw ParameterError(option + " '" + printable(out) + "' already holds " +
                         std::to_string(existing.size()) + " file(s) this command writes (" + list +
                         "): give --force to overwrite them, or another folder");
  }
  if (!folder && fs::exists(out, ec))
    throw ParameterError(option + " '" + printable(out) +
                         "' exists: give --force to overwrite it, or another name");
}

void add_force_flag(CLI::App& app, bool& force) {
  app.add_flag("--force", force, "overwrite the output if it exists (never one of the inputs)");
}

CLI::Validator existing_database() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        std::error_code ec;
        if (std::filesystem::is_regular_file(v, ec)) return "";
        if (std::filesystem::exists(v, ec)) return "'" + printable(v) + "' is not a database file";
        return "the database '" + printable(v) +
               "' does not exist (submit or import-results creates one)";
      },
      "DATABASE");
}

CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return text.empty() ? "an empty name is not allowed: give a file or directory name"
                            : std::string();
      },
      "non-empty");
}

namespace {
const double kYearMinutes = 525600, kDaySeconds = 86400;
}  // namespace

CLI::Validator thread_count() { return integer_in(1, kMaxThreads); }
CLI::Validator checkpoint_minutes() { return real_in(0, kYearMinutes, true); }
CLI::Validator heartbeat_seconds() { return real_in(0, kDaySeconds, true); }
CLI::Validator attempt_count() { return integer_in(1, 1000); }
CLI::Validator fit_inertial() { return real_in(0, 10, true); }
CLI::Validator fit_exponent() { return real_in(0, 5, true); }

}  // namespace rodflow::jobrunner
