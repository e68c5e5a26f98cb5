// Checks of command-line values at the boundary, before any conversion can
// wrap or hide them: an integer option is digits (no sign where it must be
// >= 0, so "-1" can never become 2^64 - 1), a real option is a finite number,
// each in a stated range; the message names the value and the range in
// plain digits (CLI11's own Range prints DBL_MAX with 300 digits).
#pragma once

#include <CLI/CLI.hpp>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace rodflow::jobrunner {

// An integer in [lo, hi].
CLI::Validator integer_in(long long lo, long long hi);
// A finite real in the interval from lo to hi; open ends excluded.
CLI::Validator real_in(double lo, double hi, bool lo_open = false, bool hi_open = false);
// Any finite real (the engine's validate() checks the physical range).
CLI::Validator finite_real();
// A non-empty text (a file or directory name).
CLI::Validator non_empty();
// The --db of a command that reads a campaign: an existing file, or a
// message naming it and the commands that create one.
CLI::Validator existing_database();
// The range of a Real parameter of the engine's vocabulary
// (sim/run_parameters.hpp), for an option that sets it outside the run
// options (submit --strain-max-warm: the chained tasks' strain_max).
CLI::Validator range_of(std::string_view key);

// The file (or the files in a folder) that a command writes, checked before
// anything is read or written: refused when it is one of the command's
// inputs (the same file under any name), and when it exists unless force
// (the command's --force). Throws ParameterError naming the option, the file
// and what to do. A folder output (folder = true: plot's figures) may exist;
// `existing` lists the files in it that the command would overwrite.
void check_output(const std::string& option, const std::string& out,
                  const std::vector<std::string>& inputs, bool force, bool folder = false,
                  const std::vector<std::string>& existing = {});
// Adds --force (overwrite an existing output) to a command that writes one.
void add_force_flag(CLI::App& app, bool& force);

constexpr long long kMaxSeed = std::numeric_limits<long long>::max();

// The ranges that several commands share, each stated once here.
// Cores of one task (run, worker, run-task --threads; slurm submit
// --cpus-per-task): 1 to kMaxThreads (exec/task_runner.hpp).
CLI::Validator thread_count();
// Wall time between checkpoints, minutes (worker, run-task, slurm submit):
// (0, one year].
CLI::Validator checkpoint_minutes();
// Wall time between heartbeats, seconds (worker, run-task, slurm submit):
// (0, one day].
CLI::Validator heartbeat_seconds();
// Attempts of a task before it fails (worker --max-attempts, ingest
// --max-attempts): 1 to 1000.
CLI::Validator attempt_count();
// An end of the fit window in I (aggregate, report, refine --i-min,
// --i-max): (0, 10].
CLI::Validator fit_inertial();
// A fixed exponent of the quasi-static fits (aggregate, report, refine
// --alpha, --alpha-z): (0, 5].
CLI::Validator fit_exponent();

}  // namespace rodflow::jobrunner
