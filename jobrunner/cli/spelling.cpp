#include "cli/spelling.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "io/text.hpp"

namespace rodflow::jobrunner {

std::vector<std::string> long_option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* o : app.get_options()) {
    const auto& l = o->get_lnames();
    if (!l.empty()) names.push_back(l.front());
  }
  return names;
}

std::string dashed_spelling(const CLI::App& app, std::string_view name) {
  if (name.find('_') == std::string_view::npos) return "";
  if (app.get_option_no_throw("--" + std::string(name)) != nullptr) return "";
  std::string dashed(name);
  std::replace(dashed.begin(), dashed.end(), '_', '-');
  return app.get_option_no_throw("--" + dashed) != nullptr ? dashed : "";
}

namespace {

// Options renamed so that every command that reads one file and writes
// another calls them --input and --out; the old names still work, with a
// note: {command, old, new}.
struct Renamed {
  std::string_view command, old_name, new_name;
};
constexpr Renamed kRenamed[] = {
    {"export-snapshot", "output", "input"},
    {"error-windows", "output", "input"},
    {"run", "output", "out"},
};

std::string renamed_option(std::string_view command, std::string_view name) {
  for (const Renamed& r : kRenamed)
    if (r.command == command && r.old_name == name) return std::string(r.new_name);
  return "";
}

}  // namespace

std::vector<std::string> normalize_spelling(const std::vector<std::string>& args,
                                            const CLI::App& app, std::string_view command) {
  std::vector<std::string> out;
  out.reserve(args.size());
  for (const std::string& a : args) {
    if (a == "--") {  // the rest are values
      out.insert(out.end(), args.begin() + static_cast<long>(out.size()), args.end());
      return out;
    }
    if (a.rfind("--", 0) != 0) {
      out.push_back(a);
      continue;
    }
    const std::size_t eq = a.find('=');
    const std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    if (const std::string renamed = renamed_option(command, name); !renamed.empty()) {
      std::fprintf(stderr, "rodflow %s: note: '--%s' is the older name of '--%s' (the file %s)\n",
                   std::string(command).c_str(), name.c_str(), renamed.c_str(),
                   renamed == "input" ? "read" : "written");
      out.push_back("--" + renamed + (eq == std::string::npos ? "" : a.substr(eq)));
      continue;
    }
    const std::string dashed = dashed_spelling(app, name);
    if (dashed.empty()) {
      out.push_back(a);
      continue;
    }
    std::fprintf(stderr,
                 "rodflow %s: note: '--%s' read as '--%s' (options are spelled with "
                 "dashes; the JSON key has underscores)\n",
                 std::string(command).c_str(), printable(name).c_str(), dashed.c_str());
    out.push_back("--" + dashed + (eq == std::string::npos ? "" : a.substr(eq)));
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::vector<std::string> nearest_options(const CLI::App& app, std::string_view word) {
  std::string w(word);
  std::replace(w.begin(), w.end(), '_', '-');
  const std::size_t limit = std::max<std::size_t>(2, w.size() / 3);
  std::vector<std::pair<std::size_t, std::string>> near;
  for (const std::string& name : long_option_names(app)) {
    std::size_t d = edit_distance(w, name);
    // A word that is the start of an option, or an option the start of the
    // word, is near too (--part, --particles-count).
    if (d > limit && w.size() >= 3 && (name.rfind(w, 0) == 0 || w.rfind(name, 0) == 0)) d = limit;
    if (d <= limit) near.emplace_back(d, name);
  }
  std::stable_sort(near.begin(), near.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& [d, name] : near)
    if (out.size() < 3) out.push_back(name);
  return out;
}

std::string unknown_options_message(const CLI::App& app, const std::vector<std::string>& extras) {
  std::string msg;
  for (const std::string& e : extras) {
    if (e.size() < 2 || e[0] != '-') continue;
    std::string word = e.substr(e.rfind("--", 0) == 0 ? 2 : 1);
    word = word.substr(0, word.find('='));
    msg += (msg.empty() ? "" : "; ") + std::string("unknown option '") + printable(e) + "'";
    const auto near = nearest_options(app, word);
    for (std::size_t k = 0; k < near.size(); ++k)
      msg += (k == 0 ? "; did you mean '--" : (k + 1 == near.size() ? "' or '--" : "', '--")) +
             near[k] + (k + 1 == near.size() ? "'?" : "");
  }
  return msg;
}

}  // namespace rodflow::jobrunner
