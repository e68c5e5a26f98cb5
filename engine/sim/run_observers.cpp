#include "sim/run_observers.hpp"

#include <algorithm>
#include <cmath>

#include "observe/orientation.hpp"

namespace rodflow {

RunObservers::RunObservers(const RunParams& params)
    : map_on_(params.dissipation_map == DissipationMapMode::On),
      q_(params.q),
      band_rings_(params.map_band_rings),
      cap_rings_(params.map_cap_rings),
      // With friction, the tangential part apart.
      parts_(params.friction > 0.0 ? observe::DissipationParts::NormalAndTangential
                                   : observe::DissipationParts::Normal),
      snapshot_strain_(params.snapshot_strain) {
  theta_hist_.assign(static_cast<std::size_t>(params.theta_bins), 0.0);
  profile_sum_.assign(static_cast<std::size_t>(params.profile_bins), 0.0);
  profile_count_.assign(static_cast<std::size_t>(params.profile_bins), 0.0);
  if (map_on_) map_ = fresh_map();
}

observe::DissipationMap RunObservers::fresh_map() const {
  return observe::DissipationMap(q_, band_rings_, cap_rings_, parts_);
}

void RunObservers::attach(Simulation& sim) { sim.set_dissipation_map(map_on_ ? &map_ : nullptr); }

void RunObservers::on_step(const Simulation& sim) {
  if (snapshot_strain_ > 0.0) maybe_snapshot(sim);
}

RunObservers::Orientation RunObservers::on_sample(const Simulation& sim) {
  const auto& p = sim.particles();
  Orientation o;
  if (sim.path() == ShapePath::Rod && q_ > 1.0) {
    const auto s = observe::orientation_sample(p.u, theta_hist_);
    o.theta_av = s.theta_mean_deg;
    o.order_s = s.order_s;
  }
  // Velocity profile across y (to check for shear banding).
  const double ly = sim.box().ly;
  const auto bins = profile_sum_.size();
  for (std::size_t i = 0; i < p.size(); ++i) {
    // NOLINTNEXTLINE(bugprone-narrowing-conversions): bins (a few hundred) is exact as a double
    const auto b = std::min(bins - 1, static_cast<std::size_t>(p.x[i].y() / ly * bins));
    profile_sum_[b] += p.v[i].x();
    profile_count_[b] += 1.0;
  }
  if (map_on_) map_.end_sample(p.size());
  return o;
}

void RunObservers::restart() {
  std::fill(theta_hist_.begin(), theta_hist_.end(), 0.0);
  std::fill(profile_sum_.begin(), profile_sum_.end(), 0.0);
  std::fill(profile_count_.begin(), profile_count_.end(), 0.0);
  if (map_on_) map_ = fresh_map();
}

void RunObservers::fill(double gamma_dot, double ly, std::vector<double>& theta_centres_deg,
                        std::vector<double>& theta_pdf, std::vector<double>& profile_y,
                        std::vector<double>& profile_vx, double& profile_max_deviation) const {
  const std::size_t bins = theta_hist_.size();
  double total = 0.0;
  for (double h : theta_hist_) total += h;
  const double width = 180.0 / static_cast<double>(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    theta_centres_deg.push_back(-90.0 + (static_cast<double>(b) + 0.5) * width);
    theta_pdf.push_back(total > 0 ? theta_hist_[b] / (total * width) : 0.0);
  }
  const auto pb = profile_sum_.size();
  for (std::size_t b = 0; b < pb; ++b) {
    const double y = (static_cast<double>(b) + 0.5) / static_cast<double>(pb) - 0.5;
    const double vx =
        profile_count_[b] > 0 ? profile_sum_[b] / profile_count_[b] / (gamma_dot * ly) : 0.0;
    profile_y.push_back(y);
    profile_vx.push_back(vx);
    profile_max_deviation = std::max(profile_max_deviation, std::abs(vx - y));
  }
}

void RunObservers::maybe_snapshot(const Simulation& sim) {
  // Frame k at strain >= k S: k S computed afresh, so no drift of the grid.
  if (sim.strain() < static_cast<double>(snapshots_.frames()) * snapshot_strain_) return;
  const auto& p = sim.particles();
  const auto& b = sim.box();
  Snapshots& s = snapshots_;
  if (s.radius.empty()) {
    s.radius = p.radius;
    s.half_length = p.half_length;
  }
  s.strain.push_back(sim.strain());
  s.time.push_back(sim.time());
  s.box.push_back({b.lx, b.ly, b.lz, b.offset});
  std::vector<double> x, q, u;
  x.reserve(3 * p.size());
  q.reserve(4 * p.size());
  u.reserve(3 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    x.insert(x.end(), {p.x[i].x(), p.x[i].y(), p.x[i].z()});
    q.insert(q.end(), {p.q[i].w(), p.q[i].x(), p.q[i].y(), p.q[i].z()});
    u.insert(u.end(), {p.u[i].x(), p.u[i].y(), p.u[i].z()});
  }
  s.positions.push_back(std::move(x));
  s.orientations.push_back(std::move(q));
  s.axes.push_back(std::move(u));
}

}  // namespace rodflow
