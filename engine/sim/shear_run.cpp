#include "sim/shear_run.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "observe/quantities.hpp"
#include "sim/packing.hpp"
#include "sim/run_parameters.hpp"
#include "system/shape.hpp"

namespace rodflow {

namespace {

constexpr double kDilute = 0.15;  // volume fraction of the random placement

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

const observe::Estimate& RunResult::get(const std::string& name) const {
  for (const auto& e : estimates)
    if (e.name == name) return e.value;
  throw std::out_of_range("no estimate named " + name);
}

ShearRun::ShearRun(const RunParams& params) : params_(params), rng_(params.seed) {
  validate(params_);
  const auto contact = contact_for(params_);
  dt_ = params_.dt_fraction * contact.collision_time;
  gamma_dot_ = params_.inertial * std::sqrt(params_.pressure);
  l_max_ = longest_particle(params_) + params_.skin;

  Particles p = make_particles(params_.particles, params_.q, params_.polydispersity, rng_);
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
  const bool sphere = params_.q == 1.0 && params_.path == PathChoice::Auto;
  const ShapePath path = !sphere      ? ShapePath::Rod
                         : frictional ? ShapePath::SpinningSphere
                                      : ShapePath::Sphere;
  sim_.emplace(std::move(p), box, contact, s, path);
  if (params_.friction > 0.0) sim_->set_friction(friction_for(params_));
  sim_->set_pair_damping(pair_damping_for(params_));
  prep_ = Preparation(
      std::max<std::uint64_t>(1000, static_cast<std::uint64_t>(2.0 * s.controller_time / dt_)));

  series_.names.clear();
  for (const auto& q : observe::kQuantities)
    if (observe::recorded_for(q, params_.friction)) series_.names.emplace_back(q.name);
  series_.columns.assign(series_.names.size(), {});
  observers_ = RunObservers(params_);
  const double strain_per_step = gamma_dot_ * dt_;
  sample_every_ = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::llround(params_.sample_strain / strain_per_step)));
  stopping_ = StoppingRule(params_);
}

void ShearRun::set_threads(int threads) {
  sim_->set_threads(threads);  // checks the range
  threads_ = threads;
}

void ShearRun::warm_start_from(const ShearRun& parent) {
  const RunParams& from = parent.params_;
  if (from.particles != params_.particles || from.q != params_.q ||
      from.pressure != params_.pressure || from.volume_fraction != params_.volume_fraction ||
      from.polydispersity != params_.polydispersity || from.restitution != params_.restitution) {
    throw ParameterError(
        "warm start needs a parent of the same Q, N, p_y, e, polydispersity "
        "and control: parent has Q = " +
        short_number(from.q) + ", N = " + std::to_string(from.particles) + ", this task Q = " +
        short_number(params_.q) + ", N = " + std::to_string(params_.particles));
  }
  if (parent.phase_ == Phase::Prepare) {
    throw ParameterError("warm start from a run that is still in preparation");
  }
  sim_ = parent.sim_;
  sim_->set_threads(threads_);
  sim_->set_pair_damping(pair_damping_for(params_));  // this task's dashpot
  prep_.clear_steps();
  start_shear();
}

std::uint64_t ShearRun::remaining_shear_steps() const noexcept {
  const double left = std::max(0.0, total_strain() - strain());
  return static_cast<std::uint64_t>(left / (gamma_dot_ * dt_));
}

void ShearRun::prepare_steps(std::uint64_t n) {
  if (prep_.advance(*sim_, params_, n, ly_target_, particle_volume_)) start_shear();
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
  observers_.on_step(sim);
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

void ShearRun::check_steady_state() {
  const StoppingRule::Decision d = stopping_.check(params_, series_, sim_->strain());
  if (d.reset_accumulated) observers_.restart();
  if (d.done) phase_ = Phase::Done;
}

void ShearRun::advance(std::uint64_t max_steps) {
  // (Re)attach the map: the simulation may have been copied from elsewhere.
  observers_.attach(*sim_);
  std::uint64_t left = max_steps;
  while (left > 0 && phase_ != Phase::Done) {
    if (phase_ == Phase::Prepare) {
      const std::uint64_t before = prep_.steps();
      prepare_steps(left);
      left -= std::min(left, prep_.steps() - before);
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
      observers_.on_step(sim);
      if (sim.strain() >= params_.strain_equilibrate) phase_ = Phase::Average;
      continue;
    }
    // Average: only every sample_every-th step measures anything.
    const bool sample = (sim.steps() % sample_every_) == 0;
    sim.step(sample);
    --left;
    observers_.on_step(sim);
    if (sample) record_sample();
    if (adaptive()) {
      const bool check = sample && stopping_.check_due(series_.columns[0].size());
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
  // The histogram, the profile and the map take the sample.
  const RunObservers::Orientation o = observers_.on_sample(sim);
  const double theta_av = o.theta_av, order_s = o.order_s;
  const double ly = sim.box().ly;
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
}

RunResult ShearRun::result() const {
  RunResult r;
  const Simulation& sim = *sim_;
  // Fixed protocol: every sample is steady; automatic: from the steady index.
  const auto first = static_cast<std::ptrdiff_t>(
      std::min<std::uint64_t>(stopping_.steady_index(), series_.columns[0].size() - 1));
  for (std::size_t k = 1; k < series_.names.size(); ++k) {
    const auto& c = series_.columns[k];
    r.estimates.push_back({series_.names[k], observe::block_average(
                                                 std::vector<double>(c.begin() + first, c.end()))});
  }
  observers_.fill(gamma_dot_, sim.box().ly, r.theta_bin_centres_deg, r.theta_pdf, r.profile_y,
                  r.profile_vx, r.profile_max_deviation);
  r.samples = series_.columns[0].size();
  const auto& strain = series_.columns[0];
  r.strain_steady = adaptive() ? (r.samples ? strain[static_cast<std::size_t>(first)] : 0.0)
                               : params_.strain_equilibrate;
  r.strain_averaged = r.samples ? strain.back() - r.strain_steady : 0.0;
  r.strain_total = sim.strain();
  r.stop_reason = stopping_.reason();
  r.samples = r.samples - static_cast<std::uint64_t>(first);
  r.steps = sim.steps();
  r.preparation_steps = prep_.steps();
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
