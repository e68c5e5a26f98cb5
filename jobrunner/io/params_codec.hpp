// RunParams <-> canonical JSON (fixed key order, 17 significant digits), and
// the task hash that identifies a task by its parameters.
#pragma once

#include <map>
#include <string>

#include "sim/shear_run.hpp"

namespace rodflow::jobrunner {

std::string to_json(const RunParams& p);
// Parses what to_json wrote (a flat object); throws ParameterError on
// unknown keys or bad values, then validates.
RunParams params_from_json(const std::string& json);
// 64-bit FNV-1a of the canonical JSON, as 16 hex digits.
std::string params_hash(const RunParams& p);

// A flat JSON object of scalars (read by nlohmann-json) -> key -> value text:
// strings decoded (every JSON escape), numbers exactly as written, true,
// false, null. Throws std::runtime_error on malformed input, nested values
// or duplicate keys.
std::map<std::string, std::string> parse_flat_json(const std::string& json);

}  // namespace rodflow::jobrunner
