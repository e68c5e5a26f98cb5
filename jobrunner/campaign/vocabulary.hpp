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

// Opens (creating or migrating) the database and declares the vocabulary.
db::Store open_store(const std::string& path);

}  // namespace rodflow::jobrunner
