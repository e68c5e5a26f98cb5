#include "exec/foreground.hpp"

#include <cstdio>
#include <iostream>

#include "exec/task_runner.hpp"
#include "io/json_writer.hpp"
#include "kernel/dispatch.hpp"
#include "observe/quantities.hpp"
#include "system/thread_placement.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

namespace {

std::string result_json(const RunParams& p, const RunResult& r, double wall, double shear_wall,
                        const observe::DissipationMap* map, int threads, const char* kernel) {
  JsonObject j;
  j.number("q", p.q).number("inertial", p.inertial).integer("seed", static_cast<long long>(p.seed));
  j.integer("particles", static_cast<long long>(p.particles));
  j.string("control", p.volume_fraction > 0 ? "volume" : "stress");
  // Each quantity under its results column's name: the measured I is
  // inertial_measured (the requested one is "inertial", above), as in the
  // results table.
  for (const auto& e : r.estimates) {
    const observe::QuantityInfo* q = observe::find_quantity(e.name);
    const std::string key = q != nullptr && !q->column.empty() ? std::string(q->column) : e.name;
    j.number(key, e.value.mean);
    j.number(key + "_err", e.value.error);
  }
  std::string unconverged = "[";
  bool first = true;
  for (const auto& e : r.estimates) {
    if (!e.value.converged) {
      unconverged += (first ? "" : ", ") + json_escape(e.name);
      first = false;
    }
  }
  j.raw("errors_not_converged", unconverged + "]");
  j.integer("samples", static_cast<long long>(r.samples));
  j.number("strain_averaged", r.strain_averaged);
  j.number("strain_steady", r.strain_steady).number("strain_total", r.strain_total);
  j.string("stop_reason", stop_reason_name(r.stop_reason));
  j.integer("steps", static_cast<long long>(r.steps));
  j.integer("preparation_steps", static_cast<long long>(r.preparation_steps));
  j.integer("neighbor_builds", static_cast<long long>(r.neighbor_builds));
  j.number("dt", r.dt).number("t_c", r.collision_time).number("b", r.damping);
  j.number("gamma_dot", r.gamma_dot).number("lx", r.lx).number("lz", r.lz);
  j.array("velocity_profile_y", r.profile_y).array("velocity_profile_vx", r.profile_vx);
  j.number("velocity_profile_max_deviation", r.profile_max_deviation);
  if (p.q > 1.0) {
    j.array("theta_bins_deg", r.theta_bin_centres_deg).array("theta_pdf", r.theta_pdf);
  }
  if (map != nullptr) {
    j.array("dissipation_ring_lower", map->ring_lower());
    j.array("dissipation_ring_upper", map->ring_upper());
    j.array("dissipation_ring_area", map->ring_areas());
    j.array("dissipation_power_density", map->power_density());
    if (map->tangential()) {
      j.array("dissipation_normal_power_density", map->normal_power_density());
      j.array("dissipation_tangential_power_density", map->tangential_power_density());
    }
    j.array("dissipation_contact_density", map->contact_density());
  }
  j.integer("threads", threads);
  j.string("kernel", kernel);
  j.number("wall_seconds", wall);
  j.number("particle_steps_per_second",
           wall > 0 ? static_cast<double>(r.steps) * static_cast<double>(p.particles) / wall : 0);
  // The shear phase alone (no preparation): the figure to compare with other codes.
  const auto shear_steps = static_cast<double>(r.steps - r.preparation_steps);
  j.number("shear_wall_seconds", shear_wall);
  j.number("shear_particle_steps_per_second",
           shear_wall > 0 ? shear_steps * static_cast<double>(p.particles) / shear_wall : 0);
  j.string("version", build::version).string("git_hash", build::git_hash);
  return j.str();
}

void print_table(const RunParams& p, const RunResult& r, double wall) {
  std::printf("rodflow run: Q = %g, I = %g, seed %llu, N = %zu, %s control\n", p.q, p.inertial,
              static_cast<unsigned long long>(p.seed), p.particles,
              p.volume_fraction > 0 ? "volume" : "stress");
  std::printf("steady state from strain %.3g, averaged over strain %.3g, %llu samples (%s)\n",
              r.strain_steady, r.strain_averaged, static_cast<unsigned long long>(r.samples),
              stop_reason_name(r.stop_reason));
  for (const auto& e : r.estimates) {
    const observe::QuantityInfo* q = observe::find_quantity(e.name);
    if (q != nullptr && !observe::applies_to(*q, p.q, p.friction)) continue;
    std::printf("  %-12s %14.6g +- %-12.3g%s\n", e.name.c_str(), e.value.mean, e.value.error,
                e.value.converged ? "" : " (error not converged: average longer)");
  }
  std::printf("velocity profile max deviation from linear: %.3g (units of gamma_dot L_y)\n",
              r.profile_max_deviation);
  std::printf("%llu steps (%llu preparation) in %.1f s: %.3g particle-steps/s\n",
              static_cast<unsigned long long>(r.steps),
              static_cast<unsigned long long>(r.preparation_steps), wall,
              static_cast<double>(r.steps) * static_cast<double>(p.particles) / wall);
}

}  // namespace

static const char* kernel_name(const Simulation& sim) {
  switch (sim.force_backend()) {
    case ForceBackend::Reference:
      return "reference";
    case ForceBackend::Scalar:
      return "scalar";
    case ForceBackend::Avx512:
      return "avx512";
    case ForceBackend::Auto:
      break;
  }
  return kernel::backend_name(kernel::best_backend());
}

namespace {

// `run` as the runner's backend: progress to stderr, the result to stdout
// (JSON or a table), a failure kept for its exit code.
class ForegroundBackend final : public TaskBackend {
 public:
  ForegroundBackend(const ForegroundOptions& o, const RunParams& p) : o_(o), p_(p) {}
  bool heartbeat(const Progress& g) override {
    if (!o_.quiet) std::fprintf(stderr, "%s\n", g.text.c_str());
    return true;
  }
  bool checkpointed(const std::string&, std::uint64_t) override { return true; }
  bool complete(const TaskRecord& r) override {
    const ShearRun& run = *r.run;
    if (o_.json) {
      const auto* map =
          p_.dissipation_map == DissipationMapMode::On ? &run.dissipation_map() : nullptr;
      std::cout << result_json(p_, r.result, r.wall_seconds, r.shear_wall_seconds, map,
                               run.threads(), kernel_name(run.simulation()))
                << std::endl;
    } else {
      print_table(p_, r.result, r.wall_seconds);
    }
    return true;
  }
  void fail(const std::string& why, FailureKind kind) override {
    error = why;
    failure = kind;
  }
  void release(int, std::uint64_t) override {}

  std::string error;
  FailureKind failure = FailureKind::Other;

 private:
  const ForegroundOptions& o_;
  const RunParams& p_;
};

}  // namespace

int run_foreground(const RunParams& p, const ForegroundOptions& o) {
  for (const auto& w : stability_warnings(p))
    std::fprintf(stderr, "rodflow: warning: %s\n", w.c_str());
  if (o.threads > 1) {
    const ThreadPlacement placed = place_threads(o.threads);
    if (!o.quiet)
      std::fprintf(stderr, "rodflow: %d threads: %s\n", o.threads, placed.detail.c_str());
  }
  ForegroundBackend backend(o, p);
  RunnerSettings s;
  s.output_file = o.output_file;
  s.heartbeat_seconds = 2.0;  // a progress line every 2 s
  s.threads = o.threads;
  s.name = "run";
  if (run_task(p, s, backend) == TaskOutcome::Done) return 0;
  switch (backend.failure) {
    case FailureKind::BadParameters:
      std::fprintf(stderr, "rodflow: invalid parameter: %s\n", backend.error.c_str());
      return 2;
    case FailureKind::BlowUp:
      std::fprintf(stderr, "rodflow: %s\n", backend.error.c_str());
      return 3;
    default:
      std::fprintf(stderr, "rodflow: error: %s\n", backend.error.c_str());
      return 1;
  }
}

}  // namespace rodflow::jobrunner
