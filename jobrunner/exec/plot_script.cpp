#include "exec/plot_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "version.hpp"

namespace rodflow::jobrunner {

int plot(const PlotOptions& o) {
  // The script from the source tree this binary was built from, or from
  // $RODFLOW_SCRIPTS. Debian's python3 (with python3-matplotlib) first.
  const char* env = std::getenv("RODFLOW_SCRIPTS");
  const std::string script =
      std::string(env ? env : std::string(build::source_dir) + "/scripts") + "/plot_campaign.py";
  if (!std::filesystem::exists(script)) {
    throw std::runtime_error("plot script " + script +
                             " not found (set RODFLOW_SCRIPTS to the scripts/ folder)");
  }
  const std::string python =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {python, script, "--db", o.db, "--out", o.out};
  if (!o.workdir.empty()) {
    args.push_back("--workdir");
    args.push_back(o.workdir);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start the plot script");
  if (pid == 0) {
    execvp(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw std::runtime_error("cannot run " + python + " (apt-get install python3-matplotlib)");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace rodflow::jobrunner
