// rodflow export-snapshot: the configurations a run kept (--snapshot-strain,
// output.h5 group snapshots/) as files that visualisation tools open.
//   lammps: a LAMMPS-style text dump (one block per frame): id, type,
//           position, orientation quaternion, shape (radius, radius,
//           cylinder length: OVITO's spherocylinder), radius, length; the
//           triclinic box whose tilt xy is the Lees-Edwards offset.
//   xdmf:   an XDMF 3 file (ParaView, meshio) whose data are the datasets of
//           output.h5, referenced by path relative to the XDMF file.
#pragma once

#include <string>

namespace rodflow::jobrunner {

enum class SnapshotFormat { Lammps, Xdmf };

struct ExportSnapshotOptions {
  std::string output;  // a task's output.h5
  SnapshotFormat format = SnapshotFormat::Lammps;
  long long frame = -1;  // >= 0: this frame; -1: the last
  bool all = false;      // every frame (a trajectory)
  std::string out;       // file to write
};

// Throws ParameterError for a frame out of range or a file without
// snapshots, std::runtime_error for I/O errors.
int export_snapshot(const ExportSnapshotOptions& o);

}  // namespace rodflow::jobrunner
