#include "cli/fit_options.hpp"

#include <cstdio>
#include <memory>

#include "campaign/vocabulary.hpp"
#include "cli/checks.hpp"
#include "sim/run_parameters.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

void add_fit_range(CLI::App& cmd, double& i_min, double& i_max) {
  cmd.add_option("--i-min", i_min,
                 "smallest I of the fits (default: the campaign's, rodflow fit-window)")
      ->capture_default_str()
      ->check(fit_inertial());
  cmd.add_option("--i-max", i_max, "largest I of the fits (default: the campaign's)")
      ->capture_default_str()
      ->check(fit_inertial());
}

void add_fit_window(CLI::App& cmd, FitWindow& w) {
  add_fit_range(cmd, w.i_min, w.i_max);
  cmd.add_option("--alpha", w.alpha,
                 "fixed exponent for mu, N1, N2, phi (and, for mu_p > 0, the sliding fraction "
                 "and mobilisation)")
      ->capture_default_str()
      ->check(fit_exponent());
  cmd.add_option("--alpha-z", w.alpha_z, "fixed exponent for Z")
      ->capture_default_str()
      ->check(fit_exponent());
}

FitOverride given_fit_fields(const CLI::App& cmd) {
  const auto given = [&](const char* name) {
    const CLI::Option* o = cmd.get_option_no_throw(name);
    return o != nullptr && o->count() > 0;
  };
  return {given("--i-min"), given("--i-max"), given("--alpha"), given("--alpha-z")};
}

FitWindow command_fit_window(const CLI::App& cmd, const FitWindow& given, const std::string& db) {
  const FitOverride which = given_fit_fields(cmd);
  try {
    const db::Store store = open_store(db);
    return resolve_fit_window(store, given, which);
  } catch (const ParameterError&) {
    throw;
  } catch (const std::exception& e) {
    throw ParameterError("--db " + db + ": cannot read it as an SQLite database (" + e.what() +
                         ")");
  }
}

void add_fit_window_command(Commands& commands) {
  struct Options {
    std::string db;
    FitWindow window;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = commands.app().add_subcommand(
      "fit-window",
      "show the campaign's fit window, or set it (any of --i-min, --i-max, --alpha, --alpha-z): "
      "aggregate, report and refine use it unless their own options say otherwise");
  app->add_option("--db", o->db, "SQLite database file")->required()->check(existing_database());
  add_fit_window(*app, o->window);
  commands.add({app,
                [o, app] {
                  db::Store store = open_store(o->db);
                  const FitOverride which = given_fit_fields(*app);
                  bool stored = false;
                  FitWindow w = campaign_fit_window(store, &stored);
                  if (which.i_min || which.i_max || which.alpha || which.alpha_z) {
                    w = resolve_fit_window(store, o->window, which);
                    store_fit_window(store, w);
                    std::printf("the campaign's fit window is now %s\n",
                                fit_window_text(w).c_str());
                  } else {
                    std::printf("the campaign's fit window: %s%s\n", fit_window_text(w).c_str(),
                                stored ? "" : " (the defaults: none set)");
                  }
                  return 0;
                },
                &o->db,
                {}});
}

}  // namespace rodflow::jobrunner
