#include "sim/shear_run.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "observe/orientation.hpp"
#include "observe/quantities.hpp"
#include "observe/steady_state.hpp"
#include "sim/packing.hpp"
#include "sim/run_parameters.hpp"
#include "system/shape.hpp"

namespace rodflow {

namespace {

constexpr double kDilute = 0.15;    // volume fraction of the random placement
constexpr double kSlowDown = 0.45;  // compression slows down above this volume fraction

}  // namespace

const char* phase_name(Phase ph) noexcept {
  switch (ph) {
    case Phase::Prepare:
      return "prepare";
    case Phase::Equilibrate:
      return "equilibrate";
    case Phase::Average:
      return "average";
    case Phase::Done:
      return "done";
  }
  return "?";
}

const char* stop_reason_name(StopReason r) noexcept {
  switch (r) {
    case StopReason::FixedStrain:
      return "fixed_strain";
    case StopReason::TargetError:
      return "target_error";
    case StopReason::MaxStrain:
      return "max_strain";
    case StopReason::MaxStrainNotSteady:
      return "max_strain_not_steady";
  }
  return "?";
}

const std::vector<double>& TimeSeries::column(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return columns[k];
  throw std::out_of_range("no time series named " + name);
}

const observe::Estimate& RunResult::get(const std::string& name) const {
  for (const auto& e : estimates)
    if (e.name == name) return e.value;
  throw std::out_of_range("no estimate named " + name);
}

ShearRun::ShearRun(const RunParams& params) : params_(params), rng_(params.seed) {
  validate(params_);
  const auto contact = contact_for(params_);
  dt_ = params_.dt_fraction * contact.collision_time;
  gamma_dot_ = params_.inertial_number * std::sqrt(params_.pressure);
  l_max_ = longest_particle(params_) + params_.skin;

  Particles p =
      make_particles(params_.particles, params_.aspect_ratio, params_.polydispersity, rng_);
  const double side = box_side(params_);
  geometry::ShearedBox box;
  box.lx = box.lz = side;
  const double phi_end = params_.volume_fraction > 0 ? params_.volume_fraction : kPackingGuess;
  ly_target_ = particle_volume(p) / (params_.volume_fraction > 0 ? params_.volume_fraction : 1.0) /
               (side * side);
  box.ly = side * phi_end / std::min(kDilute, 0.5 * phi_end);
  place_randomly(p, box, rng_);
  particle_volume_ = particle_volume(p);

  StepSettings s;
  s.dt = dt_;
  s.gamma_dot = 0.0;
  s.skin = params_.skin;
  s.target_pressure = params_.pressure;
  s.overlap_limit = params_.overlap_limit;
  s.sort_interval = 20;
  // Preparation: compress at a fixed slow rate with strong drag
  // (overdamped: the velocity relaxes within a few collision times).
  s.control = ShearControl::Volume;
  s.max_box_rate = 0.01 / contact.collision_time;
  s.imposed_box_rate = -s.max_box_rate;
  s.drag_rate = 1.0 / contact.collision_time;
  s.controller_time = params_.controller_time * side;
  // Frictional spheres spin: the spinning-sphere path (docs/physics.md#friction).
  const bool frictional = params_.friction > 0.0;
  const bool sphere = params_.aspect_ratio == 1.0 && params_.path == PathChoice::Auto;
  const ShapePath path = !sphere      ? ShapePath::Rod
                         : frictional ? ShapePath::SpinningSphere
                                      : ShapePath::Sphere;
  sim_.emplace(std::move(p), box, contact, s, path);
  if (params_.friction > 0.0) sim_->set_friction(friction_for(params_));
  window_steps_ =
      std::max<std::uint64_t>(1000, static_cast<std::uint64_t>(2.0 * s.controller_time / dt_));

  series_.names.clear();
  for (const auto& q : observe::kQuantities)
    if (observe::recorded_for(q, params_.friction)) series_.names.emplace_back(q.name);
  series_.columns.assign(series_.names.size(), {});
  theta_hist_.assign(static_cast<std::size_t>(params_.theta_bins), 0.0);
  profile_sum_.assign(static_cast<std::size_t>(params_.profile_bins), 0.0);
  profile_count_.assign(static_cast<std::size_t>(params_.profile_bins), 0.0);
  if (params_.dissipation_map == DissipationMapMode::On)
    map_ = observe::DissipationMap(params_.aspect_ratio, params_.map_band_rings,
                                   params_.map_cap_rings, map_parts());
  const double strain_per_step = gamma_dot_ * dt_;
  sample_every_ = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(params_.sample_strain / strain_per_step)));
  // Automatic stopping looks at the series every strain 0.5 (>= 20 samples).
  check_every_ = std::max<std::uint64_t>(
      20, static_cast<std::uint64_t>(std::llround(0.5 / params_.sample_strain)));
}

double ShearRun::total_strain() const noexcept {
  if (!adaptive()) return params_.strain_equilibrate + params_.strain_average;
  if (!steady_found_ || last_error_ <= 0.0) return params_.strain_max;
  const auto& strain = series_.columns[0];
  const double start = strain[steady_index_];
  const double averaged = std::max(strain.back() - start, params_.sample_strain);
  const double ratio = last_error_ / params_.target_error;
  const double needed = std::max(params_.strain_average, averaged * ratio * ratio);
  return std::min(params_.strain_max, start + needed);
}

void ShearRun::set_threads(int threads) {
  sim_->set_threads(threads);  // checks the range
  threads_ = threads;
}

void ShearRun::warm_start_from(const ShearRun& parent) {
  const RunParams& q = parent.params_;
  if (q.particles != params_.particles || q.aspect_ratio != params_.aspect_ratio ||
      q.pressure != params_.pressure || q.volume_fraction != params_.volume_fraction ||
      q.polydispersity != params_.polydispersity || q.restitution != params_.restitution) {
    throw ParameterError(
        "warm start needs a parent of the same Q, N, p_y, e, polydispersity "
        "and control: parent has Q = " +
        short_number(q.aspect_ratio) + ", N = " + std::to_string(q.particles) + ", this task Q = " +
        short_number(params_.aspect_ratio) + ", N = " + std::to_string(params_.particles));
  }
  if (parent.phase_ == Phase::Prepare) {
    throw ParameterError("warm start from a run that is still in preparation");
  }
  sim_ = parent.sim_;
  sim_->set_threads(threads_);
  prep_steps_ = 0;
  start_shear();
}

std::uint64_t ShearRun::remaining_shear_steps() const noexcept {
  const double left = std::max(0.0, total_strain() - strain());
  return static_cast<std::uint64_t>(left / (gamma_dot_ * dt_));
}

void ShearRun::prepare_steps(std::uint64_t n) {
  Simulation& sim = *sim_;
  StepSettings& s = sim.settings_mutable();
  const bool stress = params_.volume_fraction <= 0.0;
  for (std::uint64_t k = 0; k < n && phase_ == Phase::Prepare; ++k) {
    sim.step(false);
    ++prep_steps_;
    if (prep_stage_ == 0) {
      // Compress fast while dilute. Beyond kSlowDown, stress control goes
      // over to a proportional loop, d ln L_y / dt = G (P_yy - p_y) / p_y
      // with G a tenth of the fast rate: a slow compression while P_yy << p_y
      // (the pressure of an unjammed packing is mostly viscous), settling on
      // p_y without overshoot. Volume control compresses at rate G until the
      // target volume fraction.
      const double phi = particle_volume_ / sim.box().volume();
      if (phi <= kSlowDown && !(!stress && sim.box().ly <= ly_target_)) continue;
      const double slow = 0.1 * s.max_box_rate;
      if (stress) {
        s.control = ShearControl::Stress;
        s.controller_time = params_.pressure / (sim.contact_params().stiffness * slow);
        prep_stage_ = 1;
      } else if (sim.box().ly <= ly_target_) {
        s.imposed_box_rate = 0.0;
        sim.set_box_rate(0.0);
        sim.scale_ly(ly_target_ / sim.box().ly);
        prep_stage_ = 1;
      } else {
        s.imposed_box_rate = -slow;
      }
      continue;
    }
    window_pressure_ += sim.pressure_yy();
    if (++window_count_ < window_steps_) continue;
    // End of a settling window: converged when the mean P_yy is within 5 %
    // of p_y (stress control) and the packing has come to rest.
    const double mean_p = window_pressure_ / static_cast<double>(window_count_);
    window_pressure_ = 0.0;
    window_count_ = 0;
    ++windows_;
    const double ke = sim.kinetic_energy() / static_cast<double>(params_.particles);
    const bool settled = ke < 1e-3 * params_.pressure;  // per particle, p d^3 units
    // 5 % is plenty: the shear phase re-equilibrates the packing anyway.
    const bool on_target = !stress || std::abs(mean_p - params_.pressure) < 0.05 * params_.pressure;
    if (settled && on_target) {
      start_shear();
    } else if (windows_ > 400) {
      throw PreparationError("preparation did not converge after " + std::to_string(prep_steps_) +
                             " steps: mean P_yy = " + short_number(mean_p) +
                             " for target p_y = " + short_number(params_.pressure) +
                             ", kinetic energy per particle " + short_number(ke));
    }
  }
}

void ShearRun::start_shear() {
  Simulation& sim = *sim_;
  StepSettings& s = sim.settings_mutable();
  s.drag_rate = 0.0;
  s.gamma_dot = gamma_dot_;
  s.controller_time = params_.controller_time * sim.box().lx;
  s.controller_gain = params_.controller_gain;
  s.control = params_.volume_fraction > 0.0 ? ShearControl::Volume : ShearControl::Stress;
  s.imposed_box_rate = 0.0;
  // Follow dilatancy at any I: allow box strain rates up to the shear rate.
  s.max_box_rate = std::max(s.max_box_rate, gamma_dot_);
  sim.impose_shear_profile();
  sim.set_clock(sim.time(), 0.0, sim.steps());
  // With a target error the samples start at once: the steady state is
  // found in the series, not assumed.
  phase_ = params_.strain_equilibrate > 0.0 && !adaptive() ? Phase::Equilibrate : Phase::Average;
  if (params_.snapshot_strain > 0.0) maybe_snapshot();
}

void ShearRun::maybe_snapshot() {
  const Simulation& sim = *sim_;
  // Frame k at strain >= k S: k S computed afresh, so no drift of the grid.
  if (sim.strain() < static_cast<double>(snapshots_.frames()) * params_.snapshot_strain) return;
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

void ShearRun::adopt_vocabulary() {
  // This run's series: the table's quantities it records (observe::recorded_for).
  std::vector<std::string_view> own;
  for (const auto& q : observe::kQuantities)
    if (observe::recorded_for(q, params_.friction)) own.push_back(q.name);
  auto& names = series_.names;
  bool prefix =
      names.size() <= own.size() && series_.columns.size() == names.size() && !names.empty();
  for (std::size_t k = 0; prefix && k < names.size(); ++k) prefix = names[k] == own[k];
  if (!prefix) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw CheckpointError("checkpoint series (" + list + ") are not this build's quantities " +
                          "(observe/quantities.hpp) for this run nor a prefix of them");
  }
  const std::size_t samples = series_.columns[0].size();
  for (std::size_t k = names.size(); k < own.size(); ++k) {
    names.emplace_back(own[k]);
    series_.columns.emplace_back(samples, std::numeric_limits<double>::quiet_NaN());
  }
}

observe::DissipationParts ShearRun::map_parts() const noexcept {
  return params_.friction > 0.0 ? observe::DissipationParts::NormalAndTangential
                                : observe::DissipationParts::Normal;
}

void ShearRun::reset_accumulators() {
  std::fill(theta_hist_.begin(), theta_hist_.end(), 0.0);
  std::fill(profile_sum_.begin(), profile_sum_.end(), 0.0);
  std::fill(profile_count_.begin(), profile_count_.end(), 0.0);
  if (params_.dissipation_map == DissipationMapMode::On)
    map_ = observe::DissipationMap(params_.aspect_ratio, params_.map_band_rings,
                                   params_.map_cap_rings, map_parts());
  accumulated_from_ = series_.columns[0].size();
}

void ShearRun::check_steady_state() {
  const std::size_t n = series_.columns[0].size();
  // The transient ends where the slowest of these has settled.
  std::vector<std::string> watched;
  for (const auto& q : observe::kQuantities)
    if (q.watched && observe::applies_to(q, params_.aspect_ratio, params_.friction))
      watched.emplace_back(q.name);
  if (std::find(watched.begin(), watched.end(), params_.target_quantity) == watched.end())
    watched.push_back(params_.target_quantity);
  // Nothing before strain_steady_min is a candidate: the detection looks at
  // the samples from there on.
  const auto& strain = series_.columns[0];
  const std::size_t from = static_cast<std::size_t>(
      std::lower_bound(strain.begin(), strain.end(), params_.strain_steady_min) - strain.begin());
  std::size_t index = from;
  bool steady = from < n;
  for (const auto& name : watched) {
    if (!steady) break;
    const auto t =
        observe::mser_truncation(std::span<const double>(series_.column(name)).subspan(from));
    steady = steady && t.steady;
    index = std::max(index, from + t.index);
  }
  if (steady) {
    steady_found_ = 1;
    steady_index_ = index;
    // The histograms must not hold transient samples.
    if (steady_index_ > accumulated_from_) reset_accumulators();
    const auto& column = series_.column(params_.target_quantity);
    const std::vector<double> tail(column.begin() + static_cast<std::ptrdiff_t>(steady_index_),
                                   column.end());
    const auto e = observe::block_average(tail);
    last_error_ = e.error;
    // The histograms, profile and dissipation map (from accumulated_from_,
    // which the reset above keeps >= steady_index_) must span the averaging
    // strain, and with them the averages: a run that stopped right after
    // such a reset wrote empty maps and histograms.
    const bool long_enough = strain_accumulated() >= params_.strain_average;
    if (long_enough && e.converged && e.error <= params_.target_error) {
      stop_reason_ = StopReason::TargetError;
      phase_ = Phase::Done;
      return;
    }
  }
  if (sim_->strain() >= params_.strain_max) {
    if (!steady_found_) {
      steady_index_ = std::min(std::max(n / 2, from), n - 1);
      stop_reason_ = StopReason::MaxStrainNotSteady;
    } else {
      stop_reason_ = StopReason::MaxStrain;
    }
    phase_ = Phase::Done;
  }
}

void ShearRun::advance(std::uint64_t max_steps) {
  // (Re)attach the map: the simulation may have been copied from elsewhere.
  sim_->set_dissipation_map(params_.dissipation_map == DissipationMapMode::On ? &map_ : nullptr);
  std::uint64_t left = max_steps;
  while (left > 0 && phase_ != Phase::Done) {
    if (phase_ == Phase::Prepare) {
      const std::uint64_t before = prep_steps_;
      prepare_steps(left);
      left -= std::min(left, prep_steps_ - before);
      continue;
    }
    Simulation& sim = *sim_;
    if (sim.box().ly < 2.0 * l_max_) {
      throw NumericalBlowUp(
          "box collapsed at step " + std::to_string(sim.steps()) +
          ": L_y = " + short_number(sim.box().ly) + " is below twice (longest particle + skin) = " +
          short_number(2.0 * l_max_) + " (the shear dilated too little or p_y is too high)");
    }
    if (phase_ == Phase::Equilibrate) {
      sim.step(false);
      --left;
      if (params_.snapshot_strain > 0.0) maybe_snapshot();
      if (sim.strain() >= params_.strain_equilibrate) phase_ = Phase::Average;
      continue;
    }
    // Average: only every sample_every-th step measures anything.
    const bool sample = (sim.steps() % sample_every_) == 0;
    sim.step(sample);
    --left;
    if (params_.snapshot_strain > 0.0) maybe_snapshot();
    if (sample) record_sample();
    if (adaptive()) {
      const bool check = sample && series_.columns[0].size() % check_every_ == 0;
      if (check || sim.strain() >= params_.strain_max) check_steady_state();
    } else if (sim.strain() >= total_strain()) {
      phase_ = Phase::Done;
    }
  }
}

void ShearRun::record_sample() {
  const Simulation& sim = *sim_;
  const auto st = sim.last_stress();
  const Mat3 sigma = st.sigma();
  const bool stress = params_.volume_fraction <= 0.0;
  const double py = stress ? params_.pressure : -sigma(1, 1);
  const auto& p = sim.particles();
  const auto n = static_cast<double>(p.size());

  const double phi = particle_volume_ / sim.box().volume();
  const auto& counts = sim.contact_counts();
  double nonrattler = 0.0, nonrattler_contacts = 0.0;
  for (auto c : counts) {
    if (c >= 2) {
      nonrattler += 1.0;
      nonrattler_contacts += c;
    }
  }
  double theta_av = 0.0, order_s = 0.0;
  if (sim.path() == ShapePath::Rod && params_.aspect_ratio > 1.0) {
    const auto o = observe::orientation_sample(p.u, theta_hist_);
    theta_av = o.theta_mean_deg;
    order_s = o.order_s;
  }
  // Velocity profile across y (to check for shear banding).
  const double ly = sim.box().ly;
  const auto bins = profile_sum_.size();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto b = std::min(bins - 1, static_cast<std::size_t>(p.x[i].y() / ly * bins));
    profile_sum_[b] += p.v[i].x();
    profile_count_[b] += 1.0;
  }
  using observe::qi;
  std::array<double, observe::kQuantities.size()> values;
  values.fill(std::numeric_limits<double>::quiet_NaN());  // a missing computation shows
  values[qi("strain")] = sim.strain();
  values[qi("mu")] = sigma(0, 1) / py;
  values[qi("n1")] = (sigma(0, 0) - sigma(1, 1)) / py;
  values[qi("n2")] = (sigma(1, 1) - sigma(2, 2)) / py;
  values[qi("phi")] = phi;
  values[qi("z")] = 2.0 * static_cast<double>(sim.last_contact_total()) / n;
  values[qi("z_nr")] = nonrattler > 0 ? nonrattler_contacts / nonrattler : 0.0;
  values[qi("p")] = -sigma.trace() / 3.0;
  values[qi("sxx")] = sigma(0, 0);
  values[qi("syy")] = sigma(1, 1);
  values[qi("szz")] = sigma(2, 2);
  values[qi("sxy")] = sigma(0, 1);
  values[qi("syx")] = sigma(1, 0);
  values[qi("ly")] = ly;
  values[qi("theta_av")] = theta_av;
  values[qi("s")] = order_s;
  values[qi("ke")] = sim.kinetic_energy() / n;
  values[qi("inertial")] = -sigma(1, 1) > 0 ? gamma_dot_ / std::sqrt(-sigma(1, 1)) : 0.0;
  values[qi("dissipation")] = sim.last_dissipation();
  if (sim.frictional()) {
    // 0 in a sample without a contact that bears a normal force: none slides
    // and no friction is mobilised.
    const FrictionSample& f = sim.last_friction_sample();
    const auto loaded = static_cast<double>(f.loaded);
    values[qi("sliding_fraction")] = f.loaded > 0 ? static_cast<double>(f.sliding) / loaded : 0.0;
    values[qi("mobilisation")] = f.loaded > 0 ? f.mobilisation_sum / loaded : 0.0;
    values[qi("dissipation_t")] = f.dissipation;
  }
  // The run's series holds the quantities recorded_for it, in the table's order.
  std::size_t column = 0;
  for (std::size_t k = 0; k < values.size(); ++k)
    if (observe::recorded_for(observe::kQuantities[k], params_.friction))
      series_.columns[column++].push_back(values[k]);
  if (params_.dissipation_map == DissipationMapMode::On) map_.end_sample(p.size());
}

RunResult ShearRun::result() const {
  RunResult r;
  const Simulation& sim = *sim_;
  // Fixed protocol: every sample is steady; automatic: from steady_index_.
  const auto first = static_cast<std::ptrdiff_t>(
      std::min<std::uint64_t>(steady_index_, series_.columns[0].size() - 1));
  for (std::size_t k = 1; k < series_.names.size(); ++k) {
    const auto& c = series_.columns[k];
    r.estimates.push_back({series_.names[k], observe::block_average(
                                                 std::vector<double>(c.begin() + first, c.end()))});
  }
  const std::size_t bins = theta_hist_.size();
  double total = 0.0;
  for (double h : theta_hist_) total += h;
  const double width = 180.0 / static_cast<double>(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    r.theta_bin_centres_deg.push_back(-90.0 + (static_cast<double>(b) + 0.5) * width);
    r.theta_pdf.push_back(total > 0 ? theta_hist_[b] / (total * width) : 0.0);
  }
  const double ly = sim.box().ly;
  const auto pb = profile_sum_.size();
  for (std::size_t b = 0; b < pb; ++b) {
    const double y = (static_cast<double>(b) + 0.5) / static_cast<double>(pb) - 0.5;
    const double vx =
        profile_count_[b] > 0 ? profile_sum_[b] / profile_count_[b] / (gamma_dot_ * ly) : 0.0;
    r.profile_y.push_back(y);
    r.profile_vx.push_back(vx);
    r.profile_max_deviation = std::max(r.profile_max_deviation, std::abs(vx - y));
  }
  r.samples = series_.columns[0].size();
  const auto& strain = series_.columns[0];
  r.strain_steady = adaptive() ? (r.samples ? strain[static_cast<std::size_t>(first)] : 0.0)
                               : params_.strain_equilibrate;
  r.strain_averaged = r.samples ? strain.back() - r.strain_steady : 0.0;
  r.strain_total = sim.strain();
  r.stop_reason = stop_reason_;
  r.samples = r.samples - static_cast<std::uint64_t>(first);
  r.steps = sim.steps();
  r.preparation_steps = prep_steps_;
  r.neighbor_builds = sim.neighbor_builds();
  r.dt = dt_;
  r.collision_time = sim.contact_params().collision_time;
  r.damping = sim.contact_params().damping;
  r.gamma_dot = gamma_dot_;
  r.lx = sim.box().lx;
  r.lz = sim.box().lz;
  return r;
}

}  // namespace rodflow
