#include "io/toml_reader.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "io/text.hpp"

namespace rodflow::jobrunner {

TomlValue::TomlValue() = default;

const TomlValue* TomlValue::find(std::string_view key) const noexcept {
  for (const auto& [k, v] : entries)
    if (k == key) return &v;
  return nullptr;
}

std::string TomlValue::kind_name() const {
  switch (kind) {
    case Kind::String:
      return "a string";
    case Kind::Integer:
      return "an integer";
    case Kind::Float:
      return "a number";
    case Kind::Boolean:
      return "true or false";
    case Kind::Array:
      return "an array";
    case Kind::Table:
      return "a table";
    case Kind::TableArray:
      return "an array of tables";
  }
  return "?";
}

std::string TomlValue::source_text() const {
  switch (kind) {
    case Kind::String:
      return "\"" + printable(text) + "\"";
    case Kind::Integer:
    case Kind::Float:
    case Kind::Boolean:
      return text;
    case Kind::Array: {
      std::string s = "[";
      for (std::size_t k = 0; k < items.size(); ++k) s += (k ? ", " : "") + items[k].source_text();
      return s + "]";
    }
    case Kind::Table:
    case Kind::TableArray:
      return kind_name();
  }
  return "";
}

namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& file) : s_(text), file_(file) {}

  TomlValue parse() {
    TomlValue root;
    root.kind = TomlValue::Kind::Table;
    root.line = 1;
    TomlValue* table = &root;
    while (true) {
      skip_blank_lines();
      if (at_end()) break;
      if (peek() == '[') {
        table = header(root);
      } else {
        key_value(*table);
      }
      end_of_line();
    }
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw TomlError(printable(file_) + ":" + std::to_string(line_) + ": " + what);
  }
  bool at_end() const { return i_ >= s_.size(); }
  char peek() const { return at_end() ? '\0' : s_[i_]; }
  char get() {
    const char c = s_[i_++];
    if (c == '\n') ++line_;
    return c;
  }
  void skip_spaces() {
    while (!at_end() && (peek() == ' ' || peek() == '\t')) ++i_;
  }
  void skip_comment() {
    if (peek() == '#')
      while (!at_end() && peek() != '\n') ++i_;
  }
  // Spaces, comments and line ends (between entries and inside arrays).
  void skip_blank_lines() {
    while (!at_end()) {
      skip_spaces();
      skip_comment();
      if (peek() == '\r' && i_ + 1 < s_.size() && s_[i_ + 1] == '\n') ++i_;
      if (peek() == '\n') {
        get();
        continue;
      }
      break;
    }
  }
  void end_of_line() {
    skip_spaces();
    skip_comment();
    if (peek() == '\r') ++i_;
    if (at_end()) return;
    if (peek() != '\n')
      fail("unexpected '" + printable(std::string(1, peek())) +
           "' after the value (one key = value per line)");
    get();
  }

  std::string key() {
    skip_spaces();
    std::string k;
    if (peek() == '"' || peek() == '\'') {
      k = string_value();
    } else {
      while (!at_end() &&
             (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '-' || peek() == '_'))
        k += s_[i_++];
      if (k.empty())
        fail(at_end() || peek() == '\n'
                 ? std::string("a key was expected")
                 : "a key was expected, not '" + printable(std::string(1, peek())) + "'");
    }
    skip_spaces();
    if (peek() == '.')
      fail("dotted key '" + printable(k) + ".' is not read here: write a [table] instead");
    return k;
  }

  // [a.b] or [[a.b]]: the table the following keys go into.
  TomlValue* header(TomlValue& root) {
    const int line = line_;
    ++i_;
    const bool array = peek() == '[';
    if (array) ++i_;
    std::vector<std::string> path;
    while (true) {
      skip_spaces();
      std::string part;
      if (peek() == '"' || peek() == '\'') {
        part = string_value();
      } else {
        while (!at_end() &&
               (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '-' || peek() == '_'))
          part += s_[i_++];
      }
      if (part.empty()) fail("a table name was expected in the [header]");
      path.push_back(part);
      skip_spaces();
      if (peek() == '.') {
        ++i_;
        continue;
      }
      break;
    }
    if (peek() != ']' || (array && (i_ + 1 >= s_.size() || s_[i_ + 1] != ']')))
      fail(std::string("the header is not closed by ") + (array ? "]]" : "]"));
    i_ += array ? 2 : 1;
    std::string name;
    for (const auto& p : path) name += (name.empty() ? "" : ".") + p;
    TomlValue* t = &root;
    for (std::size_t k = 0; k < path.size(); ++k) {
      const bool last = k + 1 == path.size();
      TomlValue* next = nullptr;
      for (auto& [ek, ev] : t->entries)
        if (ek == path[k]) next = &ev;
      if (last) {
        if (array) {
          if (next == nullptr) {
            TomlValue a;
            a.kind = TomlValue::Kind::TableArray;
            a.line = line;
            t->entries.emplace_back(path[k], std::move(a));
            next = &t->entries.back().second;
          } else if (next->kind != TomlValue::Kind::TableArray) {
            fail("[[" + name + "]]: '" + name + "' is already " + next->kind_name() + " (line " +
                 std::to_string(next->line) + ")");
          }
          TomlValue e;
          e.kind = TomlValue::Kind::Table;
          e.line = line;
          next->items.push_back(std::move(e));
          return &next->items.back();
        }
        if (next != nullptr) {
          if (next->kind != TomlValue::Kind::Table || next->line != 0)
            fail("[" + name + "] is defined twice (first on line " + std::to_string(next->line) +
                 ")");
          next->line = line;  // a table made implicitly by a longer header
          return next;
        }
        TomlValue e;
        e.kind = TomlValue::Kind::Table;
        e.line = line;
        t->entries.emplace_back(path[k], std::move(e));
        return &t->entries.back().second;
      }
      if (next == nullptr) {
        TomlValue e;
        e.kind = TomlValue::Kind::Table;
        e.line = 0;  // implicit: may still be defined by its own header
        t->entries.emplace_back(path[k], std::move(e));
        next = &t->entries.back().second;
      }
      if (next->kind == TomlValue::Kind::TableArray) {
        if (next->items.empty()) fail("[" + name + "]: the array '" + path[k] + "' is empty");
        t = &next->items.back();
      } else if (next->kind == TomlValue::Kind::Table) {
        t = next;
      } else {
        fail("[" + name + "]: '" + path[k] + "' is " + next->kind_name() + ", not a table");
      }
    }
    return t;
  }

  void key_value(TomlValue& table) {
    const int line = line_;
    const std::string k = key();
    if (peek() != '=') fail("'=' was expected after the key '" + printable(k) + "'");
    ++i_;
    skip_spaces();
    TomlValue v = value();
    v.line = line;
    if (const TomlValue* old = table.find(k))
      fail("key '" + printable(k) + "' is given twice (first on line " + std::to_string(old->line) +
           ")");
    table.entries.emplace_back(k, std::move(v));
  }

  TomlValue value() {
    TomlValue v;
    v.line = line_;
    const char c = peek();
    if (c == '"' || c == '\'') {
      v.kind = TomlValue::Kind::String;
      v.text = string_value();
    } else if (c == '[') {
      v.kind = TomlValue::Kind::Array;
      ++i_;
      while (true) {
        skip_blank_lines();
        if (at_end()) fail("the array is not closed by ]");
        if (peek() == ']') {
          ++i_;
          break;
        }
        v.items.push_back(value());
        skip_blank_lines();
        if (at_end()) fail("the array is not closed by ]");
        if (peek() == ',') {
          ++i_;
        } else if (peek() != ']') {
          fail("',' or ']' was expected in the array");
        }
      }
    } else if (c == '{') {
      fail("inline tables are not read here: write a [table] instead");
    } else {
      std::string word;
      while (!at_end() && !std::strchr(" \t\r\n,]#", peek())) word += s_[i_++];
      if (word == "true" || word == "false") {
        v.kind = TomlValue::Kind::Boolean;
        v.text = word;
      } else {
        number(word, v);
      }
    }
    return v;
  }

  void number(const std::string& word, TomlValue& v) {
    if (word.empty()) fail("a value was expected");
    std::string digits;
    for (char ch : word)
      if (ch != '_') digits += ch;
    const bool is_float = digits.find_first_of(".eE") != std::string::npos;
    const std::size_t first = digits[0] == '+' || digits[0] == '-' ? 1 : 0;
    bool ok = first < digits.size() && std::isdigit(static_cast<unsigned char>(digits[first]));
    for (char ch : digits)
      ok = ok &&
           (std::isdigit(static_cast<unsigned char>(ch)) || std::strchr("+-.eE", ch) != nullptr);
    char* end = nullptr;
    errno = 0;
    const double x = ok ? std::strtod(digits.c_str(), &end) : 0.0;
    if (!ok || end == nullptr || *end != '\0' || !std::isfinite(x) || errno == ERANGE)
      fail("'" + printable(word) +
           "' is not a value: give a number, true, false, a \"string\" or an [array]");
    v.kind = is_float ? TomlValue::Kind::Float : TomlValue::Kind::Integer;
    v.text = digits;
    v.number = x;
  }

  std::string string_value() {
    const char quote = get();
    std::string out;
    while (true) {
      if (at_end() || peek() == '\n') fail("the string is not closed");
      const char c = get();
      if (c == quote) break;
      if (c == '\\' && quote == '"') {
        if (at_end()) fail("the string is not closed");
        const char e = get();
        switch (e) {
          case 'n':
            out += '\n';
            break;
          case 't':
            out += '\t';
            break;
          case '"':
            out += '"';
            break;
          case '\\':
            out += '\\';
            break;
          default:
            fail(std::string("the escape \\") + printable(std::string(1, e)) +
                 " is not read here (allowed: \\n, \\t, \\\", \\\\)");
        }
        continue;
      }
      out += c;
    }
    if (quote == '"' && out.empty() && peek() == '"') fail("multi-line strings are not read here");
    return out;
  }

  const std::string& s_;
  const std::string& file_;
  std::size_t i_ = 0;
  int line_ = 1;
};

}  // namespace

TomlValue parse_toml(const std::string& text, const std::string& file) {
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw TomlError(printable(file) + ": not a text file (a NUL byte at offset " +
                    std::to_string(nul) + ")");
  return Parser(text, file).parse();
}

TomlValue read_toml_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw TomlError("cannot read '" + printable(file) + "': " + std::strerror(errno));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_toml(text, file);
}

}  // namespace rodflow::jobrunner
