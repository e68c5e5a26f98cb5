#include "cli/command.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/checks.hpp"
#include "cli/run_options.hpp"
#include "cli/spelling.hpp"
#include "io/network_fs.hpp"
#include "io/text.hpp"
#include "sim/shear_run.hpp"
#include "version.hpp"

namespace rodflow::jobrunner {

namespace {

// "submit", or "campaign plan" for a command of a family.
std::string command_name(const CLI::App& app) {
  const CLI::App* parent = app.get_parent();
  return parent != nullptr && parent->get_parent() != nullptr
             ? parent->get_name() + " " + app.get_name()
             : app.get_name();
}

}  // namespace

Commands::Commands(CLI::App& app) : app_(app) {
  app_.require_subcommand(0, 1);
  app_.add_flag("--version", show_version_, "print the version and exit");
}

void Commands::add(Command c) {
  if (c.database != nullptr) {
    // Every command that opens a database refuses a network file system.
    c.app->get_option("--db")->check(non_empty());
    c.app->add_flag("--allow-network-fs", allow_network_fs_,
                    "open the database even on a network file system (NFS, Lustre, GPFS, ...), "
                    "where SQLite's locks are unreliable");
  }
  commands_.push_back(std::move(c));
}

int Commands::main(int argc, char** argv) {
  // Expand --config FILE (run, submit) into options before parsing.
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    for (const Command& c : commands_) {
      if (args.empty() || !c.app->check_name(args[0])) continue;
      std::vector<std::string> rest(args.begin() + 1, args.end());
      if (c.expand_args) rest = c.expand_args(rest);
      // One spelling: --strain_equilibrate is read as --strain-equilibrate.
      rest = normalize_spelling(rest, *c.app, c.app->get_name());
      args.resize(1);
      args.insert(args.end(), rest.begin(), rest.end());
      break;
    }
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 2;
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
  try {
    app_.parse(args);
  } catch (const CLI::ParseError& e) {
    // An unknown word where a subcommand belongs: name it and the
    // subcommands (CLI11 says only "argument was not expected").
    const bool any_subcommand = !app_.get_subcommands().empty();
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && !any_subcommand && !args.empty()) {
      std::string names;
      for (const CLI::App* sub : app_.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      std::fprintf(stderr,
                   "rodflow: unknown subcommand '%s'; the subcommands are: %s (rodflow --help)\n",
                   printable(args.back()).c_str(), names.c_str());
      return 2;
    }
    // An unknown option of a command: name it and the nearest of the
    // command's own options.
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && any_subcommand) {
      const CLI::App* sub = app_.get_subcommands().front();
      const std::string msg = unknown_options_message(*sub, sub->remaining());
      if (!msg.empty()) {
        std::fprintf(stderr, "rodflow %s: %s (rodflow %s --help lists them)\n",
                     sub->get_name().c_str(), msg.c_str(), sub->get_name().c_str());
        return 2;
      }
    }
    // A bad value that a config file gave: name the file and the key.
    if (const std::string origin = config_source(e.what());
        !origin.empty() && e.get_exit_code() != 0) {
      std::fprintf(stderr, "rodflow: %s\n  (given by %s)\n", printable(e.what()).c_str(),
                   origin.c_str());
      return 2;
    }
    // Help and version exit 0; a bad option is a bad parameter: exit 2
    // (README), whatever CLI11's own code for it.
    const int rc = app_.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (show_version_) {
    std::printf("rodflow %s (git %s, %s, %s)\n", build::version, build::git_hash, build::build_type,
                build::compiler);
    return 0;
  }
  try {
    for (const Command& c : commands_) {
      if (!*c.app) continue;
      if (c.database != nullptr) check_local_database(*c.database, allow_network_fs_);
      const bool created = c.creates_database && !std::filesystem::exists(*c.database);
      const int rc = c.run();
      if (created && std::filesystem::exists(*c.database))
        std::fprintf(stderr, "rodflow %s: created the database '%s' (it did not exist)\n",
                     command_name(*c.app).c_str(), printable(*c.database).c_str());
      return rc;
    }
  } catch (const ParameterError& e) {
    std::fprintf(stderr, "rodflow: invalid parameter: %s\n", e.what());
    return 2;
  } catch (const NetworkFsError& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 2;
  } catch (const NumericalBlowUp& e) {
    std::fprintf(stderr, "rodflow: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rodflow: error: %s\n", e.what());
    return 1;
  }
  // No subcommand: the help, and an error (a script that forgot the
  // subcommand must not pass).
  std::cerr << app_.help() << std::endl;
  std::fprintf(stderr, "rodflow: a subcommand is required (above)\n");
  return 2;
}

}  // namespace rodflow::jobrunner
