// A reader of the part of TOML that rodflow's campaign files use: comments,
// `key = value` with bare or quoted keys, basic ("...", with escapes) and
// literal ('...') strings, integers and floats (decimal, with exponent,
// inf and nan refused), true and false, arrays of these (over several lines,
// a trailing comma allowed), [table], [a.b], [[array of tables]] and
// [[a.b]] (an element of the array b in the last element of a). Not read:
// dotted keys, inline tables, dates, multi-line strings; each is refused
// with the line, never skipped.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rodflow::jobrunner {

// A malformed file, a duplicate key, or TOML this reader does not read:
// "FILE:LINE: what".
class TomlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TomlValue {
  enum class Kind { String, Integer, Float, Boolean, Array, Table, TableArray };
  Kind kind = Kind::Table;
  // String: the decoded text; Integer, Float: the number as written;
  // Boolean: "true" or "false".
  std::string text;
  double number = 0.0;                                     // Integer, Float
  std::vector<TomlValue> items;                            // Array (values), TableArray (tables)
  std::vector<std::pair<std::string, TomlValue>> entries;  // Table, in file order
  int line = 0;                                            // where it was defined (1-based)

  // Declared here, defaulted in the .cpp: the implicit constructor would be
  // needed while entries' std::pair<std::string, TomlValue> is instantiated,
  // with TomlValue still incomplete (undefined for std::pair; clang refuses).
  TomlValue();

  // The entry `key` of a table; nullptr when absent.
  const TomlValue* find(std::string_view key) const noexcept;
  // "a string", "an integer", "an array", ... (for messages).
  std::string kind_name() const;
  // The value as it would be written in the file (arrays as [a, b]).
  std::string source_text() const;
};

// Parses `text`; `file` names it in messages. The root is a Table.
TomlValue parse_toml(const std::string& text, const std::string& file);
// Reads and parses a file (TomlError when it cannot be read or is not text).
TomlValue read_toml_file(const std::string& file);

}  // namespace rodflow::jobrunner
