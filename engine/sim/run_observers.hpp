// What a shear run accumulates besides its time series: configurations
// (Snapshots), the dissipation map, the orientation histogram and the
// velocity profile. The run drives them through one small interface:
// attach (before stepping), on_step (after every shear step), on_sample
// (after every sample step), restart (when the steady state begins later
// than the accumulations), and the result's histogram and profile.
#pragma once

#include <cstddef>
#include <vector>

#include "observe/dissipation_map.hpp"
#include "sim/run_parameters.hpp"
#include "sim/simulation.hpp"
#include "system/archive.hpp"

namespace rodflow {

// Configurations of the shear phase, one frame every RunParams::snapshot_strain
// of shear strain from strain 0 (the first frame is the start of the shear).
// Frame k is kept at the end of the first step whose strain is >= k S (one
// frame per step at most). Per frame: the shear strain of the shear phase,
// the simulation time (from the start of the preparation, sqrt(rho d^3 / k)),
// the box (L_x, L_y, L_z, Lees-Edwards offset; d), and per particle, in index
// order (particles keep their index for the whole run), the centre position
// (d, in [0, L) per axis), the orientation quaternion (w, x, y, z: body z ->
// axis) and the axis unit vector. Radius and half length (d) are constant in
// a run and stored once.
struct Snapshots {
  std::vector<double> strain, time;
  std::vector<std::vector<double>> box;           // 4 per frame
  std::vector<std::vector<double>> positions;     // 3 N per frame: x0 y0 z0 x1 ...
  std::vector<std::vector<double>> orientations;  // 4 N per frame: w0 x0 y0 z0 w1 ...
  std::vector<std::vector<double>> axes;          // 3 N per frame
  std::vector<double> radius, half_length;        // N
  std::size_t frames() const noexcept { return strain.size(); }

  template <class Archive>
  void checkpoint(Archive& ar) {
    io_version(ar, "snapshots/version", 1);
    ar.io("snapshots/strain", strain);
    ar.io("snapshots/time", time);
    ar.io("snapshots/box", box);
    ar.io("snapshots/positions", positions);
    ar.io("snapshots/orientations", orientations);
    ar.io("snapshots/axes", axes);
    ar.io("snapshots/radius", radius);
    ar.io("snapshots/half_length", half_length);
  }
};

class RunObservers {
 public:
  RunObservers() = default;
  // Sized by the parameters: theta_bins, profile_bins, the map's rings and
  // parts (dissipation_map on), snapshots (snapshot_strain > 0).
  explicit RunObservers(const RunParams& params);

  // The map into the simulation's sample steps (null when off); again
  // whenever the simulation may have been copied from elsewhere.
  void attach(Simulation& sim);
  // After a step of the shear phase: a snapshot when one is due.
  void on_step(const Simulation& sim);
  // The orientation sample of a sample step (rods; zeros for spheres).
  struct Orientation {
    double theta_av = 0.0, order_s = 0.0;
  };
  // After a sample step: the histogram, the profile and the map take it.
  Orientation on_sample(const Simulation& sim);
  // Empties the histogram, the profile and the map.
  void restart();
  // The histogram as a pdf per degree, the profile y / L_y - 1/2 against
  // <v_x> / (gamma_dot L_y) at the box height ly.
  void fill(double gamma_dot, double ly, std::vector<double>& theta_centres_deg,
            std::vector<double>& theta_pdf, std::vector<double>& profile_y,
            std::vector<double>& profile_vx, double& profile_max_deviation) const;

  const observe::DissipationMap& dissipation_map() const noexcept { return map_; }
  const Snapshots& snapshots() const noexcept { return snapshots_; }

  // The accumulations' state (the histogram, the profile, the map when on),
  // and the snapshots' (when on): the run's checkpoint holds the two at
  // different places.
  template <class Archive>
  void checkpoint_accumulations(Archive& ar) {
    ar.io("run/theta_histogram", theta_hist_);
    ar.io("run/profile_sum", profile_sum_);
    ar.io("run/profile_count", profile_count_);
    if (map_on_) map_.checkpoint(ar);
  }
  template <class Archive>
  void checkpoint_snapshots(Archive& ar) {
    if (snapshot_strain_ > 0.0) snapshots_.checkpoint(ar);
  }

 private:
  // Keeps a frame when the shear strain has reached the next multiple of
  // snapshot_strain (call only with snapshots on).
  void maybe_snapshot(const Simulation& sim);
  observe::DissipationMap fresh_map() const;

  bool map_on_ = false;  // RunParams::dissipation_map
  double q_ = 1.0;
  int band_rings_ = 0, cap_rings_ = 0;
  observe::DissipationParts parts_ = observe::DissipationParts::Normal;
  double snapshot_strain_ = 0.0;  // 0: no snapshots
  std::vector<double> theta_hist_;
  std::vector<double> profile_sum_, profile_count_;
  observe::DissipationMap map_;
  Snapshots snapshots_;
};

}  // namespace rodflow
