#include "io/h5_archive.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace rodflow::jobrunner {

namespace {
[[noreturn]] void fail(const std::string& what) { throw CheckpointError(what); }
[[noreturn]] void fail_os(const std::string& what, int err) {
  throw CheckpointError(what + ": " + std::strerror(err));
}

// Link creation that makes the groups on the way ("series/mu").
H5PropertiesId link_props() {
  H5PropertiesId p(H5Pcreate(H5P_LINK_CREATE));
  if (!p.valid() || H5Pset_create_intermediate_group(p.get(), 1) < 0)
    fail("cannot create HDF5 link properties");
  return p;
}

struct Silence {  // HDF5 prints its error stack by default: we throw instead
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence silence;

// Writes all of `bytes` to `path` (created or truncated) and fsyncs it.
void write_file(const std::string& path, const std::vector<unsigned char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail_os("cannot create HDF5 file " + path, errno);
  std::size_t done = 0;
  int err = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = errno;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(path.c_str());  // a partial file must not look like a checkpoint
    fail_os("cannot write HDF5 file " + path + " (" + std::to_string(bytes.size()) + " bytes)",
            err);
  }
}
}  // namespace

H5File::H5File(const std::string& path, Mode mode) : path_(path), mode_(mode) {
  if (mode == Mode::Create) {
    // In memory (1 MiB increments), never backed by the file system.
    H5PropertiesId fapl(H5Pcreate(H5P_FILE_ACCESS));
    if (!fapl.valid() || H5Pset_fapl_core(fapl.get(), 1 << 20, 0) < 0)
      fail("cannot set up an in-memory HDF5 file for " + path);
    file_ = H5FileId(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
    if (!file_.valid()) fail("cannot create HDF5 file " + path + " in memory");
    return;
  }
  // The OS reason first (missing, no permission, ...): HDF5 only says it failed.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail_os("cannot open HDF5 file " + path, errno);
  ::close(fd);
  file_ = H5FileId(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!file_.valid()) fail("cannot open HDF5 file " + path + " (not HDF5, truncated or corrupted)");
}

void H5File::write_to_disk() {
  if (mode_ != Mode::Create || !file_.valid())
    fail("write_to_disk of " + path_ + ": not an open file being created");
  if (H5Fflush(file_.get(), H5F_SCOPE_LOCAL) < 0) fail("cannot flush HDF5 file " + path_);
  const ssize_t size = H5Fget_file_image(file_.get(), nullptr, 0);
  if (size < 0) fail("cannot get the image of HDF5 file " + path_);
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file_.get(), image.data(), image.size()) != size)
    fail("cannot get the image of HDF5 file " + path_);
  if (file_.reset() < 0) fail("cannot close HDF5 file " + path_);
  write_file(path_, image);
}

void h5_write(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
              const void* data) {
  H5SpaceId space(dims.empty()
                      ? H5Screate(H5S_SCALAR)
                      : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  if (!space.valid()) fail("cannot create the dataspace of dataset " + name);
  const H5PropertiesId props = link_props();
  H5DatasetId set(
      H5Dcreate2(loc, name.c_str(), type, space.get(), props.get(), H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid()) fail("cannot create dataset " + name);
  bool empty = false;
  for (auto d : dims) empty = empty || d == 0;
  if (!empty && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset " + name);
}

bool h5_exists(hid_t loc, const std::string& name) {
  // H5Lexists needs every group on the way to exist: test them in turn.
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = name.find('/', pos);
    const std::string prefix = name.substr(0, slash);
    if (H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

std::vector<double> h5_read_doubles(hid_t f, const std::string& file, const std::string& name) {
  if (!h5_exists(f, name))
    throw std::runtime_error(file + ": no dataset " + name + " (not a rodflow output.h5?)");
  std::size_t size = 1;
  for (auto d : h5_dims(f, name)) size *= d;
  std::vector<double> v(size);
  if (size) h5_read(f, name, H5T_NATIVE_DOUBLE, v.data());
  return v;
}

std::vector<hsize_t> h5_dims(hid_t loc, const std::string& name) {
  if (!h5_exists(loc, name)) fail("missing dataset " + name);
  H5DatasetId set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!set.valid()) fail("cannot open dataset " + name);
  H5SpaceId space(H5Dget_space(set.get()));
  if (!space.valid()) fail("cannot get the dataspace of " + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("bad dataspace of " + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail("bad dataspace of " + name);
  return dims;
}

void h5_read(hid_t loc, const std::string& name, hid_t type, void* data) {
  H5DatasetId set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT));
  if (!set.valid()) fail("cannot open dataset " + name);
  if (H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot read dataset " + name + " (truncated or corrupted file?)");
}

namespace {
H5TypeId string_type(std::size_t size) {
  H5TypeId type(H5Tcopy(H5T_C_S1));
  if (!type.valid() || H5Tset_size(type.get(), std::max<std::size_t>(1, size)) < 0)
    fail("cannot create an HDF5 string type");
  return type;
}
}  // namespace

void h5_attribute(hid_t loc, const std::string& object, const std::string& attr,
                  const std::string& value) {
  const H5TypeId type = string_type(value.size());
  H5SpaceId space(H5Screate(H5S_SCALAR));
  if (!space.valid()) fail("cannot create the dataspace of attribute " + attr);
  H5AttributeId a(H5Acreate_by_name(loc, object.c_str(), attr.c_str(), type.get(), space.get(),
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.get(), type.get(), value.c_str()) < 0)
    fail("cannot write attribute " + attr + " of " + object);
}

H5Archive::H5Archive(const std::string& path, bool loading)
    : loading_(loading), file_(path, loading ? H5File::Mode::Read : H5File::Mode::Create) {}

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
void H5Archive::io(const std::string& n, std::string& v) {
  // A fixed-length string (readable with h5dump); its bytes enter the checksum.
  if (loading_) {
    if (!h5_dims(file_.id(), n).empty()) fail("dataset " + n + " is not a scalar");
    H5DatasetId set(H5Dopen2(file_.id(), n.c_str(), H5P_DEFAULT));
    if (!set.valid()) fail("cannot open dataset " + n);
    H5TypeId stored(H5Dget_type(set.get()));
    if (!stored.valid() || H5Tget_class(stored.get()) != H5T_STRING ||
        H5Tis_variable_str(stored.get()) != 0)
      fail("dataset " + n + " is not a fixed-length string");
    const std::size_t size = H5Tget_size(stored.get());
    std::vector<char> buf(size + 1, '\0');
    const H5TypeId type = string_type(size);
    if (H5Dread(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      fail("cannot read dataset " + n + " (truncated or corrupted file?)");
    v.assign(buf.data(), std::strlen(buf.data()));
  } else {
    const H5TypeId type = string_type(v.size());
    h5_write(file_.id(), n, type.get(), {}, v.c_str());
  }
  mix(n, v.data(), v.size());
}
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
    herr_t st = -1;
    {
      H5AttributeId a(H5Aopen(file_.id(), "checksum", H5P_DEFAULT));
      if (a.valid()) st = H5Aread(a.get(), H5T_NATIVE_UINT64, &stored);
    }
    file_.close();
    if (st < 0) fail("checkpoint has no checksum (incomplete file?)");
    if (stored != hash_) fail("checkpoint checksum mismatch (corrupted file)");
    return;
  }
  {
    H5SpaceId space(H5Screate(H5S_SCALAR));
    H5AttributeId a(space.valid() ? H5Acreate2(file_.id(), "checksum", H5T_NATIVE_UINT64,
                                               space.get(), H5P_DEFAULT, H5P_DEFAULT)
                                  : -1);
    if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_UINT64, &hash_) < 0)
      fail("cannot write checksum to " + file_.path());
  }
  file_.write_to_disk();
}

void fsync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail_os("cannot open directory " + dir, errno);
  ::fsync(fd);  // some file systems refuse fsync of a directory: not an error
  ::close(fd);
}

}  // namespace rodflow::jobrunner
