#include "campaign/vocabulary.hpp"

#include "observe/quantities.hpp"

namespace rodflow::jobrunner {

namespace {

const char* applies_name(observe::Applies a) {
  switch (a) {
    case observe::Applies::Rods:
      return "rods";
    case observe::Applies::Friction:
      return "friction";
    case observe::Applies::All:
      break;
  }
  return "all";
}

}  // namespace

std::vector<db::QuantityColumn> quantity_columns() {
  std::vector<db::QuantityColumn> out;
  for (const auto& q : observe::kQuantities) {
    const char* fit = q.fit == observe::QuasiStaticFit::Alpha    ? "alpha"
                      : q.fit == observe::QuasiStaticFit::AlphaZ ? "alpha_z"
                                                                 : "none";
    out.push_back({std::string(q.name), std::string(q.column), std::string(q.unit),
                   std::string(q.symbol), std::string(q.meaning), applies_name(q.applies), fit,
                   q.target});
  }
  return out;
}

std::vector<std::string> result_value_columns() {
  std::vector<std::string> out;
  for (const auto& q : observe::kQuantities) {
    if (q.column.empty()) continue;
    out.emplace_back(q.column);
    out.emplace_back(std::string(q.column) + "_err");
  }
  for (const auto c : db::run_value_columns()) out.emplace_back(c);
  return out;
}

bool error_not_converged(const std::string& list, const std::string& name) {
  return ("," + list + ",").find("," + name + ",") != std::string::npos;
}

db::Store open_store(const std::string& path) {
  db::Store store(path);
  static const std::vector<db::QuantityColumn> columns = quantity_columns();
  store.declare_quantities(columns);
  return store;
}

}  // namespace rodflow::jobrunner
