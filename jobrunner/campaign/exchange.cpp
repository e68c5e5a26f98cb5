#include "campaign/exchange.hpp"

#include <cstdio>

#include "campaign/vocabulary.hpp"
#include "io/campaign_data.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

int export_results(const ExportOptions& o) {
  db::Store store = open_store(o.db);
  int rows = 0;
  const std::string text = results_csv(store, &rows);
  write_results_csv(o.out, text);
  std::printf("%d done task(s) exported to %s\n", rows, o.out.c_str());
  return 0;
}

int import_results(const ImportOptions& o) {
  // Read and check every file before writing anything (the database is
  // opened, and created, only then).
  const std::vector<std::string> value_columns = result_value_columns();
  std::vector<ImportRow> rows;
  for (const auto& file : o.files)
    for (auto& r : read_results_csv(file, value_columns)) rows.push_back(std::move(r));
  db::Store store = open_store(o.db);
  int inserted = 0, completed = 0, done = 0, running = 0;
  // Parents first: rows are written in file order, which export writes by id
  // (a parent always has the smaller id).
  for (auto& r : rows) {
    if (!r.parent_hash.empty()) r.spec.parent_id = store.task_id_of_hash(r.parent_hash);
    const auto [id, what] = store.import_done(r.spec, r.result, r.finished_at);
    switch (what) {
      case db::ImportOutcome::Inserted:
        ++inserted;
        break;
      case db::ImportOutcome::Completed:
        ++completed;
        break;
      case db::ImportOutcome::AlreadyDone:
        ++done;
        break;
      case db::ImportOutcome::Running:
        ++running;
        std::printf("task %lld (Q = %g, I = %g, seed %llu) is running here: left as it is\n",
                    static_cast<long long>(id), r.spec.q, r.spec.inertial,
                    static_cast<unsigned long long>(r.spec.seed));
        break;
    }
  }
  std::printf(
      "%zu row(s): %d new done task(s), %d waiting task(s) completed, %d already done, "
      "%d running (left alone)\n",
      rows.size(), inserted, completed, done, running);
  return 0;
}

}  // namespace rodflow::jobrunner
