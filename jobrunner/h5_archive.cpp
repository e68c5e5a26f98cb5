#include "h5_archive.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

namespace rodflow::jobrunner {

namespace {
[[noreturn]] void fail(const std::string& what) { throw CheckpointError(what); }

hid_t link_props() {
  static hid_t props = [] {
    hid_t p = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(p, 1);
    return p;
  }();
  return props;
}

struct Silence {  // HDF5 prints its error stack by default: we throw instead
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence silence;
}  // namespace

H5File::H5File(const std::string& path, bool create) : path_(path) {
  file_ = create ? H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)
                 : H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) fail("cannot " + std::string(create ? "create" : "open") + " HDF5 file " + path);
}
H5File::~H5File() { close(); }
void H5File::close() {
  if (file_ >= 0) H5Fclose(file_);
  file_ = -1;
}

void h5_write(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
              const void* data) {
  hid_t space = dims.empty() ? H5Screate(H5S_SCALAR)
                             : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t set = H5Dcreate2(loc, name.c_str(), type, space, link_props(), H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = -1;
  if (set >= 0) {
    bool empty = false;
    for (auto d : dims) empty = empty || d == 0;
    st = empty ? 0 : H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(set);
  }
  H5Sclose(space);
  if (set < 0 || st < 0) fail("cannot write dataset " + name);
}

std::vector<hsize_t> h5_dims(hid_t loc, const std::string& name) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) fail("missing dataset " + name);
  hid_t set = H5Dopen2(loc, name.c_str(), H5P_DEFAULT);
  if (set < 0) fail("cannot open dataset " + name);
  hid_t space = H5Dget_space(set);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(set);
  if (rank < 0) fail("bad dataspace of " + name);
  return dims;
}

void h5_read(hid_t loc, const std::string& name, hid_t type, void* data) {
  hid_t set = H5Dopen2(loc, name.c_str(), H5P_DEFAULT);
  if (set < 0) fail("cannot open dataset " + name);
  const herr_t st = H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
  H5Dclose(set);
  if (st < 0) fail("cannot read dataset " + name + " (truncated or corrupted file?)");
}

void h5_attribute(hid_t loc, const std::string& object, const std::string& attr,
                  const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(1, value.size()));
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate_by_name(loc, object.c_str(), attr.c_str(), type, space, H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = a >= 0 ? H5Awrite(a, type, value.c_str()) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  if (st < 0) fail("cannot write attribute " + attr + " of " + object);
}

H5Archive::H5Archive(const std::string& path, bool loading)
    : loading_(loading), file_(path, !loading) {}

void H5Archive::mix(const std::string& name, const void* data, std::size_t bytes) {
  hash_ = fnv1a(hash_, name.data(), name.size());
  hash_ = fnv1a(hash_, data, bytes);
}

template <class T>
void H5Archive::scalar(const std::string& name, T& v, hid_t type) {
  if (loading_) {
    if (!h5_dims(file_.id(), name).empty()) fail("dataset " + name + " is not a scalar");
    h5_read(file_.id(), name, type, &v);
  } else {
    h5_write(file_.id(), name, type, {}, &v);
  }
  mix(name, &v, sizeof(T));
}

template <class T>
void H5Archive::array(const std::string& name, std::vector<T>& v, hid_t type, hsize_t width) {
  // T is a plain array of `width` elements of `type` (Vec3, Quat coefficients).
  if (loading_) {
    const auto dims = h5_dims(file_.id(), name);
    const bool ok = width == 1 ? dims.size() == 1 : (dims.size() == 2 && dims[1] == width);
    if (!ok) fail("dataset " + name + " has the wrong shape");
    v.resize(dims[0]);
    if (!v.empty()) h5_read(file_.id(), name, type, v.data());
  } else {
    std::vector<hsize_t> dims = {v.size()};
    if (width > 1) dims.push_back(width);
    h5_write(file_.id(), name, type, dims, v.data());
  }
  mix(name, v.data(), v.size() * sizeof(T));
}

void H5Archive::io(const std::string& n, double& v) { scalar(n, v, H5T_NATIVE_DOUBLE); }
void H5Archive::io(const std::string& n, int& v) { scalar(n, v, H5T_NATIVE_INT); }
void H5Archive::io(const std::string& n, std::int64_t& v) { scalar(n, v, H5T_NATIVE_INT64); }
void H5Archive::io(const std::string& n, std::uint64_t& v) { scalar(n, v, H5T_NATIVE_UINT64); }
void H5Archive::io(const std::string& n, std::vector<double>& v) {
  array(n, v, H5T_NATIVE_DOUBLE, 1);
}
void H5Archive::io(const std::string& n, std::vector<std::uint32_t>& v) {
  array(n, v, H5T_NATIVE_UINT32, 1);
}
void H5Archive::io(const std::string& n, std::vector<Vec3>& v) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  array(n, v, H5T_NATIVE_DOUBLE, 3);
}
void H5Archive::io(const std::string& n, std::vector<Quat>& v) {
  static_assert(sizeof(Quat) == 4 * sizeof(double));  // stored x, y, z, w (Eigen order)
  array(n, v, H5T_NATIVE_DOUBLE, 4);
}
void H5Archive::io(const std::string& n, Mat3& v) {
  if (loading_) {
    const auto dims = h5_dims(file_.id(), n);
    if (dims.size() != 2 || dims[0] != 3 || dims[1] != 3) fail("dataset " + n + " is not 3x3");
    h5_read(file_.id(), n, H5T_NATIVE_DOUBLE, v.data());
  } else {
    h5_write(file_.id(), n, H5T_NATIVE_DOUBLE, {3, 3}, v.data());
  }
  mix(n, v.data(), 9 * sizeof(double));
}
void H5Archive::io(const std::string& n, std::vector<std::vector<double>>& v) {
  // Rows of possibly different lengths: a flat array plus the row lengths.
  std::vector<double> flat;
  std::vector<std::uint32_t> lengths;
  if (!loading_) {
    for (const auto& row : v) {
      lengths.push_back(static_cast<std::uint32_t>(row.size()));
      flat.insert(flat.end(), row.begin(), row.end());
    }
  }
  io(n + "/lengths", lengths);
  io(n + "/values", flat);
  if (loading_) {
    v.assign(lengths.size(), {});
    std::size_t pos = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      if (pos + lengths[r] > flat.size()) fail("dataset " + n + " is inconsistent");
      v[r].assign(flat.begin() + static_cast<long>(pos),
                  flat.begin() + static_cast<long>(pos + lengths[r]));
      pos += lengths[r];
    }
  }
}
void H5Archive::io(const std::string& n, std::vector<std::string>& v) {
  std::string joined;
  for (const auto& s : v) joined += s + '\n';
  std::vector<std::uint32_t> bytes(joined.begin(), joined.end());
  io(n, bytes);
  if (loading_) {
    v.clear();
    std::string cur;
    for (auto b : bytes) {
      if (b == '\n') {
        v.push_back(cur);
        cur.clear();
      } else {
        cur += static_cast<char>(b);
      }
    }
  }
}

void H5Archive::finish() {
  if (loading_) {
    std::uint64_t stored = 0;
    hid_t a = H5Aopen(file_.id(), "checksum", H5P_DEFAULT);
    herr_t st = a >= 0 ? H5Aread(a, H5T_NATIVE_UINT64, &stored) : -1;
    if (a >= 0) H5Aclose(a);
    file_.close();
    if (st < 0) fail("checkpoint has no checksum (incomplete file?)");
    if (stored != hash_) fail("checkpoint checksum mismatch (corrupted file)");
    return;
  }
  hid_t space = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(file_.id(), "checksum", H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT);
  herr_t st = a >= 0 ? H5Awrite(a, H5T_NATIVE_UINT64, &hash_) : -1;
  if (a >= 0) H5Aclose(a);
  H5Sclose(space);
  if (st < 0) fail("cannot write checksum to " + file_.path());
  if (H5Fflush(file_.id(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush " + file_.path());
  file_.close();
}

void fsync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail("cannot open " + path + " to fsync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail("fsync of " + path + " failed: " + std::strerror(errno));
}

void fsync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) fail("cannot open directory " + dir + ": " + std::strerror(errno));
  ::fsync(fd);
  ::close(fd);
}

}  // namespace rodflow::jobrunner
