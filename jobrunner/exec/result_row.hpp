// The results row of a finished task (table `results`), the same whichever
// backend ran it: the SQLite worker stores it at once, a Slurm element
// writes it to result.json and `ingest` stores it later.
#pragma once

#include <string>

#include "exec/task_runner.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

// Every average with its error, strains, steps, timings of the attempt and
// provenance (version, git hash, build type, compiler, host).
db::ResultRow result_row(const TaskRecord& r, const std::string& host);

// This machine's host name ("unknown-host" if it has none).
std::string hostname();

}  // namespace rodflow::jobrunner
