// The checkpoint contract. Every stateful piece of the engine offers one
//   template <class Archive> void checkpoint(Archive& ar);
// used for both directions (after GROMACS's doCheckpointData), so that save
// and restore cannot drift apart. An Archive provides
//   bool loading() const;
//   void io(const std::string& name, T& value);
// for T in: double, std::int64_t, std::uint64_t, int, std::vector<double>,
// std::vector<std::uint32_t>, std::vector<Vec3>, std::vector<Quat>, Mat3,
// std::vector<std::vector<double>>, std::vector<std::string>.
// Writing stores value under name; loading overwrites value from it and
// throws if it is missing or of the wrong shape. The engine has no archive
// implementation of its own (no files here); jobrunner writes HDF5.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace rodflow {

// A checkpoint that cannot be restored (wrong version, missing data).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Stores an enum as an integer.
template <class Archive, class Enum>
void io_enum(Archive& ar, const std::string& name, Enum& e) {
  int v = static_cast<int>(e);
  ar.io(name, v);
  e = static_cast<Enum>(v);
}

// Writes the component's version (on loading: reads it and accepts the
// versions oldest..version); returns the version found (version when
// writing), so that the caller can give fields that older checkpoints lack
// their old meaning.
template <class Archive>
int io_version_since(Archive& ar, const std::string& name, int version, int oldest) {
  int v = version;
  ar.io(name, v);
  if (ar.loading() && (v < oldest || v > version)) {
    throw CheckpointError("checkpoint component " + name + " has version " + std::to_string(v) +
                          ", this build reads version " +
                          (oldest == version
                               ? std::to_string(version)
                               : std::to_string(oldest) + " to " + std::to_string(version)));
  }
  return v;
}

// Writes the component's version, or checks it on loading (one version).
template <class Archive>
void io_version(Archive& ar, const std::string& name, int version) {
  io_version_since(ar, name, version, version);
}

}  // namespace rodflow
