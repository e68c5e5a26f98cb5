// HDF5 files of jobrunner, and the implementation of the engine's checkpoint
// archive contract (engine/system/archive.hpp): one dataset per name ('/'
// makes groups). A 64-bit FNV-1a checksum over every name and value, in io()
// order, is stored as the root attribute "checksum" and verified after
// loading, so a corrupted or truncated file is detected.
//
// Every HDF5 identifier is owned by an H5Id (RAII), so no error path leaves
// one open. Files are written in memory (HDF5's core driver, no backing
// store) and their image is written to disk by write_to_disk() with plain
// POSIX calls: HDF5 itself never writes to the disk, so a full disk or a
// read-only directory cannot leave a half-closed HDF5 file behind (which made
// the worker crash at exit, in HDF5's exit-time cleanup), and every OS
// error names the file and the OS reason (strerror).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "geometry/vec.hpp"
#include "io/fnv1a.hpp"
#include "system/archive.hpp"

namespace rodflow::jobrunner {

// Owns one HDF5 identifier; Close is its H5?close function.
template <herr_t (*Close)(hid_t)>
class H5Id {
 public:
  H5Id() = default;
  explicit H5Id(hid_t id) noexcept : id_(id) {}
  ~H5Id() { reset(); }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id_(std::exchange(o.id_, -1)) {}
  H5Id& operator=(H5Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
    }
    return *this;
  }
  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  // Closes now; the status of the close (negative: it failed).
  herr_t reset() noexcept {
    const herr_t st = id_ >= 0 ? Close(id_) : 0;
    id_ = -1;
    return st;
  }

 private:
  hid_t id_ = -1;
};
using H5FileId = H5Id<H5Fclose>;
using H5DatasetId = H5Id<H5Dclose>;
using H5SpaceId = H5Id<H5Sclose>;
using H5TypeId = H5Id<H5Tclose>;
using H5AttributeId = H5Id<H5Aclose>;
using H5PropertiesId = H5Id<H5Pclose>;

class H5File {
 public:
  enum class Mode {
    Read,    // opens an existing file read-only
    Create,  // a new file in memory; write_to_disk() stores it at path
  };
  H5File(const std::string& path, Mode mode);
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  hid_t id() const noexcept { return file_.get(); }
  const std::string& path() const noexcept { return path_; }
  // Create mode: writes the file's image to path (created or truncated,
  // mode 0644) and fsyncs it, then closes the HDF5 file. Throws
  // CheckpointError naming the path and the OS reason ("No space left on
  // device", "Permission denied", ...); the partial file is removed.
  void write_to_disk();
  void close() noexcept { file_.reset(); }

 private:
  H5FileId file_;
  std::string path_;
  Mode mode_;
};

// Low-level helpers (also used for the per-task output file).
void h5_write(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
              const void* data);
std::vector<hsize_t> h5_dims(hid_t loc, const std::string& name);
void h5_read(hid_t loc, const std::string& name, hid_t type, void* data);
void h5_attribute(hid_t loc, const std::string& object, const std::string& attr,
                  const std::string& value);
// Whether the link `name` ("a/b/c") exists, every group on the way included.
bool h5_exists(hid_t loc, const std::string& name);
// Every value of the dataset `name` of `file` (open as f) as doubles; throws
// std::runtime_error naming the file and the dataset when it is missing
// ("not a rodflow output.h5?").
std::vector<double> h5_read_doubles(hid_t f, const std::string& file, const std::string& name);

class H5Archive {
 public:
  // Writing (loading = false) creates the file (in memory until finish());
  // reading opens it.
  H5Archive(const std::string& path, bool loading);
  bool loading() const noexcept { return loading_; }
  const std::string& path() const noexcept { return file_.path(); }
  // Whether the file holds `name` (reading: a newer field an older file lacks).
  bool has(const std::string& name) const { return h5_exists(file_.id(), name); }

  void io(const std::string& name, double& v);
  void io(const std::string& name, int& v);
  void io(const std::string& name, std::int64_t& v);
  void io(const std::string& name, std::uint64_t& v);
  void io(const std::string& name, std::string& v);  // a scalar string dataset
  void io(const std::string& name, std::vector<double>& v);
  void io(const std::string& name, std::vector<std::uint32_t>& v);
  void io(const std::string& name, std::vector<Vec3>& v);
  void io(const std::string& name, std::vector<Quat>& v);
  void io(const std::string& name, Mat3& v);
  void io(const std::string& name, std::vector<std::vector<double>>& v);
  void io(const std::string& name, std::vector<std::string>& v);

  // Writing: stores the checksum and writes the file to disk (fsynced).
  // Reading: verifies the checksum (throws CheckpointError on mismatch).
  // Both close the file.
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

// Makes a rename in `dir` durable (fsync of the directory; a file system
// that refuses it is not an error). An open failure carries the OS reason.
void fsync_directory(const std::string& dir);

}  // namespace rodflow::jobrunner
