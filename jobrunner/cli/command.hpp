// The command line as a list of commands. Each cli/*_command(s).cpp file
// declares, checks and documents the options of its own command (or family)
// and says what runs when it is chosen; main.cpp only registers them, in the
// order `rodflow --help` lists them. Commands::main parses and runs one.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace rodflow::jobrunner {

struct Command {
  CLI::App* app = nullptr;  // the subcommand
  // What runs when it is chosen: the process exit code. Exceptions are
  // mapped to exit codes by Commands::main (ParameterError 2, a refused
  // network file system 2, a numerical blow-up 3, any other 1).
  std::function<int()> run;
  // The database the command opens (its --db): its name must not be empty,
  // and a network file system is refused before run() unless
  // --allow-network-fs (added after the command's own options).
  const std::string* database = nullptr;
  // Rewrites the words after the command's name before parsing (run and
  // submit: --config FILE -> the file's keys as options). May throw
  // ConfigError (cli/run_options.hpp): exit 2.
  std::function<std::vector<std::string>(const std::vector<std::string>&)> expand_args;
  // Whether the command may create that database (submit, import-results:
  // one line on stderr says so); every other command refuses a missing one
  // by name (cli/checks.hpp existing_database()).
  bool creates_database = false;
};

class Commands {
 public:
  // --version on app; at most one subcommand.
  explicit Commands(CLI::App& app);
  CLI::App& app() noexcept { return app_; }
  void add(Command c);
  // Parses argv and runs the chosen command; the process exit code. No
  // command: the help and exit 2 (a script that forgot it must not pass).
  int main(int argc, char** argv);

 private:
  CLI::App& app_;
  std::vector<Command> commands_;
  bool show_version_ = false;
  bool allow_network_fs_ = false;
};

}  // namespace rodflow::jobrunner
