// SQLite's locking is not reliable on network file systems (NFS, Lustre,
// GPFS, CIFS, Ceph...): two workers may both take a write lock and corrupt
// the file. rodflow refuses to open a database there; compute nodes of a
// cluster run tasks from per-task files instead (`rodflow slurm submit`).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace rodflow::jobrunner {

// A database on a network file system (without --allow-network-fs).
class NetworkFsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The name of a network file system by its statfs f_type magic number;
// nullopt for any other (local) file system.
std::optional<std::string> network_fs_name(std::uint64_t magic) noexcept;

// The f_type of the file system holding `path`, or of its nearest existing
// parent directory when it does not exist yet. Throws std::runtime_error
// (with strerror) if even that cannot be examined.
std::uint64_t fs_magic(const std::string& path);

// Throws NetworkFsError, naming the file system and pointing to the Slurm
// path, when `path` lies on a network file system, unless allow is true.
void check_local_database(const std::string& path, bool allow);

}  // namespace rodflow::jobrunner
