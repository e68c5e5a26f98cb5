#include "io/campaign_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/fnv1a.hpp"
#include "io/h5_archive.hpp"
#include "io/json_writer.hpp"
#include "io/params_codec.hpp"

namespace rodflow::jobrunner {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTaskFormat = "rodflow-task-1";
constexpr const char* kResultFormat = "rodflow-result-1";

std::map<std::string, std::string> parse_file(const std::string& path) {
  const std::string text = read_file(path);
  try {
    return parse_flat_json(text);
  } catch (const std::exception& e) {
    throw TaskFileError(path + ": " + e.what() + " (truncated or not rodflow's file)");
  }
}

const std::string& field(const std::map<std::string, std::string>& kv, const std::string& key,
                         const std::string& path) {
  const auto it = kv.find(key);
  if (it == kv.end()) throw TaskFileError(path + ": no '" + key + "'");
  return it->second;
}

std::int64_t integer(const std::map<std::string, std::string>& kv, const std::string& key,
                     const std::string& path) {
  const std::string& v = field(kv, key, path);
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0' || errno != 0)
    throw TaskFileError(path + ": '" + key + "' = '" + v + "' is not an integer");
  return n;
}

// The checksum of a parsed file: every key and value but the checksum's own,
// in key order (the map's), each followed by a NUL.
std::string checksum_of(const std::map<std::string, std::string>& kv) {
  std::uint64_t h = kFnvOffset;
  for (const auto& [k, v] : kv) {
    if (k == "checksum") continue;
    h = fnv1a(h, k.data(), k.size());
    h = fnv1a(h, "", 1);
    h = fnv1a(h, v.data(), v.size());
    h = fnv1a(h, "", 1);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string tmp = path + ".tmp";
  {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw TaskFileError("cannot create " + tmp + ": " + std::strerror(errno));
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        const std::string why = std::strerror(errno);
        ::close(fd);
        throw TaskFileError("cannot write " + tmp + ": " + why);
      }
      done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0)
      throw TaskFileError("cannot fsync " + tmp + ": " + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    throw TaskFileError("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
  fsync_directory(dir.string());
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TaskFileError("cannot read " + path + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string campaign_task_dir(const std::string& campaign_dir, std::int64_t id) {
  return (fs::absolute(campaign_dir) / "tasks" / ("task-" + std::to_string(id))).string();
}

void write_task_files(const std::string& dir, const TaskFile& t) {
  fs::create_directories(dir);
  write_file_atomic(dir + "/params.json", to_json(t.params) + "\n");
  JsonObject j;
  j.string("format", kTaskFormat).integer("task_id", t.task_id).string("hash", t.hash);
  j.number("q", t.params.q).number("inertial", t.params.inertial);
  j.string("seed", std::to_string(t.params.seed));
  if (t.parent_id) j.integer("parent_id", *t.parent_id).string("parent_dir", t.parent_dir);
  write_file_atomic(dir + "/task.json", j.str() + "\n");
}

TaskFile read_task_files(const std::string& dir) {
  const std::string path = dir + "/task.json";
  const auto kv = parse_file(path);
  if (field(kv, "format", path) != kTaskFormat)
    throw TaskFileError(path + ": format '" + field(kv, "format", path) + "', expected " +
                        kTaskFormat);
  TaskFile t;
  t.task_id = integer(kv, "task_id", path);
  t.hash = field(kv, "hash", path);
  if (kv.count("parent_id")) {
    t.parent_id = integer(kv, "parent_id", path);
    t.parent_dir = field(kv, "parent_dir", path);
  }
  const std::string params_path = dir + "/params.json";
  try {
    t.params = params_from_json(read_file(params_path));
  } catch (const TaskFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw TaskFileError(params_path + ": " + e.what());
  }
  const std::string actual = params_hash(t.params);
  if (actual != t.hash) {
    throw TaskFileError(params_path + " hashes to " + actual + " but " + path + " says task " +
                        std::to_string(t.task_id) + " has hash " + t.hash +
                        ": the parameters were edited; not run");
  }
  return t;
}

void write_task_state(const std::string& dir, const TaskStatus& s) {
  JsonObject j;
  j.string("state", s.state).string("detail", s.detail);
  j.integer("deterministic", s.deterministic ? 1 : 0).integer("step", s.step);
  j.string("element", s.element).integer("restarts", s.restarts).string("host", s.host);
  j.number("updated", s.updated);
  write_file_atomic(dir + "/state.json", j.str() + "\n");
}

std::optional<TaskStatus> read_task_state(const std::string& dir) {
  const std::string path = dir + "/state.json";
  if (!fs::exists(path)) return std::nullopt;
  const auto kv = parse_file(path);
  TaskStatus s;
  s.state = field(kv, "state", path);
  s.detail = field(kv, "detail", path);
  s.deterministic = integer(kv, "deterministic", path) != 0;
  s.step = integer(kv, "step", path);
  s.element = field(kv, "element", path);
  s.restarts = static_cast<int>(integer(kv, "restarts", path));
  s.host = field(kv, "host", path);
  s.updated = std::strtod(field(kv, "updated", path).c_str(), nullptr);
  return s;
}

std::string result_path(const std::string& dir) { return dir + "/result.json"; }

void write_result_file(const std::string& dir, const ResultFile& r) {
  // The values as the parser will read them back, so that the checksum is
  // computed over exactly what a reader sees.
  std::map<std::string, std::string> kv;
  kv["format"] = kResultFormat;
  kv["task_id"] = std::to_string(r.task_id);
  kv["hash"] = r.hash;
  kv["element"] = r.element;
  kv["restarts"] = std::to_string(r.restarts);
  for (const auto& [name, v] : r.row.values) kv["value." + name] = json_number(v);
  for (const auto& [name, v] : r.row.text) kv["text." + name] = v;
  JsonObject j;
  for (const auto& [k, v] : kv) {
    if (k.rfind("value.", 0) == 0 || k == "task_id" || k == "restarts") {
      j.raw(k, v);
    } else {
      j.string(k, v);
    }
  }
  j.string("checksum", checksum_of(kv));
  write_file_atomic(result_path(dir), j.str() + "\n");
}

ResultFile read_result_file(const std::string& dir) {
  const std::string path = result_path(dir);
  const auto kv = parse_file(path);
  if (field(kv, "format", path) != kResultFormat)
    throw TaskFileError(path + ": format '" + field(kv, "format", path) + "', expected " +
                        kResultFormat);
  const std::string sum = checksum_of(kv);
  if (field(kv, "checksum", path) != sum)
    throw TaskFileError(path + ": checksum " + field(kv, "checksum", path) +
                        " does not match the contents (" + sum + "): the file was altered");
  ResultFile r;
  r.task_id = integer(kv, "task_id", path);
  r.hash = field(kv, "hash", path);
  r.element = field(kv, "element", path);
  r.restarts = static_cast<int>(integer(kv, "restarts", path));
  for (const auto& [k, v] : kv) {
    if (k.rfind("value.", 0) == 0) {
      char* end = nullptr;
      const double x = v == "null" ? NAN : std::strtod(v.c_str(), &end);
      if (v != "null" && (end == v.c_str() || *end != '\0'))
        throw TaskFileError(path + ": " + k + " = '" + v + "' is not a number");
      r.row.values.emplace_back(k.substr(6), x);
    } else if (k.rfind("text.", 0) == 0) {
      r.row.text.emplace_back(k.substr(5), v);
    }
  }
  return r;
}

std::vector<Element> read_elements(const std::string& campaign_dir) {
  std::vector<Element> out;
  const fs::path arrays = fs::path(campaign_dir) / "arrays";
  if (!fs::exists(arrays)) return out;
  std::vector<int> numbers;
  for (const auto& e : fs::directory_iterator(arrays)) {
    const auto name = e.path().filename().string();
    if (e.path().extension() != ".tasks") continue;
    numbers.push_back(std::atoi(name.c_str()));
  }
  std::sort(numbers.begin(), numbers.end());
  for (int n : numbers) {
    const fs::path list = arrays / (std::to_string(n) + ".tasks");
    const fs::path jobfile = arrays / (std::to_string(n) + ".job");
    std::string job;
    if (fs::exists(jobfile)) {
      job = read_file(jobfile.string());
      while (!job.empty() && std::isspace(static_cast<unsigned char>(job.back()))) job.pop_back();
    }
    std::istringstream lines(read_file(list.string()));
    std::string line;
    int index = 0;
    while (std::getline(lines, line)) {
      Element el;
      el.array = n;
      el.job = job;
      el.index = index;
      std::size_t start = 0;
      while (start <= line.size()) {
        const auto tab = line.find('\t', start);
        const std::string d = line.substr(start, tab == std::string::npos ? tab : tab - start);
        if (!d.empty()) el.dirs.push_back(d);
        if (tab == std::string::npos) break;
        start = tab + 1;
      }
      el.log = (fs::absolute(campaign_dir) / "logs" /
                (std::to_string(n) + "-" + std::to_string(index) + ".log"))
                   .string();
      out.push_back(std::move(el));
      ++index;
    }
  }
  return out;
}

}  // namespace rodflow::jobrunner
