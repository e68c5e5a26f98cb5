// The engine's vocabulary of output quantities (observe/quantities.hpp) as
// the store declares it, and the one way the job runner opens a database:
// with that vocabulary declared, so that every file holds the quantities'
// columns, units and meanings (table `quantities`) for SQL users and the
// Python scripts.
#pragma once

#include <string>
#include <vector>

#include "store.hpp"

namespace rodflow::jobrunner {

// Every quantity of observe::kQuantities, in its order.
std::vector<db::QuantityColumn> quantity_columns();

// The numeric results columns a database opened by open_store has (at
// least): every quantity column and its _err, then db::run_value_columns().
std::vector<std::string> result_value_columns();

// Whether a result's errors_not_converged (the quantity names whose error
// had not converged, comma separated, as exec/result_row.cpp writes them;
// "none"; "" for results before schema 6) names the quantity `name`.
bool error_not_converged(const std::string& list, const std::string& name);

// Opens (creating or migrating) the database and declares the vocabulary.
db::Store open_store(const std::string& path);

}  // namespace rodflow::jobrunner
