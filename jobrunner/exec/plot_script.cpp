#include "exec/plot_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "version.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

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
  if (o.quiet) args.push_back("--quiet");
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

namespace {

// The plot script's other messages go to stderr, so that stdout says only
// where the page is.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::fflush(stdout);
    saved_ = dup(STDOUT_FILENO);
    if (saved_ >= 0) dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StdoutToStderr() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      dup2(saved_, STDOUT_FILENO);
      close(saved_);
    }
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;

 private:
  int saved_ = -1;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read figure " + p.string());
  return s.str();
}

}  // namespace

std::vector<Figure> plot_figures(const std::string& db, const std::string& folder,
                                 const std::string& workdir) {
  const fs::path dir(folder);
  PlotOptions p;
  p.db = db;
  p.out = dir.string();
  p.workdir = workdir;
  p.quiet = true;  // the folder is temporary: its paths mean nothing to the reader
  int rc;
  {
    StdoutToStderr redirect;
    rc = plot(p);
  }
  if (rc != 0)
    throw std::runtime_error("the plot script failed (exit " + std::to_string(rc) +
                             ", its message above); no page written");
  // Every PNG the script made, in the order it wrote them (its order of
  // presentation), whatever their names.
  std::vector<std::pair<fs::file_time_type, fs::path>> pngs;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".png")
        pngs.emplace_back(e.last_write_time(), e.path());
  std::sort(pngs.begin(), pngs.end());
  std::vector<Figure> out;
  for (const auto& [time, path] : pngs) out.push_back({path.stem().string(), read_file(path)});
  return out;
}

}  // namespace rodflow::jobrunner
