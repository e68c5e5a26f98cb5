#include "cli/run_options.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <iterator>
#include <sstream>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "cli/checks.hpp"
#include "io/json_writer.hpp"
#include "observe/quantities.hpp"
#include "sim/pair_kernel.hpp"
#include "sim/run_parameters.hpp"
#include "system/thread_placement.hpp"
#include "io/task_files.hpp"
#include "exec/task_runner.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

void add_run_options(CLI::App& app, RunOptions& o, bool task_keys) {
  RunParams& p = o.params;
  // A repeated option takes the last value: command-line options given after
  // --config override the file's keys (see expand_config).
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--config", o.config_file,
                 "TOML file with the same keys as these options (unknown keys are rejected)");
  // Every number of the parameter vocabulary (run_parameters.hpp), with its
  // meaning, unit and range as help; checked at the boundary (reals finite,
  // integers digits in range: no wrap-around of "-1"), then by validate().
  for (const auto& info : kParameters) {
    if (info.kind != ParamKind::Real && info.kind != ParamKind::Integer) continue;
    const bool task_key = info.key == "q" || info.key == "inertial" || info.key == "seed";
    if (task_key && !task_keys) continue;  // submit takes lists of these
    const std::string range = range_text(info);
    const std::string help = std::string(info.meaning) + " (" +
                             (range.empty() ? "unit " + std::string(info.unit) : "allowed " + range) +
                             ")";
    CLI::Option* opt = std::visit(
        [&](auto m) -> CLI::Option* {
          if constexpr (std::is_same_v<decltype(m), std::monostate>) {
            return nullptr;
          } else {
            return app.add_option(option_name(info), p.*m, help)->capture_default_str();
          }
        },
        info.member);
    if (info.kind == ParamKind::Real) {
      opt->check(finite_real());
    } else {
      const long long hi =
          info.hi.value >= 9.2e18 ? kMaxSeed : static_cast<long long>(info.hi.value);
      opt->check(integer_in(static_cast<long long>(info.lo.value), hi));
    }
    if (info.key == "inertial") {
      auto* log_inertial =
          app.add_option("--log10-inertial", o.log10_inertial, "log10 of the inertial number");
      log_inertial->check(finite_real());
      opt->excludes(log_inertial);
    }
  }
  app.add_option("--target-quantity", p.target_quantity,
                 "quantity of --target-error: " +
                     observe::joined_names(observe::is_target))
      ->capture_default_str();
  app.add_flag("--dissipation-map", o.dissipation_map,
               "accumulate the dissipation map on the particle surface (Q > 1)");
  app.add_flag("--rod-path", o.force_rod_path,
               "use the general rod path even for Q = 1 (checks the sphere shortcut)");
  app.get_option("--config")->check(non_empty());
}

std::vector<std::string> expand_config(const std::vector<std::string>& args,
                                       const CLI::App& app) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string file;
    if (args[k] == "--config") {
      if (k + 1 >= args.size()) throw ConfigError("--config needs a file name");
      file = args[++k];
    } else if (args[k].rfind("--config=", 0) == 0) {
      file = args[k].substr(9);
    } else {
      out.push_back(args[k]);
      continue;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw ConfigError("cannot read config file '" + printable(file) + "': " + std::strerror(errno));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (const auto nul = text.find('\0'); nul != std::string::npos)
      throw ConfigError("config file '" + printable(file) + "' is not a text file (a NUL byte at offset " +
                        std::to_string(nul) + "); expected TOML keys as in the README");
    std::istringstream text_in(text);
    std::vector<CLI::ConfigItem> items;
    try {
      items = CLI::ConfigTOML().from_config(text_in);
    } catch (const std::exception& e) {
      throw ConfigError("cannot parse config file '" + printable(file) + "': " + printable(e.what()));
    }
    for (const auto& item : items) {
      if (item.name == "++" || item.name == "--") continue;  // section markers
      const std::string key = item.fullname();
      const CLI::Option* opt = app.get_option_no_throw("--" + key);
      if (opt == nullptr || key == "config") {
        std::string allowed;
        for (const CLI::Option* o : app.get_options()) {
          const auto& names = o->get_lnames();
          if (names.empty() || names[0] == "help" || names[0] == "config") continue;
          allowed += (allowed.empty() ? "" : ", ") + names[0];
        }
        throw ConfigError("unknown key '" + printable(key) + "' in config file '" + printable(file) +
                          "'; allowed keys: " + allowed);
      }
      if (opt->get_type_size() == 0) {  // a flag
        const std::string v = item.inputs.empty() ? "true" : item.inputs.front();
        if (v == "true" || v == "1") out.push_back("--" + key);
        continue;
      }
      out.push_back("--" + key);
      for (const auto& v : item.inputs) out.push_back(v);
    }
  }
  return out;
}

RunParams finalize(const RunOptions& o, bool check) {
  RunParams p = o.params;
  if (o.log10_inertial) p.inertial_number = std::pow(10.0, *o.log10_inertial);
  if (o.force_rod_path) p.path = PathChoice::Rod;
  if (o.dissipation_map) p.dissipation_map = DissipationMapMode::On;
  if (check) validate(p);
  return p;
}

namespace {

std::string result_json(const RunParams& p, const RunResult& r, double wall, double shear_wall,
                        const observe::DissipationMap* map, int threads, const char* kernel) {
  JsonObject j;
  j.number("q", p.aspect_ratio).number("inertial", p.inertial_number).integer(
      "seed", static_cast<long long>(p.seed));
  j.integer("particles", static_cast<long long>(p.particles));
  j.string("control", p.volume_fraction > 0 ? "volume" : "stress");
  for (const auto& e : r.estimates) {
    j.number(e.name, e.value.mean);
    j.number(e.name + "_err", e.value.error);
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
  if (p.aspect_ratio > 1.0) {
    j.array("theta_bins_deg", r.theta_bin_centres_deg).array("theta_pdf", r.theta_pdf);
  }
  if (map != nullptr) {
    j.array("dissipation_ring_lower", map->ring_lower());
    j.array("dissipation_ring_upper", map->ring_upper());
    j.array("dissipation_power_density", map->power_density());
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
  std::printf("rodflow run: Q = %g, I = %g, seed %llu, N = %zu, %s control\n", p.aspect_ratio,
              p.inertial_number, static_cast<unsigned long long>(p.seed), p.particles,
              p.volume_fraction > 0 ? "volume" : "stress");
  std::printf("steady state from strain %.3g, averaged over strain %.3g, %llu samples (%s)\n",
              r.strain_steady, r.strain_averaged, static_cast<unsigned long long>(r.samples),
              stop_reason_name(r.stop_reason));
  for (const auto& e : r.estimates) {
    const observe::QuantityInfo* q = observe::find_quantity(e.name);
    if (q != nullptr && !observe::applies_to(*q, p.aspect_ratio)) continue;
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

std::vector<std::string> stability_warnings(const RunParams& p) {
  std::vector<std::string> w;
  if (p.dt_fraction > 0.05)
    w.push_back("dt-fraction " + std::to_string(p.dt_fraction) +
                " is beyond t_c/20: collisions are poorly resolved (restitution off by more "
                "than ~-2 ln(e) dt/t_c) and large pressures may blow up; the paper uses 0.01");
  if (p.pressure > 0.05)
    w.push_back("pressure " + std::to_string(p.pressure) +
                " is far from the rigid limit (overlaps of order p_y d/k): results depend on "
                "the stiffness; the paper uses 1e-3");
  if (p.restitution > 0.95)
    w.push_back("restitution " + std::to_string(p.restitution) +
                " dissipates (almost) nothing: frictionless grains then heat up under shear "
                "without reaching a steady state");
  if (p.inertial_number > 0.3)
    w.push_back("inertial number " + std::to_string(p.inertial_number) +
                " is in the collisional regime, beyond the dense-flow range");
  return w;
}

static const char* kernel_name(const Simulation& sim) {
  switch (sim.force_backend()) {
    case ForceBackend::Reference: return "reference";
    case ForceBackend::Scalar: return "scalar";
    case ForceBackend::Avx512: return "avx512";
    case ForceBackend::Auto: break;
  }
  return kernel::backend_name(kernel::best_backend());
}

namespace {

// `run` as the runner's backend: progress to stderr, the result to stdout
// (JSON or a table), a failure kept for its exit code.
class ForegroundBackend final : public TaskBackend {
 public:
  ForegroundBackend(const RunOptions& o, const RunParams& p) : o_(o), p_(p) {}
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
  const RunOptions& o_;
  const RunParams& p_;
};

}  // namespace

int run_simulation(const RunOptions& o) {
  const RunParams p = finalize(o);
  for (const auto& w : stability_warnings(p)) std::fprintf(stderr, "rodflow: warning: %s\n", w.c_str());
  if (o.threads > 1) {
    const ThreadPlacement placed = place_threads(o.threads);
    if (!o.quiet) std::fprintf(stderr, "rodflow: %d threads: %s\n", o.threads, placed.detail.c_str());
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
