#include "io/campaign_data.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "io/params_codec.hpp"
#include "observe/quantities.hpp"
#include "store.hpp"

namespace rodflow::jobrunner {

namespace {

constexpr const char* kKeyColumns[] = {"params_hash", "parent_hash", "q",
                                       "inertial",    "seed",        "params_json"};

std::string number(double v) {
  if (std::isnan(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Our JSON writer's output on one line (its strings hold no line breaks).
std::string one_line(const std::string& json) {
  std::string out;
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (json[i] != '\n') {
      out += json[i];
      continue;
    }
    while (i + 1 < json.size() && json[i + 1] == ' ') ++i;
    if (!out.empty() && out.back() != '{' && out.back() != '[') out += ' ';
  }
  return out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParameterError("cannot read '" + path + "': no such file or not readable");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  std::size_t line = 1, quote_line = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      quote_line = line;
      any = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        row.push_back(field);
        rows.push_back(row);
      }
      row.clear();
      field.clear();
      any = false;
      ++line;
    } else {
      field += c;
      any = true;
    }
  }
  if (quoted)
    throw std::runtime_error("unterminated quoted field starting on line " +
                             std::to_string(quote_line) + " (file truncated?)");
  // export-results ends every row with a line end: a last line without one
  // was cut (its last field may look complete).
  if (any || !field.empty())
    throw std::runtime_error("line " + std::to_string(line) +
                             " has no end of line (file truncated?): every row of an exported "
                             "file ends with one");
  return rows;
}

std::string results_csv(const db::Store& store, int* row_count) {
  std::map<std::int64_t, db::Task> tasks;
  for (auto& t : store.tasks({})) tasks.emplace(t.id, std::move(t));
  std::string out;
  const std::vector<db::Store::ResultRecord> results = store.results({});
  // A text column that no result has (errors_not_converged of results
  // written before schema 6) is left out: their export stays as it was.
  std::vector<bool> written;
  for (auto c : db::result_text_columns()) {
    bool any = false;
    for (const auto& r : results)
      for (const auto& [k, v] : r.text) any = any || (k == c && !v.empty());
    written.push_back(any || c != "errors_not_converged");
  }
  // Likewise a value column of a quantity of frictional runs only
  // (observe::Applies::Friction) that no result holds: the export of
  // frictionless results stays as it was before friction existed.
  const std::vector<std::string>& value_columns = store.result_value_columns();
  std::vector<bool> value_written;
  for (std::size_t k = 0; k < value_columns.size(); ++k) {
    const std::string& c = value_columns[k];
    bool frictional = false;
    for (const auto& q : observe::kQuantities)
      frictional = frictional || (q.applies == observe::Applies::Friction && !q.column.empty() &&
                                  (c == q.column || c == std::string(q.column) + "_err"));
    bool any = !frictional;
    for (const auto& r : results)
      if (!any && k < r.values.size()) any = !std::isnan(r.values[k].second);
    value_written.push_back(any);
  }
  std::vector<std::string> header(std::begin(kKeyColumns), std::end(kKeyColumns));
  for (std::size_t k = 0; k < value_columns.size(); ++k)
    if (value_written[k]) header.emplace_back(value_columns[k]);
  std::size_t k_text = 0;
  for (auto c : db::result_text_columns())
    if (written[k_text++]) header.emplace_back(c);
  header.emplace_back("finished_at");
  for (std::size_t k = 0; k < header.size(); ++k) out += (k ? "," : "") + header[k];
  out += "\n";
  int rows = 0;
  for (const auto& r : results) {
    const db::Task& t = tasks.at(r.task_id);
    std::string parent;
    if (t.parent_id) parent = tasks.at(*t.parent_id).hash;
    std::vector<std::string> f = {t.hash,
                                  parent,
                                  number(t.q),
                                  number(t.inertial),
                                  std::to_string(t.seed),
                                  one_line(t.params_json)};
    for (std::size_t k = 0; k < r.values.size(); ++k)
      if (k >= value_written.size() || value_written[k]) f.push_back(number(r.values[k].second));
    for (std::size_t k = 0; k < r.text.size(); ++k) {
      const auto& [name, v] = r.text[k];
      if (k < written.size() && !written[k]) continue;
      f.push_back(name == "extra_json" ? one_line(v) : v);
    }
    for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + csv_field(f[k]);
    out += "\n";
    ++rows;
  }
  if (row_count != nullptr) *row_count = rows;
  return out;
}

void write_results_csv(const std::string& path, const std::string& text) {
  // Write next to the target and rename: a reader never sees half a file.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write '" + tmp + "'");
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("writing '" + tmp + "' failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

std::vector<ImportRow> read_results_csv(const std::string& file,
                                        const std::vector<std::string>& value_columns) {
  std::vector<ImportRow> rows;
  std::vector<std::vector<std::string>> csv;
  try {
    csv = parse_csv(read_file(file));
  } catch (const std::runtime_error& e) {
    throw ParameterError("'" + file + "': " + e.what());
  }
  if (csv.empty()) throw ParameterError("'" + file + "' is empty: expected a header line");
  const auto& header = csv[0];
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string& name = header[k];
    bool known = false;
    for (auto c : kKeyColumns) known = known || name == c;
    for (const auto& c : value_columns) known = known || name == c;
    for (auto c : db::result_text_columns()) known = known || name == c;
    known = known || name == "finished_at";
    if (!known)
      throw ParameterError("'" + file + "': unknown column '" + name +
                           "' (allowed: the key columns params_hash, parent_hash, q, inertial, "
                           "seed, params_json, the result columns of the results table, "
                           "finished_at)");
    col[name] = k;
  }
  for (const char* need : {"params_hash", "params_json"})
    if (!col.count(need)) throw ParameterError("'" + file + "': column '" + need + "' is missing");
  for (std::size_t line = 1; line < csv.size(); ++line) {
    const auto& f = csv[line];
    const std::string where = "'" + file + "' row " + std::to_string(line + 1);
    if (f.size() != header.size())
      throw ParameterError(where + " has " + std::to_string(f.size()) + " fields, the header " +
                           std::to_string(header.size()) + " (file truncated or edited?)");
    auto get = [&](const std::string& name) -> std::string {
      auto it = col.find(name);
      return it == col.end() ? std::string() : f[it->second];
    };
    ImportRow r;
    RunParams p;
    try {
      p = params_from_json(get("params_json"));
    } catch (const std::exception& e) {
      throw ParameterError(where + ": bad params_json: " + e.what());
    }
    r.spec.q = p.q;
    r.spec.inertial = p.inertial;
    r.spec.seed = p.seed;
    r.spec.params_json = to_json(p);
    r.spec.hash = params_hash(p);
    if (r.spec.hash != get("params_hash"))
      throw ParameterError(where + ": params_hash " + get("params_hash") +
                           " does not match its parameters (hash " + r.spec.hash +
                           "): refused, the row was edited or written by an incompatible "
                           "version");
    r.parent_hash = get("parent_hash");
    r.finished_at = get("finished_at");
    for (const auto& c : value_columns) {
      const std::string v = get(std::string(c));
      if (!col.count(std::string(c))) continue;
      double x = NAN;
      if (!v.empty()) {
        char* end = nullptr;
        x = std::strtod(v.c_str(), &end);
        if (*end != '\0')
          throw ParameterError(where + ": column " + std::string(c) + " = '" + v +
                               "' is not a number");
      }
      r.result.values.emplace_back(std::string(c), x);
    }
    for (auto c : db::result_text_columns())
      if (col.count(std::string(c)))
        r.result.text.emplace_back(std::string(c), get(std::string(c)));
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace rodflow::jobrunner
