// HDF5 implementation of the engine's checkpoint archive contract
// (engine/system/archive.hpp): one dataset per name ('/' makes groups).
// A 64-bit FNV-1a checksum over every name and value, in io() order, is
// stored as the root attribute "checksum" and verified after loading, so a
// corrupted or truncated file is detected.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fnv1a.hpp"
#include "geometry/vec.hpp"
#include "system/archive.hpp"

namespace rodflow::jobrunner {

class H5File {
 public:
  H5File(const std::string& path, bool create);
  ~H5File();
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  hid_t id() const noexcept { return file_; }
  const std::string& path() const noexcept { return path_; }
  void close();

 private:
  hid_t file_ = -1;
  std::string path_;
};

// Low-level helpers (also used for the per-task output file).
void h5_write(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
              const void* data);
std::vector<hsize_t> h5_dims(hid_t loc, const std::string& name);
void h5_read(hid_t loc, const std::string& name, hid_t type, void* data);
void h5_attribute(hid_t loc, const std::string& object, const std::string& attr,
                  const std::string& value);

class H5Archive {
 public:
  // Writing (loading = false) creates the file; reading opens it.
  H5Archive(const std::string& path, bool loading);
  bool loading() const noexcept { return loading_; }

  void io(const std::string& name, double& v);
  void io(const std::string& name, int& v);
  void io(const std::string& name, std::int64_t& v);
  void io(const std::string& name, std::uint64_t& v);
  void io(const std::string& name, std::vector<double>& v);
  void io(const std::string& name, std::vector<std::uint32_t>& v);
  void io(const std::string& name, std::vector<Vec3>& v);
  void io(const std::string& name, std::vector<Quat>& v);
  void io(const std::string& name, Mat3& v);
  void io(const std::string& name, std::vector<std::vector<double>>& v);
  void io(const std::string& name, std::vector<std::string>& v);

  // Writing: stores the checksum and closes. Reading: verifies the checksum
  // (throws CheckpointError on mismatch) and closes.
  void finish();
  hid_t file() const noexcept { return file_.id(); }

 private:
  void mix(const std::string& name, const void* data, std::size_t bytes);
  template <class T>
  void scalar(const std::string& name, T& v, hid_t type);
  template <class T>
  void array(const std::string& name, std::vector<T>& v, hid_t type, hsize_t width);

  bool loading_;
  H5File file_;
  std::uint64_t hash_ = kFnvOffset;
};

// Makes `path` durable: fsync the file, then its directory.
void fsync_file(const std::string& path);
void fsync_directory(const std::string& dir);

}  // namespace rodflow::jobrunner
