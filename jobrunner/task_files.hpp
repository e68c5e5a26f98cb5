// Files of one task in its work directory:
//   checkpoint.h5       newest checkpoint (written to .tmp, fsynced, renamed)
//   checkpoint.prev.h5  the one before, kept as a fallback
//   output.h5           the per-task results: time series, orientation
//                       histogram, velocity profile, final configuration
#pragma once

#include <memory>
#include <string>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

struct CheckpointPaths {
  std::string dir, latest, previous, temporary;
  explicit CheckpointPaths(const std::string& dir);
};

// Writes a checkpoint of run durably; keeps the previous one. Returns the
// path written.
std::string save_checkpoint(const CheckpointPaths& paths, ShearRun& run);

struct Restored {
  std::unique_ptr<ShearRun> run;  // null: no usable checkpoint
  std::string from;               // the file it came from
  std::string problems;           // why newer files were skipped
};

// Restores from the newest checkpoint whose checksum verifies, falling back
// to the previous one; a fresh start if neither is usable.
Restored load_checkpoint(const CheckpointPaths& paths, const RunParams& params);

// Writes the per-task output file (HDF5; datasets with units attributes).
void write_output(const std::string& path, const ShearRun& run, const RunResult& result);

}  // namespace rodflow::jobrunner
