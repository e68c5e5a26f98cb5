// `rodflow aggregate`: the quasi-static curves of a campaign (fitted over a
// window, campaign/result_grid.hpp) printed as a table and stored in table
// `curves`.
#pragma once

#include <string>

#include "campaign/result_grid.hpp"

namespace rodflow::jobrunner {

struct AggregateOptions {
  std::string db;
  FitWindow fit;
};

int aggregate(const AggregateOptions& o);

}  // namespace rodflow::jobrunner
