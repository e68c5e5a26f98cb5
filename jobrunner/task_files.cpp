#include "task_files.hpp"

#include <cstdio>
#include <filesystem>

#include "h5_archive.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

CheckpointPaths::CheckpointPaths(const std::string& d)
    : dir(d),
      latest(d + "/checkpoint.h5"),
      previous(d + "/checkpoint.prev.h5"),
      temporary(d + "/checkpoint.h5.tmp") {}

std::string save_checkpoint(const CheckpointPaths& paths, ShearRun& run) {
  fs::create_directories(paths.dir);
  {
    H5Archive ar(paths.temporary, false);
    run.checkpoint(ar);
    ar.finish();
  }
  fsync_file(paths.temporary);
  // latest -> previous, temporary -> latest. Between the two renames only the
  // previous file exists, which load_checkpoint falls back to.
  std::error_code ec;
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
      run->checkpoint(ar);
      ar.finish();
      out.run = std::move(run);
      out.from = file;
      return out;
    } catch (const std::exception& e) {
      out.problems += file + ": " + e.what() + "; ";
    }
  }
  return out;
}

namespace {
void write_vector(hid_t f, const std::string& name, const std::vector<double>& v,
                  const std::string& unit) {
  h5_write(f, name, H5T_NATIVE_DOUBLE, {v.size()}, v.data());
  h5_attribute(f, name, "units", unit);
}

std::string unit_of(const std::string& column) {
  if (column == "strain" || column == "mu" || column == "n1" || column == "n2" ||
      column == "phi" || column == "z" || column == "z_nr" || column == "s" ||
      column == "inertial")
    return "1";
  if (column == "theta_av") return "degree";
  if (column == "ly") return "d (mean diameter)";
  if (column == "ke") return "k d^2";
  if (column == "dissipation") return "k d^2 / sqrt(rho d^3 / k)";
  return "k / d";  // stresses
}
}  // namespace

void write_output(const std::string& path, const ShearRun& run, const RunResult& result) {
  const std::string tmp = path + ".tmp";
  {
    H5File file(tmp, true);
    const hid_t f = file.id();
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
    h5_attribute(f, "final/velocities", "units", "sqrt(k / (rho d)) (lab frame, shear flow included)");
    h5_write(f, "final/positions", H5T_NATIVE_DOUBLE, {p.size(), 3}, pos.data());
    h5_attribute(f, "final/positions", "units", "d (mean diameter)");
    h5_write(f, "final/axes", H5T_NATIVE_DOUBLE, {p.size(), 3}, axis.data());
    h5_attribute(f, "final/axes", "units", "1 (unit vectors)");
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
      write_vector(f, "dissipation/power_density", m.power_density(),
                   "k d^2 / sqrt(rho d^3 / k) per d^2 per particle");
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
      h5_write(f, "dissipation/mesh_triangle_ring", H5T_NATIVE_UINT32,
               {mesh.triangle_ring.size()}, mesh.triangle_ring.data());
    }
  }
  fsync_file(tmp);
  fs::rename(tmp, path);
}

}  // namespace rodflow::jobrunner
