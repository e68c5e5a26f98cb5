#include "exec/report_writer.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "campaign/report_data.hpp"
#include "exec/plot_script.hpp"
#include "io/html.hpp"
#include "sim/shear_run.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

// A folder under $TMPDIR (or /tmp), removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "rodflow-report-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot create a temporary folder " + pattern + ": " +
                               std::strerror(errno));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void check_options(const ReportOptions& o) {
  check_fit_window(o.fit);
  if (o.db.empty() || !fs::is_regular_file(o.db))
    throw ParameterError("--db '" + o.db + "': no such file");
  if (o.out.empty()) throw ParameterError("--out: empty; give the HTML file to write");
  const fs::path out(o.out);
  if (fs::is_directory(out))
    throw ParameterError("--out '" + o.out + "' is a folder; give the HTML file to write");
  const fs::path folder = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(folder))
    throw ParameterError("--out '" + o.out + "': folder '" + folder.string() + "' does not exist");
  if (access(folder.c_str(), W_OK) != 0)
    throw ParameterError("--out '" + o.out + "': folder '" + folder.string() + "' is not writable");
  if (!o.workdir.empty() && !fs::is_directory(o.workdir))
    throw ParameterError("--workdir '" + o.workdir + "': no such folder");
}

}  // namespace

int write_report(const ReportOptions& o) {
  check_options(o);
  TempDir tmp;
  const std::string copy = (tmp.path() / "campaign.db").string();
  const double taken = db::unix_now();
  snapshot_database(o.db, copy);

  ReportData c = report_data(copy, o.fit, taken);
  if (!c.results.quantity_rows.empty())
    c.figures = plot_figures(copy, (tmp.path() / "figures").string(), o.workdir);

  write_page_atomically(o.out, report_page(o, c));
  std::printf("wrote %s: %zu done task(s), %zu curve fit(s), %zu figure(s)\n", o.out.c_str(),
              c.results.quantity_rows.size(),
              static_cast<std::size_t>(std::count_if(c.fits.begin(), c.fits.end(),
                                                     [](const auto& f) { return f.fixed; })),
              c.figures.size());
  return 0;
}

}  // namespace rodflow::jobrunner
