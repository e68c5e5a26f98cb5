#include "exec/slurm.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "campaign/vocabulary.hpp"
#include "exec/process.hpp"
#include "exec/task_runner.hpp"
#include "io/campaign_files.hpp"
#include "io/params_codec.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void bad(const std::string& msg) { throw ParameterError(msg); }

std::string quote(const std::string& s) { return command_line({s}); }

std::string self_executable() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the rodflow executable: " + ec.message());
  return p.string();
}

// The cluster's MaxArraySize (largest index + 1), 1001 (Slurm's default)
// when scontrol does not say.
int cluster_max_array_size() {
  const ProcessResult r = run_process({"scontrol", "show", "config"});
  if (r.started && r.status == 0) {
    std::istringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
      const auto k = line.find("MaxArraySize");
      const auto eq = line.find('=');
      if (k == std::string::npos || eq == std::string::npos) continue;
      const int v = std::atoi(line.c_str() + eq + 1);
      if (v > 0) return v;
    }
  }
  return 1001;
}

// An element's tasks, each with the directory it warm-starts from.
struct PlannedTask {
  db::Task task;
  std::string dir, parent_dir;
};
using PlannedElement = std::vector<PlannedTask>;

// A value as one argument of an #SBATCH directive: sbatch splits a
// directive at white space and ends it at '#', and reads quotes and
// backslashes, so each of those is escaped with a backslash.
std::string directive_value(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == ' ' || c == '\t' || c == '#' || c == '"' || c == '\'' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string array_script(const SlurmSubmitOptions& o, const std::string& campaign, int number,
                         int elements, const std::string& exe,
                         const std::optional<std::string>& after) {
  const std::string list = (fs::path(campaign) / "arrays" / (std::to_string(number) + ".tasks"));
  const std::string log =
      (fs::path(campaign) / "logs" / (std::to_string(number) + "-%a.log")).string();
  std::string s = "#!/bin/bash\n";
  s += "#SBATCH --job-name=rodflow-" + std::to_string(number) + "\n";
  s += "#SBATCH --array=0-" + std::to_string(elements - 1) +
       (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") + "\n";
  s += "#SBATCH --requeue\n";
  s += "#SBATCH --open-mode=append\n";
  s += "#SBATCH --signal=B:USR1@" + std::to_string(o.grace_seconds) + "\n";
  s += "#SBATCH --output=" + directive_value(log) + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + directive_value(o.partition) + "\n";
  if (!o.time.empty()) s += "#SBATCH --time=" + directive_value(o.time) + "\n";
  // One array after the other, so that --max-parallel holds for the campaign.
  if (after) s += "#SBATCH --dependency=afterany:" + *after + "\n";
  for (const auto& a : o.sbatch_args) s += "#SBATCH " + a + "\n";
  char numbers[160];
  std::snprintf(numbers, sizeof numbers,
                " --threads %d --checkpoint-minutes %.17g --heartbeat-seconds %.17g",
                o.cpus_per_task, o.checkpoint_minutes, o.heartbeat_seconds);
  s += "# rodflow campaign " + campaign + ", array " + std::to_string(number) +
       ":\n# element i runs the task dirs on line i + 1 of the list (a warm-start chain runs\n"
       "# in order). The signal before the time limit goes to rodflow itself (exec): it\n"
       "# checkpoints and requeues the element, which then resumes.\n";
  s += "set -u\n";
  s += "LIST=" + quote(list) + "\n";
  s += "line=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$LIST\")\n";
  s += "IFS=$'\\t' read -r -a dirs <<< \"$line\"\n";
  s += "args=()\n";
  s += "for d in \"${dirs[@]}\"; do args+=(--task-dir \"$d\"); done\n";
  s += "echo \"rodflow element ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} (job $SLURM_JOB_ID, "
       "restart ${SLURM_RESTART_COUNT:-0}) on $(hostname) at $(date -u +%FT%TZ)\"\n";
  s += "exec " + quote(exe) + " run-task" + numbers + " \"${args[@]}\"\n";
  return s;
}

int next_array_number(const std::string& campaign) {
  int n = 0;
  const fs::path arrays = fs::path(campaign) / "arrays";
  if (!fs::exists(arrays)) return 0;
  for (const auto& e : fs::directory_iterator(arrays)) {
    if (e.path().extension() != ".tasks") continue;
    n = std::max(n, std::atoi(e.path().filename().c_str()) + 1);
  }
  return n;
}

// --- the state of each task from its files and squeue ----------------------

enum class Kind { Done, Corrupt, Failed, Running, Pending, Missing, Unknown };
const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Done:
      return "done";
    case Kind::Corrupt:
      return "corrupt";
    case Kind::Failed:
      return "failed";
    case Kind::Running:
      return "running";
    case Kind::Pending:
      return "pending";
    case Kind::Missing:
      return "missing";
    case Kind::Unknown:
      return "unknown";
  }
  return "?";
}

struct Report {
  std::int64_t task_id = 0;  // 0: task files unreadable
  std::string dir, element, log;
  Kind kind = Kind::Unknown;
  std::string detail;
  bool deterministic = true;
  std::optional<TaskFile> task;
  std::optional<ResultFile> result;
};

struct Squeue {
  bool available = false;
  std::string why;                                                      // when not available
  std::map<std::string, std::pair<std::string, std::string>> elements;  // JOB_IDX -> state, reason
};

Squeue query_squeue(const std::vector<Element>& elements) {
  Squeue q;
  std::set<std::string> jobs;
  for (const auto& e : elements)
    if (!e.job.empty()) jobs.insert(e.job);
  if (jobs.empty()) {
    q.available = true;
    return q;
  }
  // All jobs of the user (-j fails as a whole once one id is purged).
  const ProcessResult r = run_process({"squeue", "-h", "-r", "-o", "%i|%T|%r"});
  if (!r.started || r.status != 0) {
    q.why = r.started ? "squeue exited " + std::to_string(r.status) + ": " + r.err : r.error;
    while (!q.why.empty() && q.why.back() == '\n') q.why.pop_back();
    return q;
  }
  q.available = true;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) {
    const auto a = line.find('|'), b = line.rfind('|');
    if (a == std::string::npos || a == b) continue;
    const std::string id = line.substr(0, a);
    const auto us = id.find('_');
    if (us == std::string::npos || !jobs.count(id.substr(0, us))) continue;
    q.elements[id] = {line.substr(a + 1, b - a - 1), line.substr(b + 1)};
  }
  return q;
}

std::vector<Report> survey(const Squeue& q, const std::vector<Element>& elements) {
  std::vector<Report> out;
  for (const auto& el : elements) {
    const std::string id = el.job.empty() ? "" : el.job + "_" + std::to_string(el.index);
    const auto queued = q.elements.find(id);
    const bool in_queue = queued != q.elements.end();
    bool before_unfinished = false;  // an earlier task of this element is not done
    for (const auto& dir : el.dirs) {
      Report r;
      r.dir = dir;
      r.element = id.empty() ? "(not submitted)" : id;
      r.log = el.log;
      try {
        r.task = read_task_files(dir);
        r.task_id = r.task->task_id;
      } catch (const std::exception& e) {
        r.kind = Kind::Corrupt;
        r.detail = e.what();
        out.push_back(std::move(r));
        before_unfinished = true;
        continue;
      }
      if (fs::exists(result_path(dir))) {
        try {
          ResultFile f = read_result_file(dir);
          if (f.hash != r.task->hash || f.task_id != r.task->task_id) {
            r.kind = Kind::Corrupt;
            r.detail = result_path(dir) + " is for task " + std::to_string(f.task_id) +
                       " with hash " + f.hash + ", not task " + std::to_string(r.task_id) +
                       " with hash " + r.task->hash;
          } else {
            r.kind = Kind::Done;
            r.detail = "result.json" +
                       (f.restarts > 0 ? ", after " + std::to_string(f.restarts) + " restart(s)"
                                       : std::string());
            r.result = std::move(f);
          }
        } catch (const std::exception& e) {
          r.kind = Kind::Corrupt;
          r.detail = e.what();
        }
        if (r.kind != Kind::Done) before_unfinished = true;
        out.push_back(std::move(r));
        continue;
      }
      std::optional<TaskStatus> st;
      try {
        st = read_task_state(dir);
      } catch (const std::exception& e) {
        st = TaskStatus{};
        st->state = "unreadable";
        st->detail = e.what();
      }
      if (st && st->state == "failed") {
        r.kind = Kind::Failed;
        r.detail = st->detail;
        r.deterministic = st->deterministic;
      } else if (!q.available) {
        r.kind = Kind::Unknown;
        r.detail = (st ? st->state + ": " + st->detail : std::string("not started")) +
                   " (squeue unavailable: " + q.why + ")";
      } else if (in_queue) {
        const auto& [state, reason] = queued->second;
        if (before_unfinished) {
          r.kind = Kind::Pending;
          r.detail = "after the tasks before it in element " + id;
        } else if (state == "PENDING") {
          r.kind = Kind::Pending;
          r.detail = "squeue PENDING (" + reason + ")" +
                     (st ? ", " + st->state + ": " + st->detail : std::string());
        } else {
          r.kind = Kind::Running;
          r.detail = "squeue " + state + (st ? ", " + st->detail : std::string(", starting"));
        }
      } else if (el.job.empty()) {
        r.kind = Kind::Missing;
        r.detail = "its array was never submitted (no " + std::to_string(el.array) + ".job)";
      } else {
        r.kind = Kind::Missing;
        r.detail = "element " + id + " is no longer queued and left no result" +
                   (st ? " (last state " + st->state + ": " + st->detail + ")"
                       : std::string(" (it never started the task)")) +
                   "; see " + el.log;
      }
      before_unfinished = true;
      out.push_back(std::move(r));
    }
  }
  return out;
}

void print_report(const Report& r) {
  if (r.task) {
    std::printf("task %lld (Q = %g, I = %g, seed %llu) element %s: %s: %s\n",
                static_cast<long long>(r.task_id), r.task->params.q, r.task->params.inertial,
                static_cast<unsigned long long>(r.task->params.seed), r.element.c_str(),
                kind_name(r.kind), r.detail.c_str());
  } else {
    std::printf("%s element %s: %s: %s\n", r.dir.c_str(), r.element.c_str(), kind_name(r.kind),
                r.detail.c_str());
  }
}

void require_dir(const std::string& dir) {
  if (!fs::is_directory(fs::path(dir) / "arrays"))
    bad("--dir " + dir +
        " is not a campaign directory (no arrays/ in it): give the --dir of "
        "`rodflow slurm submit`");
}

void check_submit_options(const SlurmSubmitOptions& o) {
  if (o.dir.empty()) bad("--dir: give the campaign directory (on a file system the nodes see)");
  if (o.max_parallel < 0)
    bad("--max-parallel = " + std::to_string(o.max_parallel) + ": must be >= 0 (0: no limit)");
  if (o.cpus_per_task < 1 || o.cpus_per_task > kMaxThreads)
    bad("--cpus-per-task = " + std::to_string(o.cpus_per_task) + ": must be 1 to " +
        std::to_string(kMaxThreads));
  if (o.grace_seconds < 1 || o.grace_seconds > kMaxGraceSeconds)
    bad("--grace-seconds = " + std::to_string(o.grace_seconds) + ": must be 1 to " +
        std::to_string(kMaxGraceSeconds) + " s");
  if (o.max_array_size < 0)
    bad("--max-array-size = " + std::to_string(o.max_array_size) + ": must be >= 1 (0: ask Slurm)");
  if (!(o.checkpoint_minutes > 0))
    bad("--checkpoint-minutes = " + std::to_string(o.checkpoint_minutes) + ": must be > 0");
  if (!(o.heartbeat_seconds > 0))
    bad("--heartbeat-seconds = " + std::to_string(o.heartbeat_seconds) + ": must be > 0");
  for (const auto& a : o.sbatch_args)
    if (a.find('\n') != std::string::npos) bad("--sbatch-arg '" + a + "': no newlines allowed");
}

// The queued tasks as array elements, and how many were skipped (their
// parent is neither in this submission nor done with a task directory).
struct ElementPlan {
  std::vector<PlannedElement> elements;
  int skipped = 0;
};

// Elements: a task whose parent is in this submission joins the parent's
// element (after it: ids grow down a chain).
ElementPlan plan_elements(const db::Store& store, const std::vector<db::Task>& tasks,
                          const std::string& campaign) {
  ElementPlan plan;
  std::vector<PlannedElement>& elements = plan.elements;
  std::map<std::int64_t, std::size_t> element_of;
  for (const auto& t : tasks) {
    PlannedTask pt{t, campaign_task_dir(campaign, t.id), ""};
    if (t.parent_id) {
      const auto it = element_of.find(*t.parent_id);
      if (it != element_of.end()) {
        pt.parent_dir = campaign_task_dir(campaign, *t.parent_id);
        elements[it->second].push_back(pt);
        element_of[t.id] = it->second;
        continue;
      }
      const auto parent = store.task(*t.parent_id);
      if (!parent || parent->state != db::TaskState::Done || parent->task_dir.empty()) {
        std::printf("skipped task %lld: it warm-starts from task %lld, which is %s%s\n",
                    static_cast<long long>(t.id), static_cast<long long>(*t.parent_id),
                    parent ? std::string(db::state_name(parent->state)).c_str() : "gone",
                    parent && parent->state == db::TaskState::Done
                        ? " under a worker (its final state is in that worker's --workdir: run "
                          "this task with `rodflow worker` there)"
                        : "");
        ++plan.skipped;
        continue;
      }
      pt.parent_dir = parent->task_dir;
    }
    element_of[t.id] = elements.size();
    elements.push_back({pt});
  }
  return plan;
}

// How the elements fall into arrays of at most max_size, numbered from
// first_number.
struct ArrayLayout {
  int max_size = 0;
  int first_number = 0;
  std::size_t arrays = 0;
};

// What --dry-run prints: each array's script and task list.
void print_dry_run(const SlurmSubmitOptions& o, const std::string& campaign, const std::string& exe,
                   const std::vector<PlannedElement>& elements, const ArrayLayout& layout) {
  const auto max_size = static_cast<std::size_t>(layout.max_size);
  for (std::size_t a = 0; a < layout.arrays; ++a) {
    const std::size_t begin = a * max_size, end = std::min(elements.size(), begin + max_size);
    const int number = layout.first_number + static_cast<int>(a);
    std::printf("# --- %s/arrays/%d.sh (%zu element(s)) ---\n", campaign.c_str(), number,
                end - begin);
    std::printf("%s", array_script(o, campaign, number, static_cast<int>(end - begin), exe,
                                   a ? std::optional<std::string>("<job id of array " +
                                                                  std::to_string(number - 1) + ">")
                                     : std::nullopt)
                          .c_str());
    std::printf("# --- %s/arrays/%d.tasks ---\n", campaign.c_str(), number);
    for (std::size_t k = begin; k < end; ++k) {
      std::printf("# element %zu:", k - begin);
      for (const auto& t : elements[k])
        std::printf(" task %lld", static_cast<long long>(t.task.id));
      std::printf("\n");
    }
  }
}

// A handed-over task and its element's index in its array.
struct Held {
  db::Claim claim;
  std::int64_t index;
};
// Per array: the tasks handed over and the lines of its task list.
struct HandedOver {
  std::vector<std::vector<Held>> held;
  std::vector<std::vector<std::string>> lines;
  int handed = 0;
};

// Writes the task files of held task `pt` (its parameters checked against
// the database's hash; on a mismatch the task is released and the
// submission stops).
void write_element_task(db::Store& store, const PlannedTask& pt, const db::Claim& c) {
  TaskFile f;
  f.task_id = pt.task.id;
  f.params = params_from_json(pt.task.params_json);
  f.hash = params_hash(f.params);
  if (f.hash != pt.task.hash) {
    store.release(pt.task.id, c.token, c.attempt_id);
    throw std::runtime_error("task " + std::to_string(pt.task.id) + ": its parameters hash to " +
                             f.hash + ", the database says " + pt.task.hash);
  }
  f.parent_id = pt.task.parent_id;
  f.parent_dir = pt.parent_dir;
  write_task_files(pt.dir, f);
  fs::remove(pt.dir + "/state.json");  // from an earlier element of this task
  fs::remove(pt.dir + "/result.json");
}

// Hand the tasks over (no worker takes them from here on), then write
// their files; an element stops at a task some worker took meanwhile.
HandedOver hand_over_elements(db::Store& store, const std::vector<PlannedElement>& elements,
                              const ArrayLayout& layout) {
  HandedOver h;
  h.held.resize(layout.arrays);
  h.lines.resize(layout.arrays);
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const std::size_t a = k / layout.max_size;
    std::string line;
    for (const auto& pt : elements[k]) {
      auto c = store.hand_over(pt.task.id, "slurm:submitting", pt.dir);
      if (!c) break;
      write_element_task(store, pt, *c);
      line += (line.empty() ? "" : "\t") + pt.dir;
      h.held[a].push_back({std::move(*c), static_cast<std::int64_t>(h.lines[a].size())});
      ++h.handed;
    }
    if (!line.empty()) h.lines[a].push_back(line);
  }
  return h;
}

// Writes array `a`'s task list and script and submits it with sbatch
// (after array `previous`, if any); its job id. On failure every task of
// arrays a and later is released and the submission stops.
std::string submit_array(const SlurmSubmitOptions& o, db::Store& store, const std::string& campaign,
                         const std::string& exe, const HandedOver& h, std::size_t a, int number,
                         const std::optional<std::string>& previous) {
  const fs::path base = fs::path(campaign) / "arrays" / std::to_string(number);
  std::string list;
  for (const auto& l : h.lines[a]) list += l + "\n";
  write_file_atomic(base.string() + ".tasks", list);
  const std::string script = base.string() + ".sh";
  write_file_atomic(script, array_script(o, campaign, number, static_cast<int>(h.lines[a].size()),
                                         exe, previous));
  const std::vector<std::string> argv = {"sbatch", "--parsable", script};
  const ProcessResult r = run_process(argv);
  std::string job = r.out.substr(0, r.out.find_first_of(";\n"));
  if (!r.started || r.status != 0 || job.empty() ||
      job.find_first_not_of("0123456789") != std::string::npos) {
    // Give back every task not yet submitted.
    int back = 0;
    for (std::size_t b = a; b < h.held.size(); ++b)
      for (const auto& held : h.held[b])
        if (store.release(held.claim.task.id, held.claim.token, held.claim.attempt_id)) ++back;
    fs::remove(base.string() + ".tasks");
    throw std::runtime_error(command_line(argv) + " failed (" +
                             (r.started ? "exit " + std::to_string(r.status) : r.error) + "): " +
                             r.err + r.out + "; " + std::to_string(back) + " task(s) queued again");
  }
  write_file_atomic(base.string() + ".job", job + "\n");
  // Line k of the list is element k; a chain shares its line.
  for (const auto& held : h.held[a])
    store.record_element(held.claim.task.id, held.claim.token, job, held.index);
  std::printf(
      "array job %s: %s, %zu element(s)%s, logs in %s/logs/%d-INDEX.log\n", job.c_str(),
      script.c_str(), h.lines[a].size(),
      o.max_parallel > 0 ? (" at most " + std::to_string(o.max_parallel) + " at once").c_str() : "",
      campaign.c_str(), number);
  return job;
}

// Submits the arrays that hold a task, one after the other.
void submit_arrays(const SlurmSubmitOptions& o, db::Store& store, const std::string& campaign,
                   const std::string& exe, const HandedOver& h, const ArrayLayout& layout) {
  fs::create_directories(fs::path(campaign) / "arrays");
  fs::create_directories(fs::path(campaign) / "logs");
  std::optional<std::string> previous;
  for (std::size_t a = 0; a < layout.arrays; ++a) {
    if (h.lines[a].empty()) continue;
    const int number = layout.first_number + static_cast<int>(a);
    previous = submit_array(o, store, campaign, exe, h, a, number, previous);
  }
}

}  // namespace

int slurm_submit(const SlurmSubmitOptions& o) {
  check_submit_options(o);
  const std::string campaign = fs::absolute(o.dir).lexically_normal().string();
  const std::string exe = self_executable();

  db::Store store = open_store(o.db);
  db::Filter queued;
  queued.state = db::TaskState::Queued;
  const auto tasks = store.tasks(queued);
  const ElementPlan plan = plan_elements(store, tasks, campaign);
  const std::vector<PlannedElement>& elements = plan.elements;
  const int skipped = plan.skipped;
  if (elements.empty()) {
    std::printf("no queued task to submit%s\n",
                skipped ? (" (" + std::to_string(skipped) + " skipped)").c_str() : "");
    return 0;
  }
  ArrayLayout layout;
  layout.max_size = o.max_array_size > 0 ? o.max_array_size : cluster_max_array_size();
  layout.first_number = next_array_number(campaign);
  layout.arrays = (elements.size() + layout.max_size - 1) / layout.max_size;

  if (o.dry_run) {
    print_dry_run(o, campaign, exe, elements, layout);
    std::printf(
        "dry run: %zu task(s) in %zu element(s), %zu array(s); nothing written or "
        "submitted\n",
        tasks.size() - skipped, elements.size(), layout.arrays);
    return 0;
  }

  const HandedOver h = hand_over_elements(store, elements, layout);
  submit_arrays(o, store, campaign, exe, h, layout);
  std::printf(
      "%d task(s) submitted to Slurm%s; follow with `rodflow slurm status --dir %s`, "
      "load with `rodflow ingest --db %s --dir %s`\n",
      h.handed, skipped ? (", " + std::to_string(skipped) + " skipped").c_str() : "",
      quote(campaign).c_str(), quote(o.db).c_str(), quote(campaign).c_str());
  return 0;
}

int slurm_status(const SlurmStatusOptions& o) {
  require_dir(o.dir);
  const auto elements = read_elements(o.dir);
  const Squeue q = query_squeue(elements);
  const auto reports = survey(q, elements);
  std::map<Kind, int> counts;
  for (const auto& r : reports) {
    print_report(r);
    ++counts[r.kind];
  }
  std::printf("tasks:");
  for (Kind k : {Kind::Done, Kind::Running, Kind::Pending, Kind::Failed, Kind::Missing,
                 Kind::Corrupt, Kind::Unknown})
    std::printf("  %s %d", kind_name(k), counts[k]);
  std::printf("\n");
  if (!q.available) std::printf("squeue unavailable: %s\n", q.why.c_str());
  return 0;
}

int ingest(const IngestOptions& o) {
  require_dir(o.dir);
  if (o.max_attempts < 1)
    bad("--max-attempts = " + std::to_string(o.max_attempts) + ": must be >= 1");
  const auto elements = read_elements(o.dir);
  const Squeue q = query_squeue(elements);
  const auto reports = survey(q, elements);
  db::Store store = open_store(o.db);
  int loaded = 0, present = 0, failed = 0, corrupt = 0, running = 0, missing = 0, foreign = 0;
  for (const auto& r : reports) {
    if (r.kind == Kind::Corrupt) {
      print_report(r);
      ++corrupt;
      continue;
    }
    const auto t = store.task(r.task_id);
    if (!t || t->hash != r.task->hash) {
      std::printf("task %lld in %s: not this database's task %lld (%s); left alone\n",
                  static_cast<long long>(r.task_id), r.dir.c_str(),
                  static_cast<long long>(r.task_id),
                  t ? ("its hash is " + t->hash + ", the directory's " + r.task->hash).c_str()
                    : "no such task");
      ++foreign;
      continue;
    }
    // Only a task still held by Slurm is changed: anything else was recorded
    // by an earlier ingest (or the task was taken back), so twice = once.
    const bool held = t->state == db::TaskState::Running && !t->slurm_job.empty();
    const auto attempt = held ? store.open_attempt(t->id) : std::nullopt;
    const std::string element = "slurm element " + r.element;
    switch (r.kind) {
      case Kind::Done:
        if (t->state == db::TaskState::Done) {
          ++present;
        } else if (held && attempt) {
          if (!store.complete(t->id, t->lease_token, *attempt, r.result->row))
            throw std::runtime_error("task " + std::to_string(t->id) + " changed during ingest");
          print_report(r);
          ++loaded;
        } else {
          std::printf(
              "task %lld: result.json present but the task is %s in the database (not "
              "held by Slurm); not loaded\n",
              static_cast<long long>(t->id), std::string(db::state_name(t->state)).c_str());
          ++foreign;
        }
        break;
      case Kind::Failed:
        if (held && attempt) {
          store.fail(t->id, t->lease_token, *attempt, element + ": " + r.detail, r.deterministic,
                     o.max_attempts);
        }
        print_report(r);
        ++failed;
        break;
      case Kind::Missing:
        if (held && attempt) {
          // Gone from the queue without a word: retried like a crashed worker.
          store.fail(t->id, t->lease_token, *attempt, element + ": " + r.detail, false,
                     o.max_attempts);
        }
        print_report(r);
        ++missing;
        break;
      case Kind::Running:
      case Kind::Pending:
      case Kind::Unknown:
        print_report(r);
        ++running;
        break;
      case Kind::Corrupt:
        break;
    }
  }
  std::printf(
      "ingest: %d loaded, %d already in the database, %d failed, %d missing, %d corrupt "
      "(refused), %d running or pending, %d not this database's\n",
      loaded, present, failed, missing, corrupt, running, foreign);
  return 0;
}

}  // namespace rodflow::jobrunner
