#include "cli/refine_command.hpp"

#include <memory>

#include "campaign/refine.hpp"
#include "cli/checks.hpp"
#include "cli/fit_options.hpp"
#include "observe/quantities.hpp"

namespace rodflow::jobrunner {

void add_refine_command(Commands& commands) {
  auto o = std::make_shared<RefineOptions>();
  CLI::App* app = commands.app().add_subcommand(
      "refine",
      "add seeds where they most reduce the error of a quasi-static value per CPU second");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  app->add_option("--target-error-quasistatic", o->target_error_quasistatic,
                  "error wanted on the quasi-static value (I -> 0) of every Q (and mu_p)")
      ->required()
      ->check(real_in(0, 1e6, true));
  app->add_option("--quantity", o->quantity,
                  "quantity whose quasi-static error is the target: " +
                      observe::joined_names(observe::is_fitted))
      ->capture_default_str();
  app->add_option("--cpu-budget-hours", o->cpu_budget_hours,
                  "CPU-hours of the whole campaign, spent and planned (0: no limit)")
      ->capture_default_str()
      ->check(real_in(0, 1e9));
  add_fit_range(*app, o->window.i_min, o->window.i_max);
  app->add_option("--alpha", o->window.alpha,
                  "fixed exponent of mu, N1, N2, phi (Z: the campaign's alpha-z)")
      ->capture_default_str()
      ->check(fit_exponent());
  app->add_option("--max-seeds", o->max_seeds_per_point, "seeds per point at most")
      ->capture_default_str()
      ->check(integer_in(1, 1000));
  app->add_option("--strain-steady-min", o->strain_steady_min,
                  "the new seeds' averages never begin before this shear strain (fresh "
                  "packings of rods: 5); default: that of the point's chain's first task");
  app->add_flag("--dry-run", o->dry_run, "print the plan, submit nothing");
  commands.add({app,
                [o, app] {
                  o->window = command_fit_window(*app, o->window, o->db);
                  return refine(*o);
                },
                &o->db,
                {}});
}

}  // namespace rodflow::jobrunner
