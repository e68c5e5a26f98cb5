#include "io/snapshot_export.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "io/h5_archive.hpp"
#include "io/json_writer.hpp"
#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

struct Frames {
  std::size_t frames = 0, n = 0;
  std::vector<double> strain, box, positions, orientations, radius, length;
};

std::vector<double> read_doubles(hid_t f, const std::string& file, const std::string& name,
                                 std::size_t expected) {
  std::vector<double> v = h5_read_doubles(f, file, name);
  if (v.size() != expected)
    throw std::runtime_error(file + ": dataset " + name + " has " + std::to_string(v.size()) +
                             " values, expected " + std::to_string(expected));
  return v;
}

Frames read_frames(const std::string& path) {
  H5File file(path, H5File::Mode::Read);
  const hid_t f = file.id();
  if (!h5_exists(f, "snapshots/strain"))
    throw ParameterError("--input " + path +
                         " has no snapshots (group snapshots/): the run had --snapshot-strain 0; "
                         "run it with --snapshot-strain S > 0");
  Frames fr;
  fr.frames = h5_dims(f, "snapshots/strain").at(0);
  fr.n = h5_dims(f, "snapshots/radius").at(0);
  fr.strain = read_doubles(f, path, "snapshots/strain", fr.frames);
  fr.box = read_doubles(f, path, "snapshots/box", 4 * fr.frames);
  fr.positions = read_doubles(f, path, "snapshots/positions", 3 * fr.n * fr.frames);
  fr.orientations = read_doubles(f, path, "snapshots/orientations", 4 * fr.n * fr.frames);
  fr.radius = read_doubles(f, path, "snapshots/radius", fr.n);
  fr.length = read_doubles(f, path, "snapshots/length", fr.n);
  return fr;
}

std::ofstream open_out(const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  return out;
}

void close_out(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}

std::string g17(double x) { return json_number(x); }

// One dump block. The Lees-Edwards box is the triclinic cell a = (L_x, 0, 0),
// b = (tilt, L_y, 0), c = (0, 0, L_z), tilt the offset taken into
// [-L_x/2, L_x/2) (the same lattice); positions are moved by multiples of
// L_x along x into that cell.
void write_lammps_frame(std::ostream& out, const Frames& fr, std::size_t k) {
  const double* b = &fr.box[4 * k];
  const double lx = b[0], ly = b[1], lz = b[2];
  double tilt = b[3] - lx * std::floor(b[3] / lx + 0.5);
  if (tilt >= 0.5 * lx) tilt -= lx;
  out << "ITEM: TIMESTEP\n" << k << "\nITEM: NUMBER OF ATOMS\n" << fr.n << "\n";
  out << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n";
  out << g17(std::min(0.0, tilt)) << " " << g17(lx + std::max(0.0, tilt)) << " " << g17(tilt)
      << "\n";
  out << "0 " << g17(ly) << " 0\n0 " << g17(lz) << " 0\n";
  out << "ITEM: ATOMS id type x y z quatw quati quatj quatk shapex shapey shapez radius length\n";
  for (std::size_t i = 0; i < fr.n; ++i) {
    const double* x = &fr.positions[3 * (k * fr.n + i)];
    const double* q = &fr.orientations[4 * (k * fr.n + i)];
    const double shift = x[1] / ly * tilt;
    const double xs = shift + (x[0] - shift) - lx * std::floor((x[0] - shift) / lx);
    const double r = fr.radius[i], len = fr.length[i];
    out << i + 1 << " 1 " << g17(xs) << " " << g17(x[1]) << " " << g17(x[2]) << " " << g17(q[0])
        << " " << g17(q[1]) << " " << g17(q[2]) << " " << g17(q[3]) << " " << g17(r) << " "
        << g17(r) << " " << g17(len) << " " << g17(r) << " " << g17(len) << "\n";
  }
}

std::string data_item(const std::string& h5, const std::string& dataset, const std::string& dims,
                      const char* type = "Float", int precision = 8) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" +
         std::to_string(precision) + "\" Format=\"HDF\">" + h5 + ":" + dataset + "</DataItem>";
}

// A grid of one frame; with_time: as a step of a temporal collection (the
// time is the shear strain).
void write_xdmf_grid(std::ostream& out, const Frames& fr, std::size_t k, const std::string& h5,
                     const std::string& indent, bool with_time) {
  const std::string n = std::to_string(fr.n), frame = "/snapshots/frames/" + std::to_string(k);
  out << indent << "<Grid Name=\"frame " << k << "\" GridType=\"Uniform\">\n";
  if (with_time) out << indent << "  <Time Value=\"" << g17(fr.strain[k]) << "\"/>\n";
  out << indent << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\">\n"
      << indent << "    " << data_item(h5, "/snapshots/vertex_ids", n, "Int", 4) << "\n"
      << indent << "  </Topology>\n";
  out << indent << "  <Geometry GeometryType=\"XYZ\">\n"
      << indent << "    " << data_item(h5, frame + "/positions", n + " 3") << "\n"
      << indent << "  </Geometry>\n";
  auto attribute = [&](const char* name, const char* type, const std::string& dataset,
                       const std::string& dims) {
    out << indent << "  <Attribute Name=\"" << name << "\" AttributeType=\"" << type
        << "\" Center=\"Node\">\n"
        << indent << "    " << data_item(h5, dataset, dims) << "\n"
        << indent << "  </Attribute>\n";
  };
  attribute("orientation", "Vector", frame + "/axes", n + " 3");
  attribute("radius", "Scalar", "/snapshots/radius", n);
  attribute("length", "Scalar", "/snapshots/length", n);
  out << indent << "</Grid>\n";
}

}  // namespace

int export_snapshot(const ExportSnapshotOptions& o) {
  const Frames fr = read_frames(o.output);
  if (fr.frames == 0) throw ParameterError("--input " + o.output + " holds no frames");
  if (o.frame >= 0 && static_cast<std::size_t>(o.frame) >= fr.frames)
    throw ParameterError("--frame " + std::to_string(o.frame) + " is out of range: " + o.output +
                         " has " + std::to_string(fr.frames) + " frames (0 to " +
                         std::to_string(fr.frames - 1) + ")");
  const std::size_t first =
      o.all ? 0 : (o.frame >= 0 ? static_cast<std::size_t>(o.frame) : fr.frames - 1);
  const std::size_t last = o.all ? fr.frames - 1 : first;
  std::ofstream out = open_out(o.out);
  if (o.format == SnapshotFormat::Lammps) {
    for (std::size_t k = first; k <= last; ++k) write_lammps_frame(out, fr, k);
  } else {
    // Datasets are referenced relative to the XDMF file (as ParaView and
    // meshio resolve them).
    const fs::path dir = fs::absolute(fs::path(o.out)).parent_path();
    const std::string h5 = fs::relative(fs::absolute(o.output), dir).generic_string();
    if (h5.find(':') != std::string::npos)
      throw ParameterError("--input " + o.output +
                           ": a path with ':' cannot be referenced from XDMF");
    out << "<?xml version=\"1.0\"?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
    if (o.all) {
      out << "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      for (std::size_t k = first; k <= last; ++k) write_xdmf_grid(out, fr, k, h5, "      ", true);
      out << "    </Grid>\n";
    } else {
      write_xdmf_grid(out, fr, first, h5, "    ", false);
    }
    out << "  </Domain>\n</Xdmf>\n";
  }
  close_out(out, o.out);
  std::fprintf(stderr, "export-snapshot: %zu frame(s) of %zu particles -> %s\n", last - first + 1,
               fr.n, o.out.c_str());
  return 0;
}

}  // namespace rodflow::jobrunner
