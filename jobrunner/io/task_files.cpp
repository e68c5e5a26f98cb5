#include "io/task_files.hpp"

#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <type_traits>

#include "io/fnv1a.hpp"
#include "io/h5_archive.hpp"
#include "io/params_codec.hpp"
#include "observe/quantities.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

TaskBinding TaskBinding::of(const RunParams& p) { return {params_hash(p), to_json(p)}; }

WrongTaskError::WrongTaskError(const std::string& file, const std::string& stored_hash,
                               const std::string& expected_hash, const std::string& differences)
    : CheckpointError("checkpoint " + file + " belongs to another task: task hash " +
                      (stored_hash.empty() ? std::string("unknown (written before task binding)")
                                           : stored_hash) +
                      ", this task's is " + expected_hash +
                      (differences.empty() ? "" : " (" + differences + ")") +
                      "; refused (a work directory reused by another campaign?)"),
      stored_hash_(stored_hash) {}

namespace {

// "seed: 1 in the file, 2 here; ..." for the keys of two canonical JSONs.
std::string differences(const std::string& stored_json, const std::string& expected_json) {
  std::map<std::string, std::string> a, b;
  try {
    a = parse_flat_json(stored_json);
    b = parse_flat_json(expected_json);
  } catch (const std::exception&) {
    return "parameters in the file: " + stored_json;
  }
  std::string out;
  auto add = [&](const std::string& key, const std::string& in_file, const std::string& here) {
    out += (out.empty() ? "" : "; ") + key + ": " + in_file + " in the file, " + here + " here";
  };
  for (const auto& [key, value] : b) {
    auto it = a.find(key);
    if (it == a.end())
      add(key, "absent", value);
    else if (it->second != value)
      add(key, it->second, value);
  }
  for (const auto& [key, value] : a)
    if (!b.count(key)) add(key, value, "absent");
  return out;
}

// Captures, from a writing pass of ShearRun::checkpoint, the quantities that
// the parameters fix once and that never change afterwards (they are set in
// the constructor only): a fingerprint of the task for checkpoints written
// before task binding.
class FingerprintArchive {
 public:
  bool loading() const noexcept { return false; }
  template <class T>
  void io(const std::string& name, T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      if (name.rfind("run/rng_", 0) == 0 || name == "run/dt" || name == "run/gamma_dot" ||
          name == "run/ly_target" || name == "run/l_max" || name == "run/particle_volume" ||
          name == "run/sample_every" || name == "run/check_every" ||
          name == "dissipation/band_rings" || name == "dissipation/cap_rings") {
        char buf[40];
        if constexpr (std::is_integral_v<T>)
          std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
        else
          std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
        values[name] = buf;
      }
    } else if constexpr (requires { v.size(); }) {
      if (name == "particles/x" || name == "run/theta_histogram" || name == "run/profile_sum")
        values[name + " (length)"] = std::to_string(v.size());
    }
  }
  std::map<std::string, std::string> values;
};

std::string fingerprint_differences(const std::map<std::string, std::string>& stored,
                                    const std::map<std::string, std::string>& expected) {
  std::string out;
  for (const auto& [key, value] : expected) {
    auto it = stored.find(key);
    const std::string in_file = it == stored.end() ? "absent" : it->second;
    if (in_file != value)
      out += (out.empty() ? "" : "; ") + key + ": " + in_file + " in the file, " + value + " here";
  }
  for (const auto& [key, value] : stored)
    if (!expected.count(key))
      out += (out.empty() ? "" : "; ") + key + ": " + value + " in the file, absent here";
  return out;
}

}  // namespace

std::string checkpoint_task(H5Archive& ar, const RunParams& params, ShearRun& run) {
  const TaskBinding expected = TaskBinding::of(params);
  const bool unbound = ar.loading() && !ar.has("task/version");
  if (unbound) {
    // Written before task binding: accept only a state that fits this task.
    FingerprintArchive fresh, loaded;
    run.checkpoint(fresh);  // `run` is still the fresh ShearRun(params)
    run.checkpoint(ar);
    run.checkpoint(loaded);
    const std::string diff = fingerprint_differences(loaded.values, fresh.values);
    if (!diff.empty()) throw WrongTaskError(ar.path(), "", expected.hash, diff);
    return "checkpoint " + ar.path() +
           " has no task binding (written by an older rodflow): accepted because its random "
           "generator state (seed, N, Q, polydispersity), time step, shear rate, target L_y, "
           "particle volume, sampling interval and histogram sizes are this task's; it cannot "
           "show strain_equilibrate, strain_average, controller_gain, overlap_limit or the "
           "automatic stopping settings, which are assumed to be this task's (task " +
           expected.hash + ")";
  }
  io_version(ar, "task/version", 1);
  TaskBinding b = expected;
  ar.io("task/params_hash", b.hash);
  ar.io("task/params_json", b.params_json);
  if (ar.loading()) {
    char own[17];
    std::snprintf(own, sizeof own, "%016llx",
                  static_cast<unsigned long long>(
                      fnv1a(kFnvOffset, b.params_json.data(), b.params_json.size())));
    if (b.hash != own)
      throw CheckpointError("checkpoint " + ar.path() + ": its task hash " + b.hash +
                            " is not the hash of its parameters (" + own + "): corrupted file");
    if (b.hash != expected.hash)
      throw WrongTaskError(ar.path(), b.hash, expected.hash,
                           differences(b.params_json, expected.params_json));
  }
  run.checkpoint(ar);
  return "";
}

CheckpointPaths::CheckpointPaths(const std::string& d)
    : dir(d),
      latest(d + "/checkpoint.h5"),
      previous(d + "/checkpoint.prev.h5"),
      temporary(d + "/checkpoint.h5.tmp") {}

std::string save_checkpoint(const CheckpointPaths& paths, ShearRun& run) {
  fs::create_directories(paths.dir);
  {
    H5Archive ar(paths.temporary, false);
    checkpoint_task(ar, run.params(), run);
    ar.finish();  // written and fsynced
  }
  // latest -> previous, temporary -> latest. Between the two renames only the
  // previous file exists, which load_checkpoint falls back to.
  if (fs::exists(paths.latest)) fs::rename(paths.latest, paths.previous);
  fs::rename(paths.temporary, paths.latest);
  fsync_directory(paths.dir);
  return paths.latest;
}

Restored load_checkpoint(const CheckpointPaths& paths, const RunParams& params) {
  Restored out;
  for (const std::string& file : {paths.latest, paths.previous}) {
    if (!fs::exists(file)) continue;
    try {
      auto run = std::make_unique<ShearRun>(params);
      H5Archive ar(file, true);
      const std::string note = checkpoint_task(ar, params, *run);
      ar.finish();
      out.run = std::move(run);
      out.from = file;
      out.notes = note;
      return out;
    } catch (const WrongTaskError& e) {
      out.foreign.push_back({file, e.stored_hash()});
      out.problems += std::string(e.what()) + "; ";
    } catch (const std::exception& e) {
      out.problems += file + ": " + e.what() + "; ";
    }
  }
  return out;
}

std::string set_aside(const std::vector<ForeignCheckpoint>& foreign) {
  std::string done;
  for (const auto& f : foreign) {
    const std::string to =
        f.file + (f.stored_hash.empty() ? std::string(".unbound") : ".task-" + f.stored_hash);
    fs::rename(f.file, to);  // throws filesystem_error with the OS reason
    done += (done.empty() ? "" : ", ") + f.file + " -> " + to;
  }
  return done;
}

namespace {
void write_vector(hid_t f, const std::string& name, const std::vector<double>& v,
                  const std::string& unit) {
  h5_write(f, name, H5T_NATIVE_DOUBLE, {v.size()}, v.data());
  h5_attribute(f, name, "units", unit);
}

// name (frames x width..., its rows flattened) -> a dataset with a leading
// frame axis.
void write_frames(hid_t f, const std::string& name, const std::vector<std::vector<double>>& rows,
                  std::vector<hsize_t> row_dims, const std::string& unit) {
  std::vector<double> flat;
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  row_dims.insert(row_dims.begin(), rows.size());
  h5_write(f, name, H5T_NATIVE_DOUBLE, row_dims, flat.data());
  h5_attribute(f, name, "units", unit);
}

// frame_name: a virtual dataset (same file) that is row `frame` of the
// stacked dataset `stacked`: readers that take whole datasets only (XDMF
// readers such as meshio) see one frame without a copy of the data.
void write_frame_view(hid_t f, const std::string& frame_name, const std::string& stacked,
                      hsize_t frame, std::vector<hsize_t> row_dims) {
  const std::vector<hsize_t> all = h5_dims(f, stacked);
  H5SpaceId src_space(H5Screate_simple(static_cast<int>(all.size()), all.data(), nullptr));
  H5SpaceId dst_space(
      H5Screate_simple(static_cast<int>(row_dims.size()), row_dims.data(), nullptr));
  std::vector<hsize_t> start(all.size(), 0), count = all;
  start[0] = frame;
  count[0] = 1;
  H5PropertiesId dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5PropertiesId lcpl(H5Pcreate(H5P_LINK_CREATE));
  if (!src_space.valid() || !dst_space.valid() || !dcpl.valid() || !lcpl.valid() ||
      H5Sselect_hyperslab(src_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0 ||
      H5Pset_virtual(dcpl.get(), dst_space.get(), ".", ("/" + stacked).c_str(), src_space.get()) <
          0 ||
      H5Pset_create_intermediate_group(lcpl.get(), 1) < 0)
    throw CheckpointError("cannot describe the virtual dataset " + frame_name);
  H5DatasetId set(H5Dcreate2(f, frame_name.c_str(), H5T_NATIVE_DOUBLE, dst_space.get(), lcpl.get(),
                             dcpl.get(), H5P_DEFAULT));
  if (!set.valid()) throw CheckpointError("cannot create the virtual dataset " + frame_name);
}

void write_snapshots(hid_t f, const Snapshots& s) {
  const hsize_t n = s.radius.size();
  write_vector(f, "snapshots/strain", s.strain, "1 (shear strain of the shear phase)");
  write_vector(f, "snapshots/time", s.time,
               "sqrt(rho d^3 / k) (simulation time from the start of the preparation)");
  write_frames(f, "snapshots/box", s.box, {4}, "d (L_x, L_y, L_z, Lees-Edwards offset)");
  write_frames(f, "snapshots/positions", s.positions, {n, 3}, "d (mean diameter)");
  write_frames(f, "snapshots/orientations", s.orientations, {n, 4},
               "1 (unit quaternion w, x, y, z rotating body z onto the axis)");
  write_frames(f, "snapshots/axes", s.axes, {n, 3}, "1 (unit vectors)");
  write_vector(f, "snapshots/radius", s.radius, "d (mean diameter)");
  write_vector(f, "snapshots/half_length", s.half_length,
               "d (mean diameter; half the cylinder length)");
  std::vector<double> length(s.half_length.size());
  for (std::size_t i = 0; i < length.size(); ++i) length[i] = 2.0 * s.half_length[i];
  write_vector(f, "snapshots/length", length, "d (mean diameter; cylinder length 2 h)");
  // The XDMF topology (one vertex per particle) that export-snapshot refers to.
  std::vector<std::int32_t> ids(n);
  for (hsize_t i = 0; i < n; ++i) ids[i] = static_cast<std::int32_t>(i);
  h5_write(f, "snapshots/vertex_ids", H5T_NATIVE_INT32, {n}, ids.data());
  for (hsize_t k = 0; k < s.frames(); ++k) {
    const std::string dir = "snapshots/frames/" + std::to_string(k) + "/";
    write_frame_view(f, dir + "positions", "snapshots/positions", k, {n, 3});
    write_frame_view(f, dir + "axes", "snapshots/axes", k, {n, 3});
    write_frame_view(f, dir + "orientations", "snapshots/orientations", k, {n, 4});
  }
  h5_attribute(f, "snapshots/strain", "frames", std::to_string(s.frames()));
}

// The unit of a series column (the vocabulary's; every column is one).
std::string unit_of(const std::string& column) {
  const observe::QuantityInfo* q = observe::find_quantity(column);
  if (q == nullptr)
    throw std::logic_error("series column '" + column + "' is not in the vocabulary");
  return std::string(q->unit);
}
}  // namespace

void write_output(const std::string& path, const ShearRun& run, const RunResult& result) {
  const std::string tmp = path + ".tmp";
  {
    H5File file(tmp, H5File::Mode::Create);
    const hid_t f = file.id();
    const TaskBinding binding = TaskBinding::of(run.params());
    h5_attribute(f, ".", "params_hash", binding.hash);
    h5_attribute(f, ".", "params_json", binding.params_json);
    const auto& series = run.series();
    for (std::size_t k = 0; k < series.names.size(); ++k)
      write_vector(f, "series/" + series.names[k], series.columns[k], unit_of(series.names[k]));
    write_vector(f, "orientation/theta_bins", result.theta_bin_centres_deg, "degree");
    write_vector(f, "orientation/theta_pdf", result.theta_pdf, "1/degree");
    write_vector(f, "velocity_profile/y", result.profile_y, "L_y");
    write_vector(f, "velocity_profile/vx", result.profile_vx, "gamma_dot L_y");
    const auto& p = run.simulation().particles();
    std::vector<double> pos, axis, vel;
    for (std::size_t i = 0; i < p.size(); ++i) {
      pos.insert(pos.end(), {p.x[i].x(), p.x[i].y(), p.x[i].z()});
      axis.insert(axis.end(), {p.u[i].x(), p.u[i].y(), p.u[i].z()});
      vel.insert(vel.end(), {p.v[i].x(), p.v[i].y(), p.v[i].z()});
    }
    h5_write(f, "final/velocities", H5T_NATIVE_DOUBLE, {p.size(), 3}, vel.data());
    h5_attribute(f, "final/velocities", "units",
                 "sqrt(k / (rho d)) (lab frame, shear flow included)");
    h5_write(f, "final/positions", H5T_NATIVE_DOUBLE, {p.size(), 3}, pos.data());
    h5_attribute(f, "final/positions", "units", "d (mean diameter)");
    h5_write(f, "final/axes", H5T_NATIVE_DOUBLE, {p.size(), 3}, axis.data());
    h5_attribute(f, "final/axes", "units", "1 (unit vectors)");
    if (run.params().friction > 0.0) {
      // Friction couples rotation to the forces (spheres spin too): the
      // angular velocities. (Frictionless files keep their datasets.)
      std::vector<double> omega;
      for (std::size_t i = 0; i < p.size(); ++i)
        omega.insert(omega.end(), {p.omega[i].x(), p.omega[i].y(), p.omega[i].z()});
      h5_write(f, "final/angular_velocities", H5T_NATIVE_DOUBLE, {p.size(), 3}, omega.data());
      h5_attribute(f, "final/angular_velocities", "units", "sqrt(k / (rho d^3)) (lab frame)");
    }
    write_vector(f, "final/radius", p.radius, "d (mean diameter)");
    write_vector(f, "final/half_length", p.half_length, "d (mean diameter)");
    const auto& b = run.simulation().box();
    const std::vector<double> box = {b.lx, b.ly, b.lz, b.offset};
    write_vector(f, "final/box", box, "d (L_x, L_y, L_z, Lees-Edwards offset)");
    std::vector<double> means, errors;
    std::string names;
    for (const auto& e : result.estimates) {
      means.push_back(e.value.mean);
      errors.push_back(e.value.error);
      names += (names.empty() ? "" : ",") + e.name;
    }
    write_vector(f, "averages/mean", means, "see series units");
    write_vector(f, "averages/error", errors, "see series units");
    h5_attribute(f, "averages/mean", "names", names);
    const std::vector<double> strains = {result.strain_steady, result.strain_averaged,
                                         result.strain_total};
    write_vector(f, "averages/strains", strains,
                 "shear strain: averages begin, averaged, total (series/strain is the same clock)");
    h5_attribute(f, "averages/mean", "stop_reason", stop_reason_name(result.stop_reason));
    if (run.params().dissipation_map == DissipationMapMode::On) {
      const auto& m = run.dissipation_map();
      write_vector(f, "dissipation/ring_lower", m.ring_lower(),
                   "band rings: |z|/h; cap rings: latitude (radian)");
      write_vector(f, "dissipation/ring_upper", m.ring_upper(),
                   "band rings: |z|/h; cap rings: latitude (radian)");
      write_vector(f, "dissipation/ring_area", m.ring_areas(),
                   "d^2: each ring's area on the mean particle (both halves)");
      write_vector(f, "dissipation/power_density", m.power_density(),
                   "k d^2 / sqrt(rho d^3 / k) per d^2 per particle");
      if (m.tangential()) {  // friction: the two parts of power_density
        write_vector(f, "dissipation/normal_power_density", m.normal_power_density(),
                     "k d^2 / sqrt(rho d^3 / k) per d^2 per particle");
        write_vector(f, "dissipation/tangential_power_density", m.tangential_power_density(),
                     "k d^2 / sqrt(rho d^3 / k) per d^2 per particle");
      }
      write_vector(f, "dissipation/contact_density", m.contact_density(),
                   "contacts per d^2 per particle");
      const auto mesh = m.mesh(24);
      std::vector<double> verts;
      for (const auto& v : mesh.vertices) verts.insert(verts.end(), {v.x(), v.y(), v.z()});
      h5_write(f, "dissipation/mesh_vertices", H5T_NATIVE_DOUBLE, {mesh.vertices.size(), 3},
               verts.data());
      h5_attribute(f, "dissipation/mesh_vertices", "units", "d (mean particle, body frame)");
      h5_write(f, "dissipation/mesh_triangles", H5T_NATIVE_UINT32, {mesh.triangles.size() / 3, 3},
               mesh.triangles.data());
      h5_write(f, "dissipation/mesh_triangle_ring", H5T_NATIVE_UINT32, {mesh.triangle_ring.size()},
               mesh.triangle_ring.data());
    }
    if (run.params().snapshot_strain > 0.0 && run.snapshots().frames() > 0)
      write_snapshots(f, run.snapshots());
    file.write_to_disk();  // fsynced; errors carry the OS reason
  }
  fs::rename(tmp, path);
}

}  // namespace rodflow::jobrunner
