// Files of one task in its work directory:
//   checkpoint.h5       newest checkpoint (written to .tmp, fsynced, renamed)
//   checkpoint.prev.h5  the one before, kept as a fallback
//   output.h5           the per-task results: time series, orientation
//                       histogram, velocity profile, final configuration
//
// Every one of them is bound to its task: it carries the task's parameter
// hash and canonical parameters (io/params_codec.hpp), and a checkpoint is
// refused for any other task. A work directory reused by a second campaign
// (same task id, other parameters) can therefore never resume another
// task's state.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/shear_run.hpp"
#include "system/archive.hpp"

namespace rodflow::jobrunner {

class H5Archive;

// The task a file belongs to. In a checkpoint: datasets "task/params_hash"
// and "task/params_json" (after "task/version"); in output.h5: root
// attributes "params_hash" and "params_json".
struct TaskBinding {
  std::string hash;         // params_hash(p): 16 hex digits
  std::string params_json;  // to_json(p): the canonical parameters
  static TaskBinding of(const RunParams& p);
};

// A checkpoint that belongs to another task than the one loading it.
class WrongTaskError : public CheckpointError {
 public:
  // stored_hash: the file's task hash, or empty for a checkpoint written
  // before task binding whose state does not fit this task.
  WrongTaskError(const std::string& file, const std::string& stored_hash,
                 const std::string& expected_hash, const std::string& differences);
  const std::string& stored_hash() const noexcept { return stored_hash_; }

 private:
  std::string stored_hash_;
};

// The whole content of a checkpoint file, both directions (one function,
// after GROMACS's doCheckpointData, so save and restore cannot drift apart):
// "task/version", the task binding of `params`, then run.checkpoint(ar).
// Loading: `run` is a fresh ShearRun(params); the binding is checked before
// the run's state is read, and a mismatch throws WrongTaskError naming the
// file, both hashes and the parameters that differ. A file written before
// task binding (no "task/version") is accepted only if every quantity it
// holds that the parameters determine (the random generator's state after
// the initial packing, which the seed, N, Q and polydispersity fix; the time
// step, shear rate, target L_y, particle volume, sampling interval and
// histogram sizes) equals that of this task's fresh run; the return value
// then says so and names what such a file cannot show. Otherwise returns "".
std::string checkpoint_task(H5Archive& ar, const RunParams& params, ShearRun& run);

struct CheckpointPaths {
  std::string dir, latest, previous, temporary;
  explicit CheckpointPaths(const std::string& dir);
};

// Writes a checkpoint of run durably; keeps the previous one. Returns the
// path written.
std::string save_checkpoint(const CheckpointPaths& paths, ShearRun& run);

struct ForeignCheckpoint {
  std::string file;
  std::string stored_hash;  // empty: written before task binding
};

struct Restored {
  std::unique_ptr<ShearRun> run;           // null: no usable checkpoint
  std::string from;                        // the file it came from
  std::string problems;                    // why files were skipped (corrupted, another task's)
  std::string notes;                       // an unbound (older) checkpoint accepted, and why
  std::vector<ForeignCheckpoint> foreign;  // files refused as another task's
};

// Restores from the newest checkpoint of this task whose checksum verifies,
// falling back to the previous one; a fresh start if neither is usable.
// Files of another task are never loaded: they are listed in `foreign` (and
// in `problems`) and left where they are.
Restored load_checkpoint(const CheckpointPaths& paths, const RunParams& params);

// Moves the foreign files of `restored` aside (FILE -> FILE.task-HASH, or
// FILE.unbound for one without a hash), so that the task's own checkpoints
// cannot overwrite another campaign's. Returns what it did, for the log.
std::string set_aside(const std::vector<ForeignCheckpoint>& foreign);

// Writes the per-task output file (HDF5; datasets with units attributes),
// bound to the run's task (root attributes params_hash, params_json).
void write_output(const std::string& path, const ShearRun& run, const RunResult& result);

}  // namespace rodflow::jobrunner
